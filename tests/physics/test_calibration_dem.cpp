// lab/calibration.hpp on a real DEM measure: the uniaxial compression test of a small
// matrix-only box (6 mm × 6 mm × 12 mm, about 270 balls at porosity 0.45, its jamming porosity), starting from the study's matrix group
// with a tenth of its bond strengths, fitted to E = 15 GPa, UCS = 20 MPa and ν = 0.18 by scaling
// the moduli and strengths of "matrix-matrix" and setting its κ. It must converge within a few
// measurements, and the fitted table must reproduce its last measurement exactly when the test
// is run again (same input → same output).
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "support/approx.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;

TEST_CASE("calibration: a small DEM specimen is fitted to E, UCS and nu") {
  const specimen::Specimen s = specimen::build_specimen(specimen::spec_from_json(io::Json::parse(R"({
    "seed": 5,
    "domain": {"shape": "box", "size": [0.006, 0.006, 0.012]},
    "aggregate": {"volume_fraction": 0.0},
    "fiber": {"volume_fraction": 0.0},
    "matrix": {"target_porosity": 0.46}
  })")));
  const specimen::SpecimenGroups base = lab::scale_group_strengths(io::study_group_table(), {"matrix-matrix"}, 0.1);
  lab::UniaxialCompressionParams test;
  test.platen_speed = 0.15;  // 12.5 1/s, as the 0.2 m/s of the 16 mm box in test_uniaxial_compression
  test.record_interval = 25;
  lab::GroupScaling sel;  // the mortar stage: everything on "matrix-matrix"
  std::vector<double> seconds;
  auto measure = lab::compression_measure(s, base, sel, test,
                                          [&](const lab::MicroScaling&, const lab::UniaxialCompressionResult& r) {
                                            seconds.push_back(r.wall_seconds);
                                          });
  lab::CalibrationTargets t;
  t.youngs_modulus = 15e9, t.ucs = 20e6, t.poisson_ratio = 0.18;
  t.modulus_tolerance = 0.03, t.ucs_tolerance = 0.05, t.poisson_tolerance = 0.015;
  t.max_iterations = 6;
  const lab::CalibrationResult r = lab::calibrate(measure, t, {1.0, 1.0, lab::group_stiffness_ratio(base, "matrix-matrix")});
  for (std::size_t k = 0; k < r.history.size(); ++k) {
    const lab::CalibrationStep& h = r.history[k];
    MESSAGE("measurement " << k + 1 << ": moduli x" << h.params.modulus_factor << ", strengths x" << h.params.strength_factor
                           << ", kappa " << h.params.stiffness_ratio << " -> E " << h.measured.youngs_modulus / 1e9
                           << " GPa, nu " << h.measured.poisson_ratio << ", UCS " << h.measured.ucs / 1e6 << " MPa ("
                           << seconds[k] << " s)");
  }
  CHECK(s.particles.size() > 200);
  REQUIRE(r.converged);
  CHECK(r.history.size() <= 5);
  CHECK(r.measured.youngs_modulus == approx(15e9).epsilon(0.03));
  CHECK(r.measured.ucs == approx(20e6).epsilon(0.05));
  CHECK(std::abs(r.measured.poisson_ratio - 0.18) <= 0.015);
  // The first measurement was far off (a tenth of the study's strengths still gives ~34 MPa).
  CHECK(std::abs(r.history.front().measured.ucs / 20e6 - 1.0) > 0.2);
  // The fitted table, applied and tested again, gives its last measurement bit for bit.
  const auto again = lab::uniaxial_compression(s, lab::scale_groups(base, sel, r.params), test);
  CHECK(again.youngs_modulus == r.measured.youngs_modulus);
  CHECK(again.ucs == r.measured.ucs);
  CHECK(again.poisson_ratio == r.measured.poisson_ratio);
}
