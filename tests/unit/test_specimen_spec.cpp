// The specimen spec (JSON in, validation with named errors, JSON out) and the fibre geometry
// (straight and hooked chains, their clump templates, orientation sampling, flexible clusters).
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "sfrcdem/integrator/central_difference.hpp"
#include "sfrcdem/io/specimen_spec_json.hpp"
#include "sfrcdem/specimen/fiber.hpp"
#include "sfrcdem/specimen/specimen.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;
using io::Json;

namespace {

/// The InputError message of spec_from_json(j), or "" if it was accepted.
std::string error_of(const Json& j) {
  try {
    (void)spec_from_json(j);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
bool mentions(const std::string& message, const std::string& what) { return message.find(what) != std::string::npos; }

}  // namespace

TEST_CASE("spec: defaults are valid and survive a JSON round trip") {
  const SpecimenSpec d;
  CHECK_NOTHROW(d.validate());
  const Json j = to_json(d);
  const SpecimenSpec back = spec_from_json(j);
  CHECK(to_json(back) == j);
  // An empty object is the defaults.
  CHECK(to_json(spec_from_json(Json::object())) == j);
  // The study's dimensions are separate inputs.
  CHECK(d.domain.diameter == sfrcdem::testing::approx(0.037));
  CHECK(d.domain.height == sfrcdem::testing::approx(0.075));
  CHECK(d.matrix.min_radius == sfrcdem::testing::approx(0.45e-3));
  CHECK(d.matrix.max_radius == sfrcdem::testing::approx(0.72e-3));
}

TEST_CASE("spec: every section is read, including enums, vectors and sieve pairs") {
  const Json j = Json::parse(R"({
    "description": "box", "seed": 77,
    "domain": {"shape": "box", "size": [0.03, 0.02, 0.04]},
    "aggregate": {"volume_fraction": 0.2, "sieve_curve": [{"size": 0.003, "percent_passing": 0},
                  [0.005, 100]], "templates": {"template_count": 3}, "pebble_fill": {"max_pebbles": 80}},
    "fiber": {"volume_fraction": 0.02, "aspect_ratio": 8, "ball_radius": 0.0004, "shape": "hooked",
              "hook_balls": 1, "hook_angle": 40, "orientation": "aligned", "axis": [1, 0, 0],
              "concentration": 20, "volume_basis": "cylinder"},
    "matrix": {"target_porosity": 0.45, "porosity_tolerance": 0.0},
    "equilibration": {"max_steps": 1000, "target_stress": 0},
    "grouping": {"bond_gap_ratio": 0.1}})");
  const SpecimenSpec s = spec_from_json(j);
  CHECK(s.seed == 77);
  CHECK(s.domain.shape == DomainShape::box);
  CHECK(s.domain.volume() == sfrcdem::testing::approx(0.03 * 0.02 * 0.04));
  CHECK(s.domain.smallest_dimension() == sfrcdem::testing::approx(0.02));
  CHECK(s.aggregate.sieve_curve.size() == 2);
  CHECK(s.aggregate.sieve_curve[1].size == sfrcdem::testing::approx(0.005));
  CHECK(s.aggregate.templates.template_count == 3);
  CHECK(s.aggregate.pebble_fill.max_pebbles == 80);
  CHECK(s.fiber.balls_per_fiber == 8);  // aspect ratio of touching balls = ball count
  CHECK(s.fiber.shape == FiberShape::hooked);
  CHECK(s.fiber.orientation == FiberOrientation::aligned);
  CHECK(s.fiber.volume_basis == FiberVolumeBasis::cylinder);
  // Cylinder basis: π r² · 2rN = 3/2 of the balls' volume.
  CHECK(s.fiber.fiber_volume() == sfrcdem::testing::approx(1.5 * 8 * s.fiber.ball_volume()));
  CHECK(s.matrix.porosity_tolerance == 0.0);
  CHECK(s.grouping.bond_gap_ratio == sfrcdem::testing::approx(0.1));
  CHECK(to_json(spec_from_json(to_json(s))) == to_json(s));
}

TEST_CASE("spec: unknown keys are rejected at every level, naming the path") {
  CHECK(mentions(error_of(Json{{"sed", 1}}), "spec.sed is not a known key"));
  CHECK(mentions(error_of(Json{{"matrix", {{"porsity", 0.4}}}}), "matrix.porsity is not a known key"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"templates", {{"count", 5}}}}}}), "aggregate.templates.count is not a known key"));
  CHECK(mentions(error_of(Json{{"domain", {{"shape", "cylinder"}, {"size", {1, 1, 1}}}}}), "domain.size is not a known key"));
  CHECK(mentions(error_of(Json{{"equilibration", {{"ratio", 1e-4}}}}), "equilibration.ratio is not a known key"));
  CHECK(mentions(error_of(Json{{"fiber", {{"lenght", 0.03}}}}), "fiber.lenght is not a known key"));
}

