// calibrate — automatic fitting of bonded-particle micro-parameters to macro targets with the
// virtual uniaxial compression test (lab/calibration.hpp, docs/lab.md §3).
// One stage of the study's procedure (docs/study.md §5) per run: config.stage names the groups
// whose moduli (E*, Ē*), bond strengths (σ̄c, c̄) and stiffness ratio (κ) are fitted — the mortar
// stage fits "matrix-matrix" on a matrix-only specimen; the concrete stage scales the moduli of
// "matrix-matrix" and "matrix-aggregate" together and the strengths of "matrix-aggregate" on a
// specimen with aggregates, starting from the mortar stage's table ("groups" = its groups.json).
//
//   calibrate [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
// Writes DIR/results.json (targets, every measurement: factors, κ, E, ν, UCS; converged or not;
// the config and the version), DIR/groups.json (the calibrated group table, usable as "groups"
// by compression and shpb) and DIR/stress_strain_<k>.csv for each measurement k.
//
// Default (data/calibrate_default_config.json): the mortar stage on a Ø10 × 20 mm matrix-only cylinder (about 1 000 balls), from the
// study's table with a tenth of its bond strengths, to E = 20 GPa, UCS = 45 MPa, ν = 0.18 — the
// ν a specimen this small reaches with κ ≤ 3 (docs/lab.md §4).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <sfrcdem/data/calibrate_default_config.hpp>
#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/calibration_json.hpp>
#include <sfrcdem/io/group_table_json.hpp>
#include <sfrcdem/lab/calibration.hpp>
#include <sfrcdem/specimen/specimen_source.hpp>
#include <sfrcdem/version.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

int run(const examples::Options& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Json config = io::read_config(data::calibrate_default_config_json, opt.config_path, {"specimen", "groups"});
  io::require_keys(config, "config",
                   {"description", "specimen", "specimen_file", "groups", "stage", "start", "targets", "test"});
  const specimen::SpecimenGroups base = io::study_or_group_table(config.at("groups"), "config.groups");
  const lab::GroupScaling sel = io::calibration_stage_from_json(io::required_object(config, "config", "stage"), "config.stage");
  const lab::CalibrationTargets targets =
      io::params_from_json<lab::CalibrationTargets>(io::required_object(config, "config", "targets"), "config.targets");
  if (!sel.set_stiffness_ratio && targets.fits_poisson())
    throw InputError("config.targets.poisson_ratio needs config.stage.fit_stiffness_ratio = true (or remove it)");
  // κ starts from the table's unless config.start gives it.
  lab::MicroScaling first;
  first.stiffness_ratio =
      sel.stiffness_ratio_groups.empty() ? 1.5 : lab::group_stiffness_ratio(base, sel.stiffness_ratio_groups.front());
  const lab::MicroScaling start =
      io::params_from_json<lab::MicroScaling>(io::required_object(config, "config", "start"), "config.start", first);

  lab::UniaxialCompressionParams defaults;
  defaults.progress = false;
  const lab::UniaxialCompressionParams test =
      io::uniaxial_params_from_json(io::required_object(config, "config", "test"), "config.test", defaults);

  // The specimen, built or loaded.
  const specimen::SpecimenSource source = specimen::specimen_from_config(config, !opt.quiet);
  const specimen::Specimen& s = source.specimen;
  const std::filesystem::path out(opt.out_dir);
  if (source.built) specimen::save_specimen(s, out / "specimen.json");

  // The loop.
  std::size_t k = 0;
  std::vector<Json> runs;
  auto measure = lab::compression_measure(s, base, sel, test, [&](const lab::MicroScaling& m, const lab::UniaxialCompressionResult& r) {
    ++k;
    io::write_file_atomically(out / ("stress_strain_" + std::to_string(k) + ".csv"), lab::curves_csv(r));
    runs.push_back(lab::to_json(r, false));
    if (!opt.quiet)
      std::fprintf(stderr,
                   "calibrate: measurement %zu: moduli x%.4g, strengths x%.4g, kappa %.4g -> E %.4g GPa, nu %.4f, UCS %.4g "
                   "MPa (%zu steps, %.1f s)\n",
                   k, m.modulus_factor, m.strength_factor, m.stiffness_ratio, r.youngs_modulus / 1e9, r.poisson_ratio,
                   r.ucs / 1e6, static_cast<std::size_t>(r.steps), r.wall_seconds);
  });
  const lab::CalibrationResult result = lab::calibrate(measure, targets, start);
  const specimen::SpecimenGroups fitted = lab::scale_groups(base, sel, result.params);

  Json results = lab::to_json(result);
  results["sfrcdem_version"] = version_string;
  results["config"] = config;
  results["fitted"] = {{"modulus_factor", result.params.modulus_factor},
                       {"strength_factor", result.params.strength_factor},
                       {"stiffness_ratio", result.params.stiffness_ratio},
                       {"youngs_modulus_pa", result.measured.youngs_modulus},
                       {"poisson_ratio", result.measured.poisson_ratio},
                       {"ucs_pa", result.measured.ucs}};
  results["runs"] = runs;
  results["specimen"] = specimen::summary_json(source);
  results["threads_requested"] = opt.threads;
  results["threads_used"] = core::threads_used(opt.threads);
  results["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  io::write_file_atomically(out / "groups.json", io::group_table_to_json(fitted).dump(2) + "\n");
  io::write_file_atomically(out / "results.json", results.dump(2) + "\n");
  if (!opt.quiet)
    std::printf("calibrate: %s after %zu measurements: moduli x%.4g, strengths x%.4g, kappa %.4g -> E %.4g GPa, nu %.4f, "
                "UCS %.4g MPa; wrote %s\n",
                result.converged ? "converged" : "NOT converged", result.history.size(), result.params.modulus_factor,
                result.params.strength_factor, result.params.stiffness_ratio, result.measured.youngs_modulus / 1e9,
                result.measured.poisson_ratio, result.measured.ucs / 1e6, opt.out_dir.c_str());
  if (!result.converged)
    std::fprintf(stderr, "calibrate: not within tolerance after %zu measurements (history in %s/results.json)\n",
                 result.history.size(), opt.out_dir.c_str());
  return result.converged ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::run_example("calibrate", data::calibrate_default_config_json, "out/calibrate", argc, argv, run);
}
