// fiber_tests — the study's two fibre calibration tests (docs/fiber_tests.md):
//   1. fibre direct tension (lab/fiber_tension.hpp; docs/study.md §5.1): a 30-ball fibre
//      with the fibre bond of the group table (study: Ē* 203 GPa, σ̄c 3500 MPa), ends pulled apart;
//   2. single-fibre pull-out (lab/pullout.hpp; §5.4) from a small matrix cylinder
//      (default 10 mm × 20 mm, 6 + 4 fibre balls) with the group table's fibre–matrix soft bond.
//
//   fiber_tests [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
// Writes DIR/results.json (E_fibre, tensile strength, peak pull-out load, slip at peak, initial
// slope, ..., the config and the sfrcdem version), DIR/fiber_tension.csv (force–elongation) and
// DIR/pullout.csv (load–slip–displacement). Config keys: "groups" ("study" or a group table in the
// JSON form of io/group_table_json.hpp), "fiber_matrix_bonded" (parameters merged into the
// fibre–matrix group's bonded soft bond, e.g. a calibration's strengths), "fiber_tension" and
// "pullout" (the parameter structs' fields, SI units), "run_tension"/"run_pullout" (true/false).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/group_table_json.hpp>
#include <sfrcdem/io/json_params.hpp>
#include <sfrcdem/lab/fiber_tension.hpp>
#include <sfrcdem/lab/pullout.hpp>
#include <sfrcdem/version.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

// The defaults: the study's parameters throughout. With them the pull-out's interface (Table 3:
// c = 450 MPa on a λ = 2 section, ~1.3 kN per bond) is far stronger than the fibre (2.75 kN), so
// the fibre ruptures before it debonds (results.json: pullout.fiber_ruptured) — a finding for the
// calibration, not a failure of the run. Set "fiber_matrix_bonded" to try other interfaces.
const char* kDefaultConfig = R"({
  "description": "fibre direct tension (30 balls) and a small single-fibre pull-out, study parameters",
  "groups": "study",
  "fiber_matrix_bonded": {},
  "run_tension": true,
  "run_pullout": true,
  "fiber_tension": {
    "ball_count": 30,
    "ball_radius": 0.0005,
    "density": 7800.0,
    "pull_speed": 0.25,
    "record_stride": 20
  },
  "pullout": {
    "matrix_diameter": 0.010,
    "matrix_height": 0.020,
    "embedded_length": 0.006,
    "free_length": 0.004,
    "pull_speed": 0.25,
    "max_displacement": 0.0002,
    "seed": 1,
    "record_stride": 10
  }
})";

bool flag(const Json& config, const std::string& key) {
  const Json& v = config.at(key);
  if (!v.is_boolean()) throw InputError("config." + key + " must be true or false");
  return v.get<bool>();
}

/// The group table in JSON form, with the fibre–matrix bonded overrides applied.
Json groups_json(const Json& config) {
  Json table = io::named_or_group_table_json(config.at("groups"), "config.groups");
  const Json& over = config.at("fiber_matrix_bonded");
  if (!over.is_object()) throw InputError("config.fiber_matrix_bonded must be a JSON object");
  for (const auto& [key, value] : over.items()) {
    if (!value.is_number()) throw InputError("config.fiber_matrix_bonded." + key + " must be a number");
    lab::set_group_param(table, "fiber", "matrix", "bonded", key, value.get<double>());
  }
  return table;
}

int run(const examples::Options& opt) {
  const auto start = std::chrono::steady_clock::now();
  const Json config = examples::read_config(kDefaultConfig, opt.config_path, {"groups"});
  io::require_keys(config, "config",
                   {"description", "groups", "fiber_matrix_bonded", "run_tension", "run_pullout", "fiber_tension",
                    "pullout"});
  const specimen::SpecimenGroups groups =
      io::group_table_from_json_as<SfrcGroups>(groups_json(config), config.at("groups").is_object() ? "config.groups" : "");
  const auto tension_params = io::params_from_json<lab::FiberTensionParams>(config.at("fiber_tension"), "config.fiber_tension");
  const auto pullout_params = io::params_from_json<lab::PullOutParams>(config.at("pullout"), "config.pullout");
  const bool do_tension = flag(config, "run_tension"), do_pullout = flag(config, "run_pullout");
  const std::filesystem::path out(opt.out_dir);

  Json results = {{"sfrcdem_version", version_string}, {"config", config}, {"threads_used", core::threads_used(opt.threads)}};
  if (do_tension) {
    if (!opt.quiet) std::fprintf(stderr, "fiber_tests: fibre direct tension, %d balls\n", tension_params.ball_count);
    const lab::FiberTensionResult t = lab::run_fiber_tension(tension_params, groups, !opt.quiet);
    results["fiber_tension"] = t.to_json();
    results["youngs_modulus_fiber_pa"] = t.youngs_modulus;
    results["tensile_strength_fiber_pa"] = t.tensile_strength;
    io::write_file_atomically(out / "fiber_tension.csv", t.csv());
    if (!opt.quiet)
      std::printf("fiber_tests: tension: E_fibre %.4g GPa (analytic %.4g), strength %.4g MPa (analytic %.4g), "
                  "strain at break %.4g, %zu bonds broken, %.2f s\n",
                  t.youngs_modulus / 1e9, t.analytic_modulus / 1e9, t.tensile_strength / 1e6,
                  t.analytic_strength / 1e6, t.strain_at_break, t.bonds_broken, t.wall_seconds);
  }
  if (do_pullout) {
    if (!opt.quiet) std::fprintf(stderr, "fiber_tests: building the pull-out block\n");
    const lab::PullOutSpecimen s = lab::make_pullout_specimen(pullout_params, !opt.quiet);
    if (!opt.quiet)
      std::fprintf(stderr, "fiber_tests: pull-out block of %zu particles, %zu interface bonds; pulling\n",
                   s.specimen.particles.size(), s.interface_bonds);
    const lab::PullOutResult p = lab::run_pullout(s, pullout_params, groups, !opt.quiet);
    results["pullout"] = p.to_json();
    results["peak_pullout_load_n"] = p.peak_load;
    results["slip_at_peak_m"] = p.slip_at_peak;
    results["initial_slope_n_per_m"] = p.initial_slope;
    io::write_file_atomically(out / "pullout.csv", p.csv());
    if (!opt.quiet)
      std::printf("fiber_tests: pull-out: peak %.4g N at slip %.4g mm (end %.4g mm), initial slope %.4g N/mm, "
                  "fibre %s (rupture load %.4g N), interface bonds %zu intact / %zu softening / %zu broken of %zu, "
                  "%.1f s\n",
                  p.peak_load, p.slip_at_peak * 1e3, p.end_displacement_at_peak * 1e3, p.initial_slope / 1e3,
                  p.fiber_ruptured ? "RUPTURED" : "intact", p.fiber_rupture_load, p.intact, p.softening, p.broken,
                  p.interface_bonds, p.build_seconds + p.run_seconds);
  }
  results["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::write_file_atomically(out / "results.json", results.dump(2) + "\n");
  if (!opt.quiet) std::printf("fiber_tests: wrote %s\n", opt.out_dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::run_example("fiber_tests", kDefaultConfig, "out/fiber_tests", argc, argv, run);
}
