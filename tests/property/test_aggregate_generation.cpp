// Property tests over many seeds: every random aggregate is a valid, normalised convex
// polyhedron, and pebble fills of a spread of shapes (round, flat, elongated) meet their
// volume and protrusion bounds.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/pebble_fill.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

TEST_CASE("random aggregates over 300 seeds: closed convex hulls, normalised, statistics in range") {
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    Rng rng(derive_seed(seed, 99));
    AggregateShapeParams p;
    p.semi_axis_1 = 1.0;
    p.semi_axis_2 = uniform_real(rng, 0.2, 1.0);
    p.semi_axis_3 = p.semi_axis_2 * uniform_real(rng, 0.2, 1.0);
    p.vertex_count = uniform_int(rng, 6, 80);
    p.upper_vertex_count = uniform_int(rng, 3, p.vertex_count - 3);
    p.azimuth_jitter = uniform_real(rng, 0.0, 0.5);
    CAPTURE(seed);
    const AggregateShape s = AggregateShape::random(p, seed);
    const Polyhedron& poly = s.polyhedron();
    CHECK(static_cast<long>(poly.vertex_count()) - static_cast<long>(poly.edge_count()) +
              static_cast<long>(poly.face_count()) == 2);
    CHECK(poly.is_convex());
    CHECK(poly.volume() > 0);
    CHECK(poly.centroid().norm() < 1e-10);
    CHECK(s.statistics().sieve_size == sfrcdem::testing::approx(1.0).epsilon(1e-8));
    const ShapeStatistics& st = s.statistics();
    CHECK((st.elongation > 0 && st.elongation <= 1));
    CHECK((st.flatness > 0 && st.flatness <= 1));
    CHECK((st.sphericity > 0 && st.sphericity < 1));
    // Points on an ellipsoid are in convex position: every one is a vertex of the hull.
    CHECK(poly.vertex_count() == static_cast<std::size_t>(p.vertex_count));
  }
}

TEST_CASE("pebble fills of round, flat and elongated aggregates") {
  struct Case {
    double r2, r3;
  };
  const std::vector<Case> cases = {{0.9, 0.85}, {0.8, 0.3}, {0.35, 0.3}, {0.6, 0.4}, {0.95, 0.5}, {0.5, 0.45}};
  PebbleFillParams params;
  params.resolution = 80;  // keeps the test quick; the defaults are checked in the unit test
  for (std::size_t k = 0; k < cases.size(); ++k) {
    AggregateShapeParams p;
    p.semi_axis_2 = cases[k].r2;
    p.semi_axis_3 = cases[k].r3;
    p.vertex_count = 26;
    p.upper_vertex_count = 13;
    const AggregateShape s = AggregateShape::random(p, 1000 + k);
    const Polyhedron body = s.polyhedron().transformed(0.016);
    const double d_eq = s.statistics().equivalent_diameter * 0.016;
    const PebbleFill fill = fill_with_pebbles(body, params);
    CAPTURE(k);
    CHECK(fill.target_reached);
    CHECK(fill.volume_ratio == sfrcdem::testing::approx(1.0).epsilon(0.03));
    for (const Sphere& pb : fill.pebbles) {
      CHECK(body.signed_distance(pb.center) < 0);
      CHECK(pb.radius + body.signed_distance(pb.center) <= params.max_protrusion_ratio * d_eq * (1 + 1e-12));
    }
    const double inertia_error =
        (fill.properties.inertia - body.mass_properties().inertia).norm() / body.mass_properties().inertia.norm();
    CHECK(inertia_error < 0.03);
    MESSAGE("I/L " << s.statistics().elongation << ", S/I " << s.statistics().flatness << ": " << fill.pebbles.size()
                   << " pebbles, t/d_eq " << fill.offset / d_eq << ", V_union/V " << fill.volume_ratio
                   << ", inertia error " << inertia_error);
  }
}
