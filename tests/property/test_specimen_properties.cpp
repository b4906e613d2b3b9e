// Properties of the specimen builder over seeds and fibre contents (small specimens, 14 mm × 20 mm,
// about 1500 matrix balls each): volume fractions within ±0.2 percentage points of the target and
// porosity within ±0.01 for fibre contents 0–3 %; the same seed gives the same specimen byte for
// byte and another seed another one; fibre orientations isotropic (eigenvalues of ⟨u⊗u⟩ within
// 0.05 of 1/3) or aligned (largest near 1); the separating-axis test against brute force.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "sfrcdem/specimen/builder.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;
using io::Json;

namespace {

/// A small SFRC cylinder; the test knobs only trim the work (three templates, coarser pebble
/// fills, fewer packing iterations), not the procedure.
SpecimenSpec property_spec(std::uint64_t seed, double fiber_fraction) {
  Json j = Json::parse(R"({
    "domain": {"shape": "cylinder", "diameter": 0.014, "height": 0.020},
    "aggregate": {"volume_fraction": 0.20, "sieve_curve": [[0.0025, 0], [0.004, 100]],
                  "templates": {"template_count": 3}, "pebble_fill": {"max_pebbles": 60}},
    "fiber": {"balls_per_fiber": 8, "ball_radius": 0.0004, "placement": "after_aggregates"},
    "matrix": {"target_porosity": 0.49},
    "equilibration": {"packing_stage_iterations": 150, "packing_max_iterations": 3000}
  })");
  j["seed"] = seed;
  j["fiber"]["volume_fraction"] = fiber_fraction;
  return spec_from_json(j);
}

/// The whole state, and the metadata without the one field that is a clock reading.
std::string state_of(const Specimen& s) { return specimen_state_bytes(s); }
std::string metadata_of(const Specimen& s) {
  Json m = specimen_metadata(s, "specimen.bin");
  m["report"].erase("build_time_s");
  m["report"].erase("stage_times");
  return m.dump();
}

}  // namespace

TEST_CASE("property: fractions on target for several seeds and fibre contents 0-3 %") {
  const double contents[] = {0.0, 0.01, 0.02, 0.03};
  for (int k = 0; k < 4; ++k) {
    const std::uint64_t seed = 100 + static_cast<std::uint64_t>(k);
    const Specimen s = build_specimen(property_spec(seed, contents[k]));
    const SpecimenReport& r = s.report;
    MESSAGE("seed " << seed << ", fibres " << contents[k] << ": aggregate " << r.aggregate_volume_fraction.achieved
                    << ", fibre " << r.fiber_volume_fraction.achieved << ", porosity " << r.matrix_porosity.achieved
                    << ", stress " << r.mean_stress << " Pa, ratio " << r.unbalanced_force_ratio << ", "
                    << r.particle_count << " particles, " << r.build_time_s << " s");
    CHECK(std::abs(r.aggregate_volume_fraction.achieved - 0.20) <= 0.002);
    CHECK(std::abs(r.fiber_volume_fraction.achieved - contents[k]) <= 0.002);
    CHECK(std::abs(r.matrix_porosity.achieved - 0.49) <= 0.01 + 1e-12);
    CHECK(r.equilibrium_reached);
    CHECK(r.aggregate_overlaps == 0);
    CHECK(r.fiber_balls_inside_aggregates == 0);
    CHECK(r.matrix_balls_inside_aggregates == 0);
    CHECK(r.max_overlap_ratio < s.spec.equilibration.overlap_tolerance);
    CHECK(s.fibers.size() == static_cast<std::size_t>(std::llround(contents[k] * s.spec.domain.volume() /
                                                                   s.spec.fiber.fiber_volume())));
  }
}

TEST_CASE("property: the same seed gives the same specimen byte for byte, another seed another one") {
  const SpecimenSpec spec = property_spec(7, 0.01);
  const Specimen a = build_specimen(spec);
  const Specimen b = build_specimen(spec);
  CHECK(state_of(a) == state_of(b));
  CHECK(metadata_of(a) == metadata_of(b));
  const Specimen c = build_specimen(property_spec(8, 0.01));
  CHECK(state_of(a) != state_of(c));
  CHECK(a.particles.size() != 0);
  // Not only the bytes: the aggregates and fibres themselves moved.
  CHECK(a.aggregates.front().centroid() != c.aggregates.front().centroid());
}

