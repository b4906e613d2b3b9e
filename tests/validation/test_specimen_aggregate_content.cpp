// The study's specimen at a realistic coarse-aggregate content (issue 9, item 4), from the
// configs of the SFRC0–3 compression runs (examples/configs/specimen_study_37x75_sfrc*.json:
// the study's 4.75/6.35/9.5 mm gradation in the 37 mm × 75 mm mould, 40 % aggregate). Random
// sequential placement stalls near 0.33 there (docs/specimen.md §5), so these configs place the
// aggregates at 0.6 × size and grow them (aggregate.placement_scale), with per-pebble contact
// margins between the aggregates: 40 % is reached with and without 3 % of 30 mm fibres. The
// matrix is packed to one locked-in stress inside a wide porosity window, so each mix's matrix
// takes the density it jams at around its inclusions (one porosity for all four left the fibre-free
// mixes loose or the 3 % mix jammed at 10–32 MPa). The SFRC0 and SFRC3 configs are built whole,
// and the 3 % mix's inclusions alone (steps 1-3, the quick check).
// Checked: aggregate fraction within 0.2 points of the target, fibre fraction within one fibre, porosity
// within its window and not held at its edge, no aggregate polyhedra intersecting, no fibre or
// matrix ball centre inside an aggregate, equilibrium reached; between the two whole builds, the
// locked-in stresses within 25 % of each other and the 3 % mix the more porous. Several minutes
// per build: label 'validation'.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sfrcdem/specimen/builder.hpp"
#include "support/approx.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

namespace {

SpecimenSpec study_config(const std::string& name) {
  const std::filesystem::path p =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "examples" / "configs" / name;
  std::ifstream in(p);
  REQUIRE_MESSAGE(in.good(), "cannot read " << p.string());
  std::stringstream text;
  text << in.rdbuf();
  return spec_from_json(io::Json::parse(text.str()));
}

SpecimenReport check_study_specimen(const std::string& config, double fiber_fraction) {
  const SpecimenSpec spec = study_config(config);
  REQUIRE(spec.fiber.volume_fraction == fiber_fraction);
  const double aggregate_fraction = spec.aggregate.volume_fraction;
  REQUIRE(aggregate_fraction >= 0.40);
  const Specimen s = build_specimen(spec);
  const SpecimenReport& r = s.report;
  MESSAGE(config << ": aggregates " << r.aggregate_volume_fraction.achieved << " (" << r.aggregate_shape.count
                 << "), fibres " << r.fiber_volume_fraction.achieved << " (" << s.fibers.size() << "), porosity "
                 << r.matrix_porosity.achieved << ", overlapping aggregate pairs " << r.aggregate_overlaps
                 << ", growth " << r.aggregate_growth_iterations << " iterations, ratio " << r.unbalanced_force_ratio
                 << ", mean stress " << r.mean_stress << " Pa, build " << r.build_time_s << " s");
  CHECK(std::abs(r.aggregate_volume_fraction.achieved - aggregate_fraction) <= 0.002);
  const double per_fiber = spec.fiber.fiber_volume() / spec.domain.volume();
  CHECK(std::abs(r.fiber_volume_fraction.achieved - fiber_fraction) <= per_fiber);
  CHECK(std::abs(r.matrix_porosity.achieved - spec.matrix.target_porosity) <= spec.matrix.porosity_tolerance + 1e-12);
  CHECK(r.aggregate_overlaps == 0);
  CHECK(r.fiber_balls_inside_aggregates == 0);
  CHECK(r.matrix_balls_inside_aggregates == 0);
  CHECK(r.equilibrium_reached);
  CHECK(r.max_overlap_ratio <= r.overlap_tolerance);
  // The matrix jammed at its stress, not held at the porosity window's edge.
  CHECK_FALSE(r.porosity_window_reached);
  return r;
}

}  // namespace

TEST_CASE("study specimen: 40 % aggregate grown around 3 % of 30 mm fibres (SFRC3 at 0.40, steps 1-3)") {
  // The inclusions of the 3 % mix at 0.40 (templates, fibres first, aggregates placed at 0.6 ×
  // size and grown, settled); the whole build is the next case.
  const SpecimenSpec spec = study_config("specimen_study_37x75_sfrc3.json");
  REQUIRE(spec.fiber.volume_fraction == 0.03);
  REQUIRE(spec.aggregate.volume_fraction == 0.40);
  SpecimenBuilder b(spec);
  b.prepare_templates();
  b.place_fibers();
  b.place_aggregates();
  b.settle_inclusions();
  const double V = spec.domain.volume();
  double v_agg = 0.0;
  for (const auto& g : b.aggregates()) v_agg += g.union_volume;
  std::size_t intersecting = 0;
  double least = 1e300;
  const auto& a = b.aggregates();
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      if ((a[i].shape.center - a[j].shape.center).norm() >= a[i].shape.bounding_radius + a[j].shape.bounding_radius)
        continue;
      const double sep = builder_detail::separation(a[i].shape, a[j].shape);
      least = std::min(least, sep);
      intersecting += sep < 0;
    }
  std::size_t inside = 0;
  for (const auto& f : b.fibers())
    for (const Vec3& c : f.balls)
      for (const auto& g : a) inside += g.shape.max_plane_distance(c) <= 0.0;
  MESSAGE("SFRC3 inclusions: aggregates " << a.size() << ", fraction " << v_agg / V << ", least separation " << least
                                          << " m; fibres " << b.fibers().size() << ", deleted "
                                          << b.report().fibers_deleted << "; growth "
                                          << b.report().aggregate_growth_iterations << " iterations");
  CHECK(std::abs(v_agg / V - 0.40) <= 0.002);
  CHECK(intersecting == 0);
  CHECK(inside == 0);
  const double per_fiber = spec.fiber.fiber_volume() / V;
  CHECK(std::abs(static_cast<double>(b.fibers().size()) * per_fiber - 0.03) <= per_fiber);
  CHECK(b.report().fibers_deleted == 0);
}

TEST_CASE("study specimen: 40 % aggregate with 0 and 3 % of 30 mm fibres built whole, one matrix stress (SFRC0, SFRC3)") {
  // At one porosity for all mixes the 3 % matrix jammed at 10-32 MPa with balls pressed 0.44 r into
  // the fibres (0.47-0.51) or the fibre-free matrix stayed loose, bonded by gap tolerance alone
  // (0.53; docs/specimen.md §5). Packed to one stress, both reach equilibrium, each at its own
  // porosity, and their matrices carry the same locked-in stress.
  const SpecimenReport plain = check_study_specimen("specimen_study_37x75_sfrc0.json", 0.0);
  const SpecimenReport fibred = check_study_specimen("specimen_study_37x75_sfrc3.json", 0.03);
  MESSAGE("porosity SFRC0 " << plain.matrix_porosity.achieved << ", SFRC3 " << fibred.matrix_porosity.achieved
                            << "; matrix coordination " << plain.matrix_coordination_number << ", "
                            << fibred.matrix_coordination_number);
  // The servo holds each packing within 25 % of one stress; the DEM run to equilibrium moves it
  // a little. One matrix state: the two locked-in stresses within 25 % of each other.
  CHECK(plain.mean_stress > 0);
  CHECK(fibred.mean_stress == testing::rel(plain.mean_stress, 0.25));
  // The fibres' surfaces keep the matrix looser next to them (the wall effect): more porosity.
  CHECK(fibred.matrix_porosity.achieved > plain.matrix_porosity.achieved);
}
