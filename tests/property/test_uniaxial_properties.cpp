// Properties of the uniaxial compression test over specimens and set-ups, elastic runs
// (unbreakable matrix bonds) to 0.1 % strain:
//   * same input → the same curves bit for bit; axial_strain_rate ε̇ is the platen speed ε̇·H0;
//   * moving the top platen alone gives the E and ν of two platens at ±v/2 (quasi-static);
//   * three seeds of the small box scatter E and ν only a little;
//   * a cylinder (radial lateral gauge) gives the E and ν of boxes (x/y-face gauges).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "support/approx.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;

namespace {

specimen::Specimen build(const std::string& domain, int seed, double porosity) {
  return specimen::build_specimen(specimen::spec_from_json(io::Json::parse(
      R"({"seed": )" + std::to_string(seed) + R"(, "domain": )" + domain +
      R"(, "aggregate": {"volume_fraction": 0.0}, "fiber": {"volume_fraction": 0.0}, "matrix": {"target_porosity": )" +
      std::to_string(porosity) + "}}")));
}
const char* kSmallBox = R"({"shape": "box", "size": [0.006, 0.006, 0.012]})";

specimen::SpecimenGroups elastic() {
  return lab::scale_group_strengths(io::study_group_table(), {"matrix-matrix"}, 1e3);
}
lab::UniaxialCompressionParams elastic_test(double speed) {
  lab::UniaxialCompressionParams p;
  p.platen_speed = speed;
  p.max_axial_strain = 1e-3;
  p.post_peak_stress_fraction = 0.0;
  p.record_interval = 25;
  return p;
}

}  // namespace

TEST_CASE("uniaxial property: same input gives the same curves, strain rate maps to platen speed") {
  const specimen::Specimen s = build(kSmallBox, 5, 0.46);
  lab::UniaxialCompressionParams p = elastic_test(0.075);
  p.max_axial_strain = 5e-4;
  const auto a = lab::uniaxial_compression(s, elastic(), p);
  const auto b = lab::uniaxial_compression(s, elastic(), p);
  REQUIRE(a.samples.size() == b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    CHECK(a.samples[k].axial_stress == b.samples[k].axial_stress);
    CHECK(a.samples[k].lateral_strain == b.samples[k].lateral_strain);
    CHECK(a.samples[k].axial_strain == b.samples[k].axial_strain);
  }
  CHECK(a.youngs_modulus == b.youngs_modulus);
  CHECK(a.energy.strain == b.energy.strain);
  CHECK(io::Json(lab::to_json(a, false)).dump().size() > 100);
  // ε̇ = v/H0 with H0 the gap between the extreme particle surfaces.
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    lo = std::min(lo, s.particles.z[i] - s.particles.radius[i]);
    hi = std::max(hi, s.particles.z[i] + s.particles.radius[i]);
  }
  lab::UniaxialCompressionParams q = p;
  q.platen_speed = 0.0;
  q.axial_strain_rate = 0.075 / (hi - lo);
  const auto c = lab::uniaxial_compression(s, elastic(), q);
  CHECK(c.platen_speed == approx(0.075).epsilon(1e-12));
  CHECK(c.youngs_modulus == approx(a.youngs_modulus).epsilon(1e-9));
}

TEST_CASE("uniaxial property: the top platen alone gives the E and nu of two moving platens") {
  const specimen::Specimen s = build(kSmallBox, 5, 0.46);
  const auto both = lab::uniaxial_compression(s, elastic(), elastic_test(0.075));
  lab::UniaxialCompressionParams p = elastic_test(0.075);
  p.top_platen_only = true;
  const auto top = lab::uniaxial_compression(s, elastic(), p);
  MESSAGE("E " << both.youngs_modulus / 1e9 << " / " << top.youngs_modulus / 1e9 << " GPa, nu " << both.poisson_ratio
               << " / " << top.poisson_ratio);
  CHECK(top.youngs_modulus == approx(both.youngs_modulus).epsilon(0.02));
  CHECK(std::abs(top.poisson_ratio - both.poisson_ratio) < 0.01);
}

TEST_CASE("uniaxial property: seeds and mould shapes scatter E and nu a little") {
  std::vector<double> E, nu;
  for (const int seed : {5, 6, 7}) {
    const auto r = lab::uniaxial_compression(build(kSmallBox, seed, 0.46), elastic(), elastic_test(0.075));
    E.push_back(r.youngs_modulus), nu.push_back(r.poisson_ratio);
    MESSAGE("box seed " << seed << ": E " << r.youngs_modulus / 1e9 << " GPa, nu " << r.poisson_ratio << ", "
                        << r.particles << " balls, " << r.lateral_gauge_particles << " in the lateral gauge");
  }
  const auto cyl = lab::uniaxial_compression(build(R"({"shape": "cylinder", "diameter": 0.008, "height": 0.012})", 5, 0.46),
                                             elastic(), elastic_test(0.075));
  MESSAGE("cylinder: E " << cyl.youngs_modulus / 1e9 << " GPa, nu " << cyl.poisson_ratio << ", " << cyl.particles
                         << " balls, " << cyl.lateral_gauge_particles << " in the lateral gauge");
  double mean_e = 0, mean_nu = 0;
  for (std::size_t k = 0; k < E.size(); ++k) mean_e += E[k] / E.size(), mean_nu += nu[k] / nu.size();
  for (std::size_t k = 0; k < E.size(); ++k) {
    CHECK(E[k] == approx(mean_e).epsilon(0.15));
    CHECK(std::abs(nu[k] - mean_nu) < 0.04);
  }
  CHECK(cyl.youngs_modulus == approx(mean_e).epsilon(0.2));
  CHECK(std::abs(cyl.poisson_ratio - mean_nu) < 0.05);
  CHECK(cyl.poisson_ratio > 0.05);
  CHECK(cyl.lateral_gauge_particles > 20);
}
