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
// Default: the mortar stage on a Ø10 × 20 mm matrix-only cylinder (about 1 000 balls), from the
// study's table with a tenth of its bond strengths, to E = 20 GPa, UCS = 45 MPa, ν = 0.18 — the
// ν a specimen this small reaches with κ ≤ 3 (docs/lab.md §4).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/group_table_json.hpp>
#include <sfrcdem/io/json_params.hpp>
#include <sfrcdem/lab/calibration.hpp>
#include <sfrcdem/specimen/builder.hpp>
#include <sfrcdem/version.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

const char* kDefaultConfig = R"json({
  "description": "Mortar stage: fit matrix-matrix moduli, strengths and kappa to E, UCS and nu",
  "specimen": {
    "description": "calibration cylinder: mortar, 10 mm x 20 mm",
    "seed": 2026,
    "domain": {"shape": "cylinder", "diameter": 0.010, "height": 0.020},
    "aggregate": {"volume_fraction": 0.0},
    "fiber": {"volume_fraction": 0.0},
    "matrix": {"min_radius": 0.00045, "max_radius": 0.00072, "target_porosity": 0.43, "density": 3000.0}
  },
  "specimen_file": "",
  "groups": "study",
  "stage": {
    "modulus_groups": ["matrix-matrix"],
    "strength_groups": ["matrix-matrix"],
    "stiffness_ratio_groups": ["matrix-matrix"],
    "fit_stiffness_ratio": true
  },
  "start": {"modulus_factor": 1.0, "strength_factor": 0.1, "stiffness_ratio": 1.5},
  "targets": {
    "youngs_modulus": 20.0e9,
    "ucs": 45.0e6,
    "poisson_ratio": 0.18,
    "modulus_tolerance": 0.03,
    "ucs_tolerance": 0.03,
    "poisson_tolerance": 0.015,
    "max_iterations": 6,
    "stiffness_ratio_min": 1.0,
    "stiffness_ratio_max": 10.0
  },
  "test": {
    "platen_speed": 0.125,
    "max_axial_strain": 0.02,
    "post_peak_stress_fraction": 0.7,
    "local_damping": 0.7,
    "relax_steps": 2000,
    "record_interval": 50,
    "time_step_safety": 0.5,
    "platen_contact": {"effective_modulus": 100.0e9, "stiffness_ratio": 1.5, "friction": 0.0}
  }
})json";

double number_or(const Json& j, const std::string& path, const char* key, double fallback) {
  return j.contains(key) ? io::number(j, path, key) : fallback;
}

int run(const examples::Options& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Json config = examples::read_config(kDefaultConfig, opt.config_path, {"specimen", "groups"});
  io::require_keys(config, "config",
                   {"description", "specimen", "specimen_file", "groups", "stage", "start", "targets", "test"});
  const specimen::SpecimenGroups base = io::study_or_group_table(config.at("groups"), "config.groups");

  const Json& st = examples::object(config, "config", "stage");
  io::require_keys(st, "config.stage", {"modulus_groups", "strength_groups", "stiffness_ratio_groups", "fit_stiffness_ratio"});
  lab::GroupScaling sel;
  sel.modulus_groups = examples::names(st.at("modulus_groups"), "config.stage.modulus_groups");
  sel.strength_groups = examples::names(st.at("strength_groups"), "config.stage.strength_groups");
  sel.stiffness_ratio_groups = examples::names(st.at("stiffness_ratio_groups"), "config.stage.stiffness_ratio_groups");
  if (!st.at("fit_stiffness_ratio").is_boolean()) throw InputError("config.stage.fit_stiffness_ratio must be true or false");
  sel.set_stiffness_ratio = st.at("fit_stiffness_ratio").get<bool>();

  const Json& tj = examples::object(config, "config", "targets");
  io::require_keys(tj, "config.targets", {"youngs_modulus", "ucs", "poisson_ratio", "modulus_tolerance", "ucs_tolerance",
                                          "poisson_tolerance", "max_iterations", "stiffness_ratio_min", "stiffness_ratio_max"});
  lab::CalibrationTargets targets;
  targets.youngs_modulus = number_or(tj, "config.targets", "youngs_modulus", 0.0);
  targets.ucs = number_or(tj, "config.targets", "ucs", 0.0);
  targets.poisson_ratio = number_or(tj, "config.targets", "poisson_ratio", -1.0);
  targets.modulus_tolerance = number_or(tj, "config.targets", "modulus_tolerance", targets.modulus_tolerance);
  targets.ucs_tolerance = number_or(tj, "config.targets", "ucs_tolerance", targets.ucs_tolerance);
  targets.poisson_tolerance = number_or(tj, "config.targets", "poisson_tolerance", targets.poisson_tolerance);
  const double iterations = number_or(tj, "config.targets", "max_iterations", targets.max_iterations);
  require(iterations >= 1 && iterations == std::floor(iterations) && iterations < 1000, "config.targets.max_iterations",
          "a whole number in [1, 999]", iterations);
  targets.max_iterations = static_cast<int>(iterations);
  targets.stiffness_ratio_min = number_or(tj, "config.targets", "stiffness_ratio_min", targets.stiffness_ratio_min);
  targets.stiffness_ratio_max = number_or(tj, "config.targets", "stiffness_ratio_max", targets.stiffness_ratio_max);
  if (!sel.set_stiffness_ratio && targets.fits_poisson())
    throw InputError("config.targets.poisson_ratio needs config.stage.fit_stiffness_ratio = true (or remove it)");
  targets.validate("config.targets.");

  const Json& sj = examples::object(config, "config", "start");
  io::require_keys(sj, "config.start", {"modulus_factor", "strength_factor", "stiffness_ratio"});
  lab::MicroScaling start;
  start.modulus_factor = number_or(sj, "config.start", "modulus_factor", 1.0);
  start.strength_factor = number_or(sj, "config.start", "strength_factor", 1.0);
  const double table_kappa = sel.stiffness_ratio_groups.empty()
                                 ? 1.5
                                 : lab::group_stiffness_ratio(base, sel.stiffness_ratio_groups.front());
  start.stiffness_ratio = number_or(sj, "config.start", "stiffness_ratio", table_kappa);

  lab::UniaxialCompressionParams defaults;
  defaults.progress = false;
  const lab::UniaxialCompressionParams test =
      lab::uniaxial_params_from_json(examples::object(config, "config", "test"), "config.test", defaults);

  // The specimen, built or loaded.
  const Json& file = config.at("specimen_file");
  if (!file.is_string()) throw InputError("config.specimen_file must be a path (a string; \"\" to build the specimen)");
  specimen::Specimen s;
  const bool built = file.get<std::string>().empty();
  if (built) {
    specimen::BuildOptions b;
    b.progress = !opt.quiet;
    s = specimen::build_specimen(specimen::spec_from_json(examples::object(config, "config", "specimen"), "config.specimen"), b);
  } else {
    s = specimen::load_specimen(file.get<std::string>());
  }
  const std::filesystem::path out(opt.out_dir);
  if (built) specimen::save_specimen(s, out / "specimen.json");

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
  results["specimen"] = {{"source", built ? "built" : "loaded"},
                         {"particles", s.particles.size()},
                         {"matrix_porosity", s.report.matrix_porosity.achieved},
                         {"locked_in_mean_stress_pa", s.report.mean_stress}};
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

int main(int argc, char** argv) { return examples::run_example("calibrate", kDefaultConfig, "out/calibrate", argc, argv, run); }
