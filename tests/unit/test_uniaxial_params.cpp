// lab/uniaxial_compression.hpp and lab/lab_common.hpp without a DEM run: parameter validation
// (each bad value is an InputError naming its field), the JSON field table, the line fit, the
// nominal area and the crack counts by group and mode.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "sfrcdem/io/uniaxial_compression_json.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"
#include "support/approx.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;

namespace {
template <class Edit>
std::string error_of(Edit edit) {
  lab::UniaxialCompressionParams p;
  edit(p);
  try {
    p.validate("uniaxial_compression.");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
bool names(const std::string& message, const std::string& field) { return message.find(field) != std::string::npos; }
}  // namespace

TEST_CASE("uniaxial params: the defaults are valid") {
  lab::UniaxialCompressionParams p;
  CHECK_NOTHROW(p.validate());
  CHECK(p.local_damping == 0.7);
  CHECK(p.platen_contact.friction == 0.0);
  CHECK(p.window_low == 0.1);
  CHECK(p.window_high == 0.5);
}

TEST_CASE("uniaxial params: each bad value is an InputError naming its field") {
  using P = lab::UniaxialCompressionParams;
  CHECK(names(error_of([](P& p) { p.platen_speed = 0, p.axial_strain_rate = 0; }), "uniaxial_compression.platen_speed"));
  CHECK(names(error_of([](P& p) { p.platen_speed = -1; }), "uniaxial_compression.platen_speed"));
  CHECK(names(error_of([](P& p) { p.axial_strain_rate = -2; }), "uniaxial_compression.axial_strain_rate"));
  CHECK(names(error_of([](P& p) { p.local_damping = 1.0; }), "uniaxial_compression.local_damping"));
  CHECK(names(error_of([](P& p) { p.max_axial_strain = 0; }), "uniaxial_compression.max_axial_strain"));
  CHECK(names(error_of([](P& p) { p.post_peak_stress_fraction = 1.5; }), "uniaxial_compression.post_peak_stress_fraction"));
  CHECK(names(error_of([](P& p) { p.record_interval = 0; }), "uniaxial_compression.record_interval"));
  CHECK(names(error_of([](P& p) { p.time_step_safety = 1.5; }), "uniaxial_compression.time_step_safety"));
  CHECK(names(error_of([](P& p) { p.window_low = 0.6; }), "uniaxial_compression.window_high"));
  CHECK(names(error_of([](P& p) { p.lateral_gauge_fraction = 0; }), "uniaxial_compression.lateral_gauge_fraction"));
  CHECK(names(error_of([](P& p) { p.max_steps = 0.5; }), "uniaxial_compression.max_steps"));
  CHECK(names(error_of([](P& p) { p.platen_contact.friction = -0.1; }), "uniaxial_compression.platen_contact.friction"));
  CHECK(names(error_of([](P& p) { p.itz_group = ""; }), "uniaxial_compression.itz_group"));
  CHECK(names(error_of([](P& p) { p.itz_strain = std::nan(""); }), "uniaxial_compression.itz_strain"));
}

TEST_CASE("uniaxial params: JSON keys are the field names, unknown keys rejected") {
  const io::Json j = io::Json::parse(R"({"platen_speed": 0.02, "max_axial_strain": 0.004, "top_platen_only": true})");
  const auto p = io::params_from_json<lab::UniaxialCompressionParams>(j, "config.test");
  CHECK(p.platen_speed == 0.02);
  CHECK(p.max_axial_strain == 0.004);
  CHECK(p.top_platen_only);
  try {
    (void)io::params_from_json<lab::UniaxialCompressionParams>(io::Json::parse(R"({"platen_sped": 1})"), "config.test");
    FAIL("unknown key accepted");
  } catch (const InputError& e) {
    CHECK(names(e.what(), "config.test.platen_sped"));
  }
  try {
    (void)io::params_from_json<lab::UniaxialCompressionParams>(io::Json::parse(R"({"local_damping": 1.2})"), "config.test");
    FAIL("bad damping accepted");
  } catch (const InputError& e) {
    CHECK(names(e.what(), "config.test.local_damping"));
  }
}

TEST_CASE("uniaxial params: uniaxial_params_from_json reads the platen law and the ITZ group") {
  const auto p = io::uniaxial_params_from_json(
      io::Json::parse(R"({"platen_speed": 0.1, "itz_group": "fiber-matrix", "platen_contact": {"friction": 0.3}})"),
      "config.test");
  CHECK(p.itz_group == "fiber-matrix");
  CHECK(p.platen_contact.friction == 0.3);
  CHECK(p.platen_contact.effective_modulus == 100e9);  // merged over the default platen law
  try {
    (void)io::uniaxial_params_from_json(io::Json::parse(R"({"platen_contact": {"friction": -1}})"), "config.test");
    FAIL("negative friction accepted");
  } catch (const InputError& e) {
    CHECK(names(e.what(), "config.test.platen_contact.friction"));
  }
  try {
    (void)io::uniaxial_params_from_json(io::Json::parse(R"({"itz_group": 3})"), "config.test");
    FAIL("numeric group accepted");
  } catch (const InputError& e) {
    CHECK(names(e.what(), "config.test.itz_group"));
  }
}

TEST_CASE("lab common: least-squares line, nominal area, crack counts") {
  const lab::LineFit f = lab::fit_line({1e-4, 2e-4, 3e-4, 4e-4}, {2.5e6 + 2e6, 2.5e6 + 4e6, 2.5e6 + 6e6, 2.5e6 + 8e6});
  CHECK(f.slope == approx(2e10).epsilon(1e-12));
  CHECK(f.intercept == approx(2.5e6).epsilon(1e-9));
  CHECK(f.r2 == approx(1.0).epsilon(1e-12));
  const lab::LineFit noisy = lab::fit_line({0, 1, 2, 3}, {0, 1.2, 1.8, 3.1});
  CHECK(noisy.r2 < 1.0);
  CHECK(noisy.slope == approx(0.99).epsilon(1e-12));  // Σ(x−x̄)(y−ȳ)/Σ(x−x̄)² = 4.95/5
  CHECK(std::isnan(lab::fit_line({1.0}, {2.0}).slope));

  specimen::DomainSpec cyl;
  cyl.shape = specimen::DomainShape::cylinder, cyl.diameter = 0.05;
  CHECK(lab::nominal_area(cyl) == approx(std::numbers::pi * 0.025 * 0.025).epsilon(1e-14));
  specimen::DomainSpec box;
  box.shape = specimen::DomainShape::box, box.size = Vec3(0.008, 0.006, 0.02);
  CHECK(lab::nominal_area(box) == approx(4.8e-5).epsilon(1e-14));

  observe::CrackLog log;
  log.set_groups({"matrix-matrix", "matrix-aggregate"});
  observe::CrackEvent e;
  e.group = 1, e.mode = contact::BreakMode::shear;
  log.record(e);
  e.group = 0, e.mode = contact::BreakMode::tension;
  log.record(e), log.record(e);
  e.mode = contact::BreakMode::softening_exhausted;
  log.record(e);
  const std::vector<std::size_t> n = lab::crack_counts(log);
  REQUIRE(n.size() == 2 * lab::kCrackModes);
  CHECK(n[0] == 2);  // matrix-matrix tension
  CHECK(n[1] == 0);
  CHECK(n[2] == 1);  // matrix-matrix softening exhausted
  CHECK(n[3] == 0);
  CHECK(n[4] == 1);  // ITZ shear
  CHECK(n[5] == 0);
}