TEST_CASE("property: isotropic fibres have an isotropic orientation tensor") {
  // Many short fibres in a box, no aggregates: placement alone (steps 2–3), so there are enough.
  Json j = Json::parse(R"({
    "domain": {"shape": "box", "size": [0.03, 0.03, 0.03]},
    "aggregate": {"volume_fraction": 0.0},
    "fiber": {"volume_fraction": 0.02, "balls_per_fiber": 6, "ball_radius": 0.00025}
  })");
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    j["seed"] = seed;
    SpecimenBuilder b(spec_from_json(j));
    b.place_fibers();
    b.settle_inclusions();
    std::vector<Vec3> d;
    for (const auto& f : b.fibers()) d.push_back((f.balls.back() - f.balls.front()).normalized());
    const Vec3 e = symmetric_eigenvalues(orientation_tensor(d));
    MESSAGE("seed " << seed << ": " << d.size() << " fibres, eigenvalues " << e.transpose());
    REQUIRE(d.size() > 1000);
    for (int k = 0; k < 3; ++k) CHECK(std::abs(e[k] - 1.0 / 3.0) < 0.05);
  }
}

TEST_CASE("property: aligned fibres have one eigenvalue near 1, along the axis") {
  Json j = Json::parse(R"({
    "seed": 5,
    "domain": {"shape": "box", "size": [0.03, 0.03, 0.03]},
    "aggregate": {"volume_fraction": 0.0},
    "fiber": {"volume_fraction": 0.02, "balls_per_fiber": 6, "ball_radius": 0.00025,
              "orientation": "aligned", "axis": [1, 1, 0], "concentration": 50}
  })");
  SpecimenBuilder b(spec_from_json(j));
  b.place_fibers();
  std::vector<Vec3> d;
  for (const auto& f : b.fibers()) d.push_back((f.balls.back() - f.balls.front()).normalized());
  const Mat3 a = orientation_tensor(d);
  const Vec3 e = symmetric_eigenvalues(a);
  const Vec3 axis = Vec3(1, 1, 0).normalized();
  MESSAGE(d.size() << " fibres, eigenvalues " << e.transpose() << ", a·A·a = " << axis.dot(a * axis));
  CHECK(e[2] > 0.95);
  CHECK(axis.dot(a * axis) > 0.95);
}

TEST_CASE("property: the separating-axis test agrees with brute force on random aggregate pairs") {
  const AggregateTemplateSet templates(AggregateTemplateSetParams{}, 99);
  std::vector<builder_detail::ConvexShape> unit;
  for (std::size_t k = 0; k < templates.size(); ++k) unit.push_back(builder_detail::convex_shape(templates[k].polyhedron()));
  Rng rng(123);
  int apart = 0, overlapping = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const AggregatePlacement pa = templates.draw(rng, 1.0, Vec3::Zero());
    const AggregatePlacement pb = templates.draw(rng, uniform_real(rng, 0.5, 1.0), 0.9 * uniform_unit_vector(rng));
    const Polyhedron A = templates.placed(pa), B = templates.placed(pb);
    const auto sa = builder_detail::transformed(unit[pa.template_index], pa.sieve_size, pa.orientation, pa.position);
    const auto sb = builder_detail::transformed(unit[pb.template_index], pb.sieve_size, pb.orientation, pb.position);
    const double sep = builder_detail::separation(sa, sb);
    // Brute force: a grid of points in the bounding box; any point inside both means overlap.
    const Eigen::AlignedBox3d box = A.bounding_box().merged(B.bounding_box());
    bool common = false;
    constexpr int n = 24;
    for (int i = 0; i < n && !common; ++i)
      for (int j = 0; j < n && !common; ++j)
        for (int k = 0; k < n && !common; ++k) {
          const Vec3 x = box.min() + box.sizes().cwiseProduct(Vec3(i + 0.5, j + 0.5, k + 0.5) / n);
          common = A.contains(x) && B.contains(x);
        }
    for (const Vec3& v : A.vertices()) common = common || B.contains(v);
    for (const Vec3& v : B.vertices()) common = common || A.contains(v);
    if (common) CHECK(sep < 0.0);
    if (sep > 0.0) {
      CHECK_FALSE(common);
      ++apart;
      CHECK(builder_detail::separated(sa, sb, 0.99 * sep));
      CHECK_FALSE(builder_detail::separated(sa, sb, 1.01 * sep + 1e-12));
    } else {
      ++overlapping;
      // Moving B out along the best axis by the depth separates them (the depth is the least such move).
      CHECK_FALSE(builder_detail::separated(sa, sb, 0.0));
    }
  }
  MESSAGE(apart << " pairs apart, " << overlapping << " overlapping");
  CHECK(apart > 20);
  CHECK(overlapping > 20);
}
