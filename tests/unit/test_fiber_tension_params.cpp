// lab/fiber_tension.hpp: bad parameters are InputErrors naming the field; the group table lookup
// names the group; the JSON form round-trips and names unknown keys; to_json carries the results.
#include <doctest/doctest.h>

#include <string>

#include "support/approx.hpp"
#include "support/errors.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/fiber_tension.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

TEST_CASE("bad fibre tension parameters give an InputError naming the field") {
  const contact::LinearParallelBondParams bond = lab::group_bond_params(io::study_group_table());
  auto run_with = [&](auto change) {
    lab::FiberTensionParams p;
    change(p);
    return input_error_of([&] { lab::run_fiber_tension(p, bond); });
  };
  CHECK(contains(run_with([](auto& p) { p.ball_count = 1; }), "fiber_tension.ball_count"));
  CHECK(contains(run_with([](auto& p) { p.ball_radius = -1e-3; }), "fiber_tension.ball_radius"));
  CHECK(contains(run_with([](auto& p) { p.pull_speed = 0.0; }), "fiber_tension.pull_speed"));
  CHECK(contains(run_with([](auto& p) { p.local_damping = 1.0; }), "fiber_tension.local_damping"));
  CHECK(contains(run_with([](auto& p) { p.time_step_safety = 0.9; }), "fiber_tension.time_step_safety"));
  CHECK(contains(run_with([](auto& p) { p.fit_high = 0.05; }), "fiber_tension.fit_high"));
  CHECK(contains(run_with([](auto& p) { p.record_stride = 0; }), "fiber_tension.record_stride"));
  contact::LinearParallelBondParams weak = bond;
  weak.bond_tensile_strength = 0.0;
  CHECK(contains(input_error_of([&] { lab::run_fiber_tension(lab::FiberTensionParams{}, weak); }),
                 "bond.bond_tensile_strength"));
  weak = bond;
  weak.bond_effective_modulus = -1.0;
  CHECK(contains(input_error_of([&] { lab::run_fiber_tension(lab::FiberTensionParams{}, weak); }),
                 "bond.bond_effective_modulus"));
}

TEST_CASE("the fibre bond is read from a group table, naming a missing or wrong group") {
  const auto table = io::study_group_table();
  const contact::LinearParallelBondParams b = lab::group_bond_params(table);
  CHECK(b.bond_effective_modulus == 203e9);
  CHECK(b.bond_tensile_strength == 3500e6);
  CHECK(b.bond_radius_multiplier == 1.0);
  CHECK(contains(input_error_of([&] { lab::group_bond_params(table, "fibre-fibre"); }), "fibre-fibre"));
  // fiber-matrix's bonded law is the soft bond, not the fibre's parallel bond.
  CHECK(contains(input_error_of([&] { lab::group_bond_params(table, "fiber-matrix"); }), "groups.fiber-matrix.bonded"));
}

TEST_CASE("fibre tension parameters read from JSON: defaults kept, unknown keys named") {
  const auto p = io::params_from_json<lab::FiberTensionParams>(io::Json{{"ball_count", 12}, {"pull_speed", 0.1}},
                                                               "config.fiber_tension");
  CHECK(p.ball_count == 12);
  CHECK(p.pull_speed == 0.1);
  CHECK(p.ball_radius == 0.5e-3);
  CHECK(contains(input_error_of([] {
                   io::params_from_json<lab::FiberTensionParams>(io::Json{{"ball_cuont", 12}}, "config.fiber_tension");
                 }),
                 "config.fiber_tension.ball_cuont"));
  CHECK(contains(input_error_of([] {
                   io::params_from_json<lab::FiberTensionParams>(io::Json{{"ball_count", 1}}, "config.fiber_tension");
                 }),
                 "config.fiber_tension.ball_count"));
}

TEST_CASE("the tension result's JSON and CSV carry the measured figures with units") {
  lab::FiberTensionParams p;
  p.ball_count = 5;
  p.record_stride = 50;
  const lab::FiberTensionResult r = lab::run_fiber_tension(p, lab::group_bond_params(io::study_group_table()));
  const io::Json j = r.to_json();
  CHECK(j.at("youngs_modulus_pa").get<double>() == r.youngs_modulus);
  CHECK(j.at("tensile_strength_pa").get<double>() == r.tensile_strength);
  CHECK(j.at("initial_length_m").get<double>() == approx(4e-3).epsilon(1e-12));
  CHECK(j.at("bonds_broken").get<std::size_t>() == r.bonds_broken);
  CHECK(j.at("params").at("ball_count").get<int>() == 5);
  const std::string csv = r.csv();
  CHECK(csv.rfind("time_s,elongation_m,strain,force_n,stress_pa", 0) == 0);
  CHECK(r.samples.size() > 10);
}
