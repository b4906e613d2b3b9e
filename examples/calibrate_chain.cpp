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
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/lab/calibration_chain.hpp>
#include <sfrcdem/specimen/builder.hpp>
#include <sfrcdem/version.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

// Stage specimens (reduced from the study's sizes; docs/calibration.md §2 gives the size effect):
// a Ø20 × 40 mm mortar and the Ø20 × 40 mm concrete of examples/compression, without and with 1 % fibres.
const char* kDefaultConfig = R"json({
  "description": "The calibration chain of the study (docs/study.md §5) on reduced specimens",
  "groups": "study",
  "mortar": {
    "description": "mortar stage: 20 mm x 40 mm matrix-only cylinder",
    "seed": 2026,
    "domain": {"shape": "cylinder", "diameter": 0.020, "height": 0.040},
    "aggregate": {"volume_fraction": 0.0},
    "fiber": {"volume_fraction": 0.0},
    "matrix": {"min_radius": 0.00045, "max_radius": 0.00072, "target_porosity": 0.39, "density": 3000.0}
  },
  "concrete": {
    "description": "concrete stage (SFRC0): 20 mm x 40 mm, 30 % of 4-8 mm aggregates",
    "seed": 2024,
    "domain": {"shape": "cylinder", "diameter": 0.020, "height": 0.040},
    "aggregate": {"volume_fraction": 0.30, "sieve_curve": [[0.004, 0.0], [0.0055, 45.0], [0.008, 100.0]],
                  "density": 2700.0, "min_gap": 0.0001},
    "fiber": {"volume_fraction": 0.0},
    "matrix": {"min_radius": 0.00045, "max_radius": 0.00072, "target_porosity": 0.47, "density": 3000.0}
  },
  "check_fiber": {"volume_fraction": 0.01, "ball_radius": 0.0005, "balls_per_fiber": 12, "shape": "straight",
                  "orientation": "isotropic", "placement": "after_aggregates", "density": 7800.0},
  "fiber_modulus": {"target": 200.0e9, "tolerance": 0.03},
  "mortar_targets": {"youngs_modulus": 24.0e9, "ucs": 50.0e6, "poisson_ratio": 0.20,
                     "modulus_tolerance": 0.03, "ucs_tolerance": 0.03, "poisson_tolerance": 0.015,
                     "max_iterations": 6},
  "mortar_start": {"modulus_factor": 1.45, "strength_factor": 0.118, "stiffness_ratio": 2.87},
  "concrete_targets": {"youngs_modulus": 24.0e9, "ucs": 40.0e6, "modulus_tolerance": 0.03, "ucs_tolerance": 0.03,
                       "max_iterations": 6},
  "pullout_targets": {"shear_strength": 5.0e6, "tolerance": 0.05, "max_iterations": 5, "start_factor": 0.05},
  "fiber_tension": {},
  "pullout": {},
  "test": {"platen_speed": 0.25, "max_axial_strain": 0.01, "post_peak_stress_fraction": 0.7}
})json";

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

lab::CalibrationTargets targets_from(const Json& j, const std::string& path) {
  io::require_keys(j, path, {"youngs_modulus", "ucs", "poisson_ratio", "modulus_tolerance", "ucs_tolerance",
                             "poisson_tolerance", "max_iterations"});
  lab::CalibrationTargets t;
  auto get = [&](const char* k, double fallback) { return j.contains(k) ? io::number(j, path, k) : fallback; };
  t.youngs_modulus = get("youngs_modulus", 0.0);
  t.ucs = get("ucs", 0.0);
  t.poisson_ratio = get("poisson_ratio", -1.0);
  t.modulus_tolerance = get("modulus_tolerance", t.modulus_tolerance);
  t.ucs_tolerance = get("ucs_tolerance", t.ucs_tolerance);
  t.poisson_tolerance = get("poisson_tolerance", t.poisson_tolerance);
  const double it = get("max_iterations", t.max_iterations);
  require(it >= 1 && it == std::floor(it), path + ".max_iterations", "a whole number >= 1", it);
  t.max_iterations = static_cast<int>(it);
  t.validate(path + ".");
  return t;
}

int run(const examples::Options& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Json config = examples::read_config(kDefaultConfig, opt.config_path, {"mortar", "concrete", "groups"});
  io::require_keys(config, "config", {"description", "groups", "mortar", "concrete", "check_fiber", "fiber_modulus",
                                      "mortar_targets", "mortar_start", "concrete_targets", "pullout_targets",
                                      "fiber_tension", "pullout", "test"});
  const specimen::SpecimenGroups start = io::study_or_group_table(config.at("groups"), "config.groups");

  lab::CalibrationChainParams p;
  const Json& fm = examples::object(config, "config", "fiber_modulus");
  io::require_keys(fm, "config.fiber_modulus", {"target", "tolerance"});
  p.fiber_modulus = io::number(fm, "config.fiber_modulus", "target");
  p.fiber_modulus_tolerance = io::number(fm, "config.fiber_modulus", "tolerance");
  p.mortar = targets_from(examples::object(config, "config", "mortar_targets"), "config.mortar_targets");
  p.concrete = targets_from(examples::object(config, "config", "concrete_targets"), "config.concrete_targets");
  const Json& ms = examples::object(config, "config", "mortar_start");
  io::require_keys(ms, "config.mortar_start", {"modulus_factor", "strength_factor", "stiffness_ratio"});
  p.mortar_start = {io::number(ms, "config.mortar_start", "modulus_factor"),
                    io::number(ms, "config.mortar_start", "strength_factor"),
                    io::number(ms, "config.mortar_start", "stiffness_ratio")};
  const Json& pt = examples::object(config, "config", "pullout_targets");
  io::require_keys(pt, "config.pullout_targets", {"shear_strength", "tolerance", "max_iterations", "start_factor"});
  p.pullout_shear_strength = io::number(pt, "config.pullout_targets", "shear_strength");
  p.pullout_tolerance = io::number(pt, "config.pullout_targets", "tolerance");
  p.pullout_max_iterations = static_cast<int>(io::number(pt, "config.pullout_targets", "max_iterations"));
  p.pullout_start_factor = io::number(pt, "config.pullout_targets", "start_factor");
  p.fiber_tension = io::params_from_json<lab::FiberTensionParams>(config.at("fiber_tension"), "config.fiber_tension");
  p.pullout = io::params_from_json<lab::PullOutParams>(config.at("pullout"), "config.pullout");
  lab::UniaxialCompressionParams test_defaults;
  test_defaults.progress = !opt.quiet;
  p.test = lab::uniaxial_params_from_json(examples::object(config, "config", "test"), "config.test", test_defaults);
  p.progress = !opt.quiet;
  p.validate();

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
  return examples::run_example("calibrate_chain", kDefaultConfig, "out/calibrate_chain", argc, argv, run, true);
}