TEST_CASE("spec: negative or zero sizes give errors naming the field") {
  CHECK(mentions(error_of(Json{{"fiber", {{"ball_radius", -0.0005}}}}), "fiber.ball_radius must be > 0"));
  CHECK(mentions(error_of(Json{{"domain", {{"diameter", -0.037}}}}), "domain.diameter must be > 0"));
  CHECK(mentions(error_of(Json{{"domain", {{"height", 0.0}}}}), "domain.height must be > 0"));
  CHECK(mentions(error_of(Json{{"domain", {{"shape", "box"}, {"size", {0.03, -0.01, 0.03}}}}}), "domain.size[1] must be > 0"));
  CHECK(mentions(error_of(Json{{"matrix", {{"min_radius", -1e-4}}}}), "matrix.min_radius must be > 0"));
  CHECK(mentions(error_of(Json{{"matrix", {{"min_radius", 0.8e-3}}}}), "matrix.max_radius must be >= min_radius"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"sieve_curve", {{-0.004, 0}, {0.008, 100}}}}}}),
                 "aggregate.sieve_curve.points[0].size must be > 0"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"density", -2700}}}}), "aggregate.density must be > 0"));
  CHECK(mentions(error_of(Json{{"fiber", {{"balls_per_fiber", 0}}}}), "fiber.balls_per_fiber"));
  CHECK(mentions(error_of(Json{{"seed", -3}}), "seed must be a non-negative integer"));
}

TEST_CASE("spec: a sieve curve that is not monotone is rejected, naming the point") {
  CHECK(mentions(error_of(Json{{"aggregate", {{"sieve_curve", {{0.008, 0}, {0.004, 100}}}}}}),
                 "aggregate.sieve_curve.points[1].size must be > points[0].size"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"sieve_curve", {{0.004, 0}, {0.006, 60}, {0.008, 40}}}}}}),
                 "aggregate.sieve_curve.points[2].percent_passing must be >= points[1].percent_passing"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"sieve_curve", {{0.004, 0}, {0.006, 120}}}}}}), "percent_passing must be in [0, 100]"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"sieve_curve", {{0.004, 50}}}}}}), "at least 2"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"sieve_curve", {{0.004, 1, 2}}}}}}), "must be a [size, percent_passing] pair"));
}

TEST_CASE("spec: a fibre longer than the specimen is rejected") {
  // 40 balls of 0.5 mm radius: 40 mm, longer than the 37 mm diameter.
  const std::string e = error_of(Json{{"fiber", {{"balls_per_fiber", 40}}}});
  CHECK(mentions(e, "longer than the specimen's smallest dimension domain.diameter"));
  // A box's smallest side counts.
  CHECK(mentions(error_of(Json{{"domain", {{"shape", "box"}, {"size", {0.05, 0.02, 0.05}}}}, {"fiber", {{"balls_per_fiber", 25}}}}),
                 "domain.size[1]"));
  // Without fibres any length is fine.
  CHECK(error_of(Json{{"fiber", {{"balls_per_fiber", 40}, {"volume_fraction", 0.0}}}}).empty());
  // An aggregate larger than half the specimen cannot be placed.
  CHECK(mentions(error_of(Json{{"domain", {{"diameter", 0.015}, {"height", 0.03}}}, {"fiber", {{"balls_per_fiber", 10}}}}),
                 "largest sieve size"));
}

TEST_CASE("spec: volume fractions that cannot fit are rejected before any work") {
  CHECK(mentions(error_of(Json{{"aggregate", {{"volume_fraction", 0.7}}}}), "aggregate.volume_fraction must be <= 0.55"));
  CHECK(mentions(error_of(Json{{"fiber", {{"volume_fraction", 0.2}}}}), "fiber.volume_fraction must be <= 0.1"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"volume_fraction", 0.55}}}, {"fiber", {{"volume_fraction", 0.08}}}}),
                 "aggregate.volume_fraction + fiber.volume_fraction <= 0.6"));
  CHECK(mentions(error_of(Json{{"aggregate", {{"volume_fraction", 1.5}}}}), "aggregate.volume_fraction must be in [0, 1]"));
  CHECK(mentions(error_of(Json{{"matrix", {{"target_porosity", 0.1}}}}), "matrix.target_porosity must be in [0.25, 0.6]"));
}

