// Single-fibre pull-out (lab/pullout.hpp; docs/study.md §5.4, docs/targets.md §4): on a small
// block (7 mm × 14 mm, ~340 matrix balls, a fibre of 6 embedded + 3 free balls of r = 0.5 mm) with
// interface strengths scaled down so that the interface, not the fibre, fails:
//  - the peak stays below the fibre rupture load σ̄c·πr² and below the sum of the interface bonds'
//    axial capacities, and with a compliant interface it comes close to that sum;
//  - without friction the load returns to ~0 once every bond is gone;
//  - doubling the strengths doubles the peak; a longer embedment raises it; halving the pulling
//    speed hardly changes it.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "support/approx.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/pullout.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

namespace {
lab::PullOutParams small_block(double embedded_length = 0.006) {
  lab::PullOutParams p;
  p.matrix_diameter = 0.007;
  p.matrix_height = 0.014;
  p.embedded_length = embedded_length;
  p.free_length = 0.003;
  p.hold_hole_radius = 0.002;
  return p;
}
/// The study's table with the fibre–matrix soft bond's strengths, bonded stiffness and friction
/// replaced (friction angle 0, so τc = c and the capacity bound is exact in shear).
specimen::SpecimenGroups interface(double cohesion, double tensile, double modulus = 20e9, double friction = 0.0) {
  io::Json t = io::study_group_table_json();
  for (const char* which : {"bonded", "unbonded"}) {
    lab::set_group_param(t, "fiber", "matrix", which, "bond_cohesion", cohesion);
    lab::set_group_param(t, "fiber", "matrix", which, "bond_tensile_strength", tensile);
    lab::set_group_param(t, "fiber", "matrix", which, "bond_friction_angle", 0.0);
    lab::set_group_param(t, "fiber", "matrix", which, "friction", friction);
  }
  lab::set_group_param(t, "fiber", "matrix", "bonded", "effective_modulus", modulus);
  return io::group_table_from_json_as<SfrcGroups>(t);
}
constexpr double kRupture = 3500e6 * std::numbers::pi * 0.25e-6;  // σ̄c·πr², the study's fibre [N]
}  // namespace

TEST_CASE("pull-out of a weak interface: peak below rupture and capacity, load back to zero without friction") {
  const lab::PullOutParams p = small_block();
  const lab::PullOutSpecimen s = lab::make_pullout_specimen(p);
  CHECK(s.fiber_count == 9);
  CHECK(s.embedded_balls == 6);
  CHECK(s.interface_bonds >= 8);
  CHECK(s.matrix_fixed > 0);
  const lab::PullOutResult r = lab::run_pullout(s, p, interface(20e6, 15e6));
  CHECK(r.fiber_rupture_load == approx(kRupture).epsilon(1e-12));
  CHECK_FALSE(r.fiber_ruptured);
  CHECK(r.peak_load < r.fiber_rupture_load);
  CHECK(r.peak_load <= r.interface_capacity);
  CHECK(r.peak_load > 0.2 * r.interface_capacity);  // a real peak, not noise
  CHECK(r.interface_unbounded == 0);
  // Every bond is gone, friction is zero: the fibre slides out freely.
  CHECK(r.intact + r.softening == 0);
  CHECK(r.broken == r.interface_bonds);
  CHECK(std::abs(r.final_load) < 0.02 * r.peak_load);
  // The slip (exit ball) lags the grip by the free length's stretch, and the curve rises first.
  CHECK(r.slip_at_peak > 0);
  CHECK(r.slip_at_peak < r.end_displacement_at_peak);
  CHECK(r.initial_slope > 0);
  CHECK(r.initial_slope_end > 0);
  CHECK(r.initial_slope > r.initial_slope_end);
  CHECK(r.kinetic_to_work_at_peak < 0.02);  // quasi-static
  // Energy: the interface dissipated what the grip put in, and the ledger closes.
  // Two independent sums of the grip's work: the load–displacement curve's trapezoid
  // (pullout_work) and the integrator's constraint work on the imposed-velocity particles
  // (the ledger's boundary work; the fixed matrix boundary does none).
  const double work = r.energy.at("boundary_work").get<double>();
  MESSAGE("grip work: curve " << r.pullout_work << " J, ledger " << work << " J");
  CHECK(work == approx(r.pullout_work).epsilon(1e-4));  // measured 7e-6 apart
  CHECK(std::abs(r.energy.at("residual").get<double>()) < 0.03 * work);
  // The onset/release mismatch that closes the ledger: per contact event at most ~2κD² with D
  // the step's relative displacement (tests/support/transition_bound.hpp), against a stored
  // ½κδ²; D ≈ v·dt (nanometres) is far below the micrometre overlaps, so (D/δ)² ≪ 1e-3.
  const double transition = r.energy.at("transition").get<double>();
  MESSAGE("transition " << transition << " J of " << work << " J of grip work");
  CHECK(std::abs(transition) < 1e-3 * work);
  const io::Json& fm = r.energy_by_group.at("fiber-matrix");
  CHECK(fm.at("broken").get<double>() + fm.at("softening").get<double>() > 0.0);
  // Same input → same output.
  const lab::PullOutResult again = lab::run_pullout(s, p, interface(20e6, 15e6));
  CHECK(again.peak_load == r.peak_load);
  CHECK(again.csv() == r.csv());
}

