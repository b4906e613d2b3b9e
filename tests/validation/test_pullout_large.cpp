// Pull-out on the largest block that runs in minutes (label 'validation', not in the default
// suite): a 1 mm fibre embedded 20 mm (20 balls) in a 20 mm × 30 mm matrix cylinder (~6 000
// balls), 5 mm free. The study's block (a 50 mm fibre in 100 mm × 80 mm) would be ~10⁶ balls.
//  - with the study's interface (Table 3) the fibre breaks before the interface debonds (V8's
//    bound: the pull-out is not meaningful with these parameters);
//  - with a weak interface (c = 20 MPa, σc = 15 MPa) it pulls out: peak below the rupture load and
//    the capacity bound, load back to ~0 without friction.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/pullout.hpp"

using namespace sfrcdem;

namespace {
lab::PullOutParams large_block() {
  lab::PullOutParams p;
  p.matrix_diameter = 0.020;
  p.matrix_height = 0.030;
  p.embedded_length = 0.020;
  p.free_length = 0.005;
  p.hold_hole_radius = 0.004;
  p.max_displacement = 0.3e-3;
  return p;
}
void print(const char* what, const lab::PullOutResult& r) {
  std::printf("%s: %zu particles, %zu interface bonds, peak %.4g N at slip %.4g mm, slope %.4g N/mm, capacity %.4g N, "
              "ruptured %d (tension %zu, shear %zu), final %.4g N, build %.1f s, run %.1f s\n",
              what, r.particles, r.interface_bonds, r.peak_load, r.slip_at_peak * 1e3, r.initial_slope / 1e3,
              r.interface_capacity, r.fiber_ruptured ? 1 : 0, r.fiber_link_breaks_tension, r.fiber_link_breaks_shear,
              r.final_load, r.build_seconds, r.run_seconds);
}
}  // namespace

TEST_CASE("large pull-out block: the study's interface outlasts the fibre, a weak interface pulls out") {
  const lab::PullOutParams p = large_block();
  const lab::PullOutSpecimen s = lab::make_pullout_specimen(p);
  CHECK(s.embedded_balls == 20);
  const lab::PullOutResult study = lab::run_pullout(s, p, io::study_group_table());
  print("study interface", study);
  CHECK(study.fiber_ruptured);
  CHECK(study.peak_load <= 1.01 * study.fiber_rupture_load);
  CHECK(study.broken < study.interface_bonds);

  io::Json t = io::study_group_table_json();
  for (const char* which : {"bonded", "unbonded"}) {
    lab::set_group_param(t, "fiber", "matrix", which, "bond_cohesion", 20e6);
    lab::set_group_param(t, "fiber", "matrix", which, "bond_tensile_strength", 15e6);
    lab::set_group_param(t, "fiber", "matrix", which, "bond_friction_angle", 0.0);
    lab::set_group_param(t, "fiber", "matrix", which, "friction", 0.0);
  }
  const lab::PullOutResult weak = lab::run_pullout(
      s, p, io::group_table_from_json_as<SfrcGroups>(t));
  print("weak interface", weak);
  CHECK_FALSE(weak.fiber_ruptured);
  CHECK(weak.peak_load < weak.fiber_rupture_load);
  CHECK(weak.peak_load <= weak.interface_capacity);
  CHECK(weak.intact + weak.softening == 0);
  CHECK(std::abs(weak.final_load) < 0.02 * weak.peak_load);
}