TEST_CASE("spec: wrong types, enums and aspect ratios are named") {
  CHECK(mentions(error_of(Json{{"fiber", {{"shape", "crimped"}}}}), "fiber.shape must be \"straight\" or \"hooked\""));
  CHECK(mentions(error_of(Json{{"fiber", {{"orientation", "random"}}}}), "fiber.orientation must be"));
  CHECK(mentions(error_of(Json{{"domain", {{"shape", "sphere"}}}}), "domain.shape must be"));
  CHECK(mentions(error_of(Json{{"matrix", {{"density", "heavy"}}}}), "matrix.density must be a number"));
  CHECK(mentions(error_of(Json{{"fiber", {{"balls_per_fiber", 12.5}}}}), "fiber.balls_per_fiber must be an integer"));
  CHECK(mentions(error_of(Json{{"fiber", {{"aspect_ratio", 30.5}}}}), "fiber.aspect_ratio must be a whole number"));
  CHECK(mentions(error_of(Json{{"fiber", {{"aspect_ratio", 30}, {"balls_per_fiber", 30}}}}), "not both"));
  CHECK(mentions(error_of(Json{{"fiber", {{"axis", {0, 0}}}}}), "fiber.axis must be an array of 3 numbers"));
  CHECK(mentions(error_of(Json{{"fiber", {{"shape", "hooked"}, {"hook_angle", 120}}}}), "fiber.hook_angle must be <= 90"));
  CHECK(mentions(error_of(Json::array()), "specimen spec must be a JSON object"));
}

TEST_CASE("fiber: a straight chain of touching balls and its exact clump template") {
  FiberGeometry g;
  g.ball_radius = 0.5e-3;
  g.ball_count = 12;
  const std::vector<Vec3> c = fiber_ball_centers(g);
  REQUIRE(c.size() == 12);
  Vec3 mean = Vec3::Zero();
  for (std::size_t k = 0; k < c.size(); ++k) {
    mean += c[k];
    CHECK(c[k].y() == 0.0);
    if (k) CHECK((c[k] - c[k - 1]).norm() == sfrcdem::testing::approx(1e-3).epsilon(1e-12));
  }
  CHECK(mean.norm() < 1e-15);
  const double rho = 7800.0, m = rho * 4.0 / 3.0 * std::numbers::pi * std::pow(0.5e-3, 3);
  const core::ClumpTemplate t = fiber_clump_template(g, rho);
  CHECK(t.method == core::MassIntegration::exact_sum);
  CHECK(t.properties.mass == sfrcdem::testing::approx(12 * m).epsilon(1e-12));
  // Axial moment: N·⅖mr²; transverse: N·⅖mr² + Σ m x_k².
  double sum_x2 = 0.0;
  for (const Vec3& p : c) sum_x2 += p.x() * p.x();
  CHECK(t.principal.moments[0] == sfrcdem::testing::approx(12 * 0.4 * m * 0.25e-6).epsilon(1e-9));
  CHECK(t.principal.moments[2] == sfrcdem::testing::approx(12 * 0.4 * m * 0.25e-6 + m * sum_x2).epsilon(1e-9));
  FiberSpec f;
  f.balls_per_fiber = 12;
  CHECK(f.axial_length() == sfrcdem::testing::approx(12e-3));
  CHECK(f.chain_length() == sfrcdem::testing::approx(12e-3));
}