TEST_CASE("doubling the soft-bond strengths doubles the pull-out peak") {
  const lab::PullOutParams p = small_block();
  const lab::PullOutSpecimen s = lab::make_pullout_specimen(p);
  const lab::PullOutResult one = lab::run_pullout(s, p, interface(20e6, 15e6));
  const lab::PullOutResult two = lab::run_pullout(s, p, interface(40e6, 30e6));
  CHECK(two.interface_capacity == approx(2 * one.interface_capacity).epsilon(1e-9));
  // Not exactly 2: the matrix keeps its packing forces and frictional contacts, which do not scale
  // with the interface strengths (measured 1.935).
  CHECK(two.peak_load / one.peak_load == approx(2.0).epsilon(0.05));
  CHECK(two.slip_at_peak / one.slip_at_peak == approx(2.0).epsilon(0.1));
  CHECK(two.peak_load < two.fiber_rupture_load);
}

TEST_CASE("a compliant interface carries nearly its full capacity: peak close to the sum of bond capacities") {
  // E* 0.2 GPa instead of 20: the shear-lag length is longer than the embedment, so the bonds
  // reach their strengths together (with the stiff interface the debonding is progressive and the
  // peak is ~40 % of the sum).
  const lab::PullOutParams p = small_block();
  const lab::PullOutResult r = lab::run_pullout(p, interface(2e6, 1.5e6, 0.2e9));
  CHECK(r.peak_load <= r.interface_capacity);
  CHECK(r.peak_load > 0.8 * r.interface_capacity);
  CHECK(r.broken == r.interface_bonds);
}

TEST_CASE("a longer embedment raises the pull-out peak") {
  const lab::PullOutParams short_p = small_block(0.004), long_p = small_block(0.008);
  const lab::PullOutResult a = lab::run_pullout(short_p, interface(20e6, 15e6));
  const lab::PullOutResult b = lab::run_pullout(long_p, interface(20e6, 15e6));
  CHECK(a.embedded_balls == 4);
  CHECK(b.embedded_balls == 8);
  CHECK(b.interface_bonds > a.interface_bonds);
  CHECK(b.peak_load > 1.15 * a.peak_load);
  CHECK(b.peak_load < b.fiber_rupture_load);
}

TEST_CASE("halving the pulling speed changes the pull-out peak by less than 2 percent") {
  lab::PullOutParams fast = small_block(), slow = small_block();
  slow.pull_speed = 0.5 * fast.pull_speed;
  const lab::PullOutSpecimen s = lab::make_pullout_specimen(fast);
  const lab::PullOutResult a = lab::run_pullout(s, fast, interface(20e6, 15e6));
  const lab::PullOutResult b = lab::run_pullout(s, slow, interface(20e6, 15e6));
  CHECK(std::abs(b.peak_load / a.peak_load - 1.0) < 0.02);
  CHECK(std::abs(b.initial_slope / a.initial_slope - 1.0) < 0.1);
}
