// Long quasi-static compression runs (CTest label 'validation', out of the default suite).
//   V20  rate independence: halving the platen speed leaves the UCS within 3 % (Ø20 × 40 mm mortar
//        cylinder, about 8 000 balls, bond strengths a tenth of the study's; ≈ 5 min).
//   V19  the same cylinder: UCS linear in (σ̄c, c̄) within 5 %.
//   §6.2 the study's Table 2–3 matrix on the study's 50 × 100 mm mortar cylinder (≈ 1.3·10⁵ balls;
//        hours on one core): E, ν and UCS reported; the BPM relation UCS ≈ 1.1–1.3 σ̄c of
//        Potyondy & Cundall (2004) checked loosely (1.0–1.7 σ̄c), which is what makes the study's
//        σ̄c = 250 MPa a red flag for a 40–50 MPa mortar.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "support/approx.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;

namespace {
specimen::Specimen mortar(double diameter, double height, double porosity) {
  return specimen::build_specimen(
      specimen::spec_from_json(io::Json::parse(R"({"seed": 2025, "domain": {"shape": "cylinder", "diameter": )" +
                                               std::to_string(diameter) + R"(, "height": )" + std::to_string(height) +
                                               R"(}, "aggregate": {"volume_fraction": 0.0}, "fiber": {"volume_fraction": 0.0},
                                               "matrix": {"target_porosity": )" + std::to_string(porosity) + "}}")),
      {.progress = true});
}
}  // namespace

TEST_CASE("validation compression: V20 and V19 on a 20 x 40 mm mortar cylinder") {
  // 0.42 left this mould unjammed (packing pressure ~0; equilibration stalled at a ratio of 0.07).
  const specimen::Specimen s = mortar(0.020, 0.040, 0.40);
  const specimen::SpecimenGroups weak = lab::scale_group_strengths(io::study_group_table(), {"matrix-matrix"}, 0.1);
  lab::UniaxialCompressionParams p;
  p.axial_strain_rate = 6.25;  // as the small tests' 0.125 m/s on 20 mm
  p.relax_steps = 4000;
  p.progress = true;
  const auto base = lab::uniaxial_compression(s, weak, p);
  lab::UniaxialCompressionParams half = p;
  half.axial_strain_rate = 0.5 * p.axial_strain_rate;
  const auto slow = lab::uniaxial_compression(s, weak, half);
  const auto strong = lab::uniaxial_compression(s, lab::scale_group_strengths(weak, {"matrix-matrix"}, 2.0), p);
  MESSAGE(s.particles.size() << " balls, porosity " << s.report.matrix_porosity.achieved << ", locked-in "
                             << s.report.mean_stress << " Pa; UCS " << base.ucs / 1e6 << " (half speed " << slow.ucs / 1e6
                             << ", strengths x2 " << strong.ucs / 1e6 << ") MPa, E " << base.youngs_modulus / 1e9
                             << " GPa, nu " << base.poisson_ratio);
  CHECK(base.warnings.empty());
  CHECK(slow.ucs == approx(base.ucs).epsilon(0.03));
  CHECK(slow.youngs_modulus == approx(base.youngs_modulus).epsilon(0.02));
  CHECK(strong.ucs == approx(2.0 * base.ucs).epsilon(0.05));
}

TEST_CASE("validation compression: the study's matrix on the study's 50 x 100 mm mortar cylinder") {
  const specimen::Specimen s = mortar(0.050, 0.100, 0.42);
  lab::UniaxialCompressionParams p;
  p.axial_strain_rate = 1.0;
  p.relax_steps = 10000;
  p.max_axial_strain = 0.03;
  p.record_interval = 200;
  p.progress = true;
  const auto r = lab::uniaxial_compression(s, io::study_group_table(), p);
  MESSAGE(s.particles.size() << " balls: E " << r.youngs_modulus / 1e9 << " GPa, nu " << r.poisson_ratio << ", UCS "
                             << r.ucs / 1e6 << " MPa at strain " << r.strain_at_peak << ", " << r.steps << " steps, "
                             << r.wall_seconds << " s");
  CHECK(r.warnings.empty());
  CHECK(r.stop_reason == "post_peak");
  CHECK(r.ucs > 1.0 * 250e6);
  CHECK(r.ucs < 1.7 * 250e6);
  CHECK(r.youngs_modulus > 10e9);
  CHECK(r.poisson_ratio > 0.05);
}
