// lab/pullout.hpp: bad parameters are InputErrors naming the field; the axial capacity of one
// interface bond matches its closed form; group-table edits name what they cannot find.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "support/approx.hpp"
#include "support/errors.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/pullout.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

namespace {
std::string validate_with(void (*change)(lab::PullOutParams&)) {
  lab::PullOutParams p;
  change(p);
  return input_error_of([&] { p.validate(); });
}
}  // namespace

TEST_CASE("bad pull-out parameters give an InputError naming the field") {
  CHECK(validate_with([](lab::PullOutParams&) {}).empty());
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.embedded_length = 0.019; }), "pullout.embedded_length"));
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.embedded_length = 0.0002; }), "pullout.embedded_length"));
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.matrix_diameter = 0.004; }), "pullout.matrix_diameter"));
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.hold_hole_radius = 0.006; }), "pullout.hold_hole_radius"));
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.pull_speed = -1.0; }), "pullout.pull_speed"));
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.slope_high = 0.05; }), "pullout.slope_high"));
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.matrix_porosity = 0.7; }), "pullout.matrix_porosity"));
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.fiber_ball_radius = 0.0; }), "pullout.fiber_ball_radius"));
  CHECK(contains(validate_with([](lab::PullOutParams& p) { p.time_step_safety = 1.0; }), "pullout.time_step_safety"));
  CHECK(contains(input_error_of([] {
                   io::params_from_json<lab::PullOutParams>(io::Json{{"embeded_length", 0.005}}, "config.pullout");
                 }),
                 "config.pullout.embeded_length"));
}

TEST_CASE("the axial capacity of an interface bond matches its closed form") {
  contact::SoftBondParams prm;
  prm.bond_tensile_strength = 10e6;
  prm.bond_cohesion = 20e6;
  contact::SoftBondState s;
  s.kn = 3e13, s.ks = 2e13;
  s.section.radius = std::sqrt(3e-6 / std::numbers::pi);  // A = 3e-6 m²
  // Radial normal: pure shear, C = c·A.
  CHECK(lab::interface_axial_capacity(prm, s, 0.0) == approx(20e6 * 3e-6).epsilon(1e-12));
  // Matrix ball straight below the fibre ball: pure opening, C = σc·A.
  CHECK(lab::interface_axial_capacity(prm, s, -1.0) == approx(10e6 * 3e-6).epsilon(1e-12));
  // Straight above, φ = 0: pure closing, no failure.
  CHECK(std::isinf(lab::interface_axial_capacity(prm, s, 1.0)));
  // 45°, opening: σ = kn δ/√2 reaches σc at δ_t = 4.714e-7 m, τ = ks δ/√2 reaches c at δ_s = 1.414e-6 m;
  // C = A (kn + ks)/2 · δ_t.
  const double h = std::sqrt(0.5);
  const double delta_t = 10e6 / (3e13 * h);
  CHECK(lab::interface_axial_capacity(prm, s, -h) == approx(3e-6 * 2.5e13 * delta_t).epsilon(1e-12));
  // 45°, closing, φ = 40°: τc = c + tan φ σ grows faster than τ (ks < tan φ kn): unbounded.
  prm.bond_friction_angle = 40.0;
  CHECK(std::isinf(lab::interface_axial_capacity(prm, s, h)));
  prm.bond_friction_angle = 30.0;
  // 60° from the axis (cos = 0.5), closing, φ = 30°: δ_s = c/(ks·0.866 − tan 30°·kn·0.5).
  const double sn = std::sqrt(0.75), delta_s = 20e6 / (2e13 * sn - std::tan(std::numbers::pi / 6) * 3e13 * 0.5);
  CHECK(lab::interface_axial_capacity(prm, s, 0.5) ==
        approx(3e-6 * (3e13 * 0.25 + 2e13 * 0.75) * delta_s).epsilon(1e-12));
}

TEST_CASE("group-table edits and the interface law are checked, naming the group") {
  io::Json t = io::study_group_table_json();
  lab::set_group_param(t, "matrix", "fiber", "bonded", "bond_cohesion", 1e6);  // either phase order
  const auto g = io::group_table_from_json_as<SfrcGroups>(t);
  const auto choice = g.groups()[g.group(specimen::kFiberPhase, specimen::kMatrixPhase)].bonded;
  CHECK(g.params<2>()[choice.params].bond_cohesion == 1e6);
  CHECK(contains(input_error_of([&] { lab::set_group_param(t, "fiber", "aggregate", "bonded", "bond_cohesion", 1.0); }),
                 "groups.fiber-aggregate.bonded"));
  CHECK(contains(input_error_of([&] { lab::set_group_param(t, "fibre", "matrix", "bonded", "bond_cohesion", 1.0); }),
                 "fibre"));
}