TEST_CASE("fiber: hooked ends bend without overlap; the axis stays end to end") {
  FiberGeometry g;
  g.ball_radius = 0.5e-3;
  g.ball_count = 20;
  g.shape = FiberShape::hooked;
  g.hook_balls = 2;
  g.hook_angle = 45.0;
  const std::vector<Vec3> c = fiber_ball_centers(g);
  REQUIRE(c.size() == 20);
  for (std::size_t a = 0; a < c.size(); ++a)
    for (std::size_t b = a + 1; b < c.size(); ++b) {
      const double d = (c[b] - c[a]).norm();
      if (b == a + 1) CHECK(d == sfrcdem::testing::approx(1e-3).epsilon(1e-12));
      else CHECK(d > 1e-3);  // no two balls overlap
    }
  // Both hooks bend to +y by h·2r·sin α, and the end-to-end vector is along x.
  CHECK(c.front().y() == sfrcdem::testing::approx(c.back().y()));
  CHECK(c.front().y() - c[10].y() == sfrcdem::testing::approx(2 * 1e-3 * std::sin(std::numbers::pi / 4)));
  FiberSpec f;
  f.balls_per_fiber = 20;
  f.shape = FiberShape::hooked;
  f.hook_balls = 2;
  f.hook_angle = 45.0;
  CHECK(f.axial_length() == sfrcdem::testing::approx((c.back().x() - c.front().x()) + 1e-3).epsilon(1e-12));
  CHECK(f.max_extent() > f.axial_length());
  CHECK_NOTHROW(fiber_clump_template(g, 7800.0));
  // Too many hook links for the ball count.
  g.hook_balls = 5;
  CHECK_THROWS_AS(fiber_ball_centers(g), InputError);
}

TEST_CASE("fiber: rotations, links and orientation sampling") {
  const Vec3 u = Vec3(1, 2, -2).normalized();
  const Quat q = fiber_rotation(u, 0.7);
  CHECK((q * Vec3::UnitX() - u).norm() < 1e-14);
  const auto links = fiber_links(10, 4);
  REQUIRE(links.size() == 3);
  CHECK(links[0] == std::pair<std::uint32_t, std::uint32_t>(10, 11));
  CHECK(links[2] == std::pair<std::uint32_t, std::uint32_t>(12, 13));

  Rng rng(42);
  FiberSpec iso;
  std::vector<Vec3> d;
  for (int k = 0; k < 20000; ++k) d.push_back(sample_fiber_direction(rng, iso));
  const Vec3 e = symmetric_eigenvalues(orientation_tensor(d));
  for (int k = 0; k < 3; ++k) CHECK(e[k] == sfrcdem::testing::approx(1.0 / 3.0).epsilon(0.03));
  CHECK(orientation_tensor(d).trace() == sfrcdem::testing::approx(1.0));

  FiberSpec aligned;
  aligned.orientation = FiberOrientation::aligned;
  aligned.axis = Vec3(0, 1, 1);
  aligned.concentration = 100.0;
  d.clear();
  for (int k = 0; k < 20000; ++k) d.push_back(sample_fiber_direction(rng, aligned));
  const Mat3 a = orientation_tensor(d);
  const Vec3 ea = symmetric_eigenvalues(a);
  // E[(u·a)²] = 1 − 2/κ + O(e^{−2κ}) for the axial von Mises–Fisher law.
  CHECK(ea[2] == sfrcdem::testing::approx(1.0 - 2.0 / 100.0).epsilon(0.005));
  const Vec3 axis = aligned.axis.normalized();
  CHECK(axis.dot(a * axis) == sfrcdem::testing::approx(ea[2]).epsilon(1e-3));
}

TEST_CASE("fiber: a rigid fibre becomes a flexible cluster bonded link by link") {
  const core::ClumpTemplate t = fiber_clump_template(FiberGeometry{0.5e-3, 8, FiberShape::straight, 1, 45.0}, 7800.0);
  core::ParticleStore store;
  store.add_clump(t, Vec3(0, 0, 0.01), fiber_rotation(Vec3::UnitZ(), 0.0), kFiberPhase);
  REQUIRE(store.clumps.size() == 1);
  SpecimenSimulation<integrator::CentralDifference> sim(store, io::study_group_table(), integrator::CentralDifference{0.0});
  const auto range = make_flexible_cluster(sim, 0, 7800.0);
  CHECK(range.first == 0);
  CHECK(range.second == 8);
  CHECK(sim.particles().clumps.size() == 0);
  CHECK(sim.bond_count() == 7);
  CHECK(sim.contacts<contact::LinearParallelBond>().size() == 7);
  for (std::size_t i = 0; i < 8; ++i) {
    CHECK(sim.particles().fixed[i] == core::kFree);
    CHECK(sim.particles().body[i] == core::kNoBody);
  }
  // The chain holds together: a few steps later every link is still bonded.
  for (int k = 0; k < 10; ++k) sim.step(1e-8);
  CHECK(sim.bond_count() == 7);
}
