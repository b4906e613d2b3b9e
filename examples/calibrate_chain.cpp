// calibrate_chain — the study's calibration chain end to end (lab/calibration_chain.hpp,
// docs/calibration.md): fibre direct tension → mortar (E, ν, UCS) → concrete SFRC0 (E, UCS) →
// single-fibre pull-out (peak below rupture) → the SFRC1 check, from config.groups (default: the
// study's table as printed).
//
//   calibrate_chain [config.json] [--out DIR] [--resume] [--quiet] [--print-default-config]
// Writes DIR/trials.json after every trial (the log --resume continues from), DIR/specimens/
// (the built specimens, reused by --resume), DIR/curves/<stage>_<k>.csv, and at the end
// DIR/groups.json (the calibrated table: data/calibrated_groups.json is a copy of it) and
// DIR/results.json (every stage's targets, trials and outcome). Exit code 2 if a stage missed
// its targets.
//
// Default (data/calibrate_chain_default_config.json): stage specimens reduced from the study's
// sizes (docs/calibration.md §2 gives the size effect): a Ø20 × 40 mm mortar and the Ø20 × 40 mm
// concrete of examples/compression, without and with 1 % fibres.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sfrcdem/data/calibrate_chain_default_config.hpp>
#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/calibration_json.hpp>
#include <sfrcdem/lab/calibration_chain.hpp>
#include <sfrcdem/specimen/builder.hpp>
#include <sfrcdem/version.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

/// The specimen of `spec`: loaded from dir/<name>-<hash>.json if a resumed run built it already.
specimen::Specimen stage_specimen(const Json& spec, const std::filesystem::path& dir, const std::string& name,
                                  bool resume, bool quiet) {
  const std::string text = spec.dump();
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a of the spec: another spec, another file
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char tag[17];
  std::snprintf(tag, sizeof tag, "%016llx", static_cast<unsigned long long>(h));
  const std::filesystem::path file = dir / (name + "-" + tag + ".json");
  if (resume && std::filesystem::exists(file)) return specimen::load_specimen(file);
  specimen::BuildOptions b;
  b.progress = !quiet;
  // Errors name the spec's place in the config (the check stage's is assembled from two keys).
  const std::string path = name == "check" ? "check stage (config.concrete with config.check_fiber)" : "config." + name;
  specimen::Specimen s = specimen::build_specimen(specimen::spec_from_json(spec, path), b);
  specimen::save_specimen(s, file);
  return s;
}

int run(const examples::Options& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Json config = io::read_config(data::calibrate_chain_default_config_json, opt.config_path, {"mortar", "concrete", "groups"});
  io::require_keys(config, "config", {"description", "groups", "mortar", "concrete", "check_fiber", "fiber_modulus",
                                      "mortar_targets", "mortar_start", "concrete_targets", "pullout_targets",
                                      "fiber_tension", "pullout", "test"});
  const specimen::SpecimenGroups start = io::study_or_group_table(config.at("groups"), "config.groups");

  const lab::CalibrationChainParams p = io::calibration_chain_params_from_json(config, !opt.quiet);

  const std::filesystem::path out(opt.out_dir);
  Json check_spec = config.at("concrete");
  check_spec["fiber"] = config.at("check_fiber");
  check_spec["description"] = "check stage (SFRC1): the concrete stage's mix with the check fibres";
  const specimen::Specimen mortar = stage_specimen(config.at("mortar"), out / "specimens", "mortar", opt.resume, opt.quiet);
  const specimen::Specimen concrete = stage_specimen(config.at("concrete"), out / "specimens", "concrete", opt.resume, opt.quiet);
  const specimen::Specimen check = stage_specimen(check_spec, out / "specimens", "check", opt.resume, opt.quiet);

  io::TrialLog log(out / "trials.json", opt.resume, config);
  std::size_t k = 0;
  const lab::CalibrationChainResult r = lab::calibration_chain(
      start, {mortar, concrete, check}, p, log,
      [&](const std::string& stage, const Json& key, const lab::UniaxialCompressionResult& t) {
        io::write_file_atomically(out / "curves" / (stage + "_" + std::to_string(++k) + ".csv"), lab::curves_csv(t));
        if (!opt.quiet)
          std::fprintf(stderr, "calibrate_chain: %s %s -> E %.4g GPa, nu %.4f, UCS %.4g MPa at %.4g %% (%.0f s)\n",
                       stage.c_str(), key.dump().c_str(), t.youngs_modulus / 1e9, t.poisson_ratio, t.ucs / 1e6,
                       100 * t.strain_at_peak, t.wall_seconds);
      });

  Json table = io::group_table_to_json(r.table);
  table["comment"] = "Calibrated by examples/calibrate_chain (sfrcdem " + std::string(version_string) +
                     ") from the study's table: see docs/calibration.md for targets, trials and the macro properties";
  Json results = r.report;
  results["sfrcdem_version"] = version_string;
  results["config"] = config;
  results["trials_logged"] = log.size();
  results["threads_used"] = core::threads_used(opt.threads);
  results["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  io::write_file_atomically(out / "groups.json", table.dump(1) + "\n");
  io::write_file_atomically(out / "results.json", results.dump(1) + "\n");
  std::printf("calibrate_chain: %s; fibre E %.4g GPa; mortar %s; concrete %s; pull-out peak %.4g N (target %.4g N); "
              "SFRC1 UCS %.4g MPa (%+.1f %% over SFRC0); wrote %s\n",
              r.converged ? "all stages within tolerance" : "NOT all stages within tolerance",
              r.report["fiber_tension"]["youngs_modulus_pa"].get<double>() / 1e9,
              r.report["mortar"]["converged"].get<bool>() ? "converged" : "NOT converged",
              r.report["concrete"]["converged"].get<bool>() ? "converged" : "NOT converged",
              r.report["pullout"]["peak_load_n"].get<double>(), r.report["pullout"]["target_peak_load_n"].get<double>(),
              r.report["check"]["ucs_pa"].get<double>() / 1e6, 100 * r.report["check"]["ucs_gain_over_sfrc0"].get<double>(),
              opt.out_dir.c_str());
  return r.converged ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::run_example("calibrate_chain", data::calibrate_chain_default_config_json, "out/calibrate_chain", argc, argv, run, true);
}
