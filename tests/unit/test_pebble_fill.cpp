#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/pebble_fill.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

namespace {

const AggregateTemplateSet& templates() {
  static const AggregateTemplateSet set(AggregateTemplateSetParams{}, 2024);
  return set;
}

/// Signed distance to the union of spheres: min over pebbles of |x − c| − r.
double union_distance(const std::vector<Sphere>& s, const Vec3& x) {
  double d = 1e300;
  for (const Sphere& p : s) d = std::min(d, (x - p.center).norm() - p.radius);
  return d;
}

/// Points spread uniformly over the polyhedron's surface.
std::vector<Vec3> surface_samples(const Polyhedron& body, int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> cumulative;
  double total = 0;
  for (const auto& f : body.faces()) {
    const Vec3 &a = body.vertices()[f[0]], &b = body.vertices()[f[1]], &c = body.vertices()[f[2]];
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative.push_back(total);
  }
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    const double u = uniform01(rng) * total;
    const std::size_t f = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin());
    const auto& t = body.faces()[std::min(f, body.faces().size() - 1)];
    double r1 = uniform01(rng), r2 = uniform01(rng);
    if (r1 + r2 > 1) {
      r1 = 1 - r1;
      r2 = 1 - r2;
    }
    const Vec3 &a = body.vertices()[t[0]], &b = body.vertices()[t[1]], &c = body.vertices()[t[2]];
    out.push_back(a + r1 * (b - a) + r2 * (c - a));
  }
  return out;
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no exception";
}

}  // namespace

TEST_CASE("pebble fill: five templates at 12 mm, volume, containment, protrusion, surface, inertia") {
  const PebbleFillParams params;  // defaults
  const double size = 0.012;      // sieve size [m]
  for (std::size_t k = 0; k < templates().size(); ++k) {
    const Polyhedron body = templates()[k].polyhedron().transformed(size);
    const double d_eq = std::cbrt(6 * body.volume() / std::numbers::pi);
    const auto t0 = std::chrono::steady_clock::now();
    const PebbleFill fill = fill_with_pebbles(body, params);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    CAPTURE(k);
    CHECK(fill.target_reached);
    CHECK(fill.pebbles.size() <= static_cast<std::size_t>(params.max_pebbles));
    // Volume of the union, measured independently at a finer integration.
    const MassProperties fine = union_mass_properties(fill.pebbles, 1.0, 320);
    CHECK(fine.volume == sfrcdem::testing::approx(body.volume()).epsilon(0.03));
    CHECK(fill.volume_ratio == sfrcdem::testing::approx(fine.volume / body.volume()).epsilon(1e-3));
    // Centres inside; no pebble crosses the faces by more than the stated bound t ≤ t_max.
    double protrusion = -1e300;
    for (const Sphere& p : fill.pebbles) {
      CHECK(body.signed_distance(p.center) < 0);
      protrusion = std::max(protrusion, p.radius + body.signed_distance(p.center));
    }
    CHECK(protrusion <= params.max_protrusion_ratio * d_eq * (1 + 1e-12));
    CHECK(protrusion == sfrcdem::testing::approx(fill.max_protrusion));
    CHECK(fill.offset == sfrcdem::testing::approx(protrusion).epsilon(1e-9));
    // The union follows the faces: its distance from points on the polyhedron's surface.
    std::vector<double> gap;
    for (const Vec3& x : surface_samples(body, 4000, k)) gap.push_back(std::abs(union_distance(fill.pebbles, x)));
    std::sort(gap.begin(), gap.end());
    const double median = gap[gap.size() / 2] / d_eq, p90 = gap[gap.size() * 9 / 10] / d_eq;
    CHECK(median < 0.02);
    CHECK(p90 < 0.05);
    // The union's inertia against the polyhedron's exact one (same volume, mass moved slightly).
    const MassProperties exact = body.mass_properties();
    const double inertia_error = (fine.inertia - exact.inertia).norm() / exact.inertia.norm();
    CHECK(inertia_error < 0.02);
    CHECK((fine.centroid - exact.centroid).norm() < 0.01 * d_eq);
    MESSAGE("template " << k << ": " << fill.pebbles.size() << " pebbles, coverage " << fill.coverage << ", offset t/d_eq "
                        << fill.offset / d_eq << ", V_union/V " << fine.volume / body.volume() << ", |I − I_poly|/|I_poly| "
                        << inertia_error << ", surface gap median/p90 (·d_eq) " << median << "/" << p90 << ", " << ms
                        << " ms");
  }
}

TEST_CASE("pebble fill: inscribed-only pebbles never cross a face") {
  PebbleFillParams params;
  params.max_protrusion_ratio = 0.0;
  params.coverage_ratio = 0.9;
  const Polyhedron& body = templates()[1].polyhedron();
  const PebbleFill fill = fill_with_pebbles(body, params);
  CHECK(fill.offset == 0.0);
  CHECK(fill.max_protrusion <= 1e-12);
  CHECK(fill.volume_ratio < 1.0);
  CHECK(fill.volume_ratio == sfrcdem::testing::approx(fill.coverage).epsilon(0.01));
  CHECK_FALSE(fill.target_reached);
}

TEST_CASE("pebble fill: knobs act as stated, and the fill is deterministic") {
  const Polyhedron& body = templates()[0].polyhedron();
  PebbleFillParams few;
  few.max_pebbles = 12;
  const PebbleFill a = fill_with_pebbles(body, few);
  CHECK(a.pebbles.size() == 12);
  CHECK(a.coverage < few.coverage_ratio);
  CHECK(a.offset > 0);
  PebbleFillParams coarse;
  coarse.min_radius_ratio = 0.08;
  coarse.coverage_ratio = 0.9;
  const PebbleFill b = fill_with_pebbles(body, coarse);
  const double d_eq = std::cbrt(6 * body.volume() / std::numbers::pi);
  for (const Sphere& p : b.pebbles) CHECK(p.radius - b.offset >= 0.08 * d_eq * (1 - 1e-12));
  PebbleFillParams tight;
  tight.max_protrusion_ratio = 0.002;  // too small to make up the inscribed deficit
  const PebbleFill c = fill_with_pebbles(body, tight);
  CHECK_FALSE(c.target_reached);
  CHECK(c.offset == sfrcdem::testing::approx(0.002 * d_eq));
  CHECK(c.volume_ratio < 1.0);
  const PebbleFill again = fill_with_pebbles(body, few);
  REQUIRE(again.pebbles.size() == a.pebbles.size());
  for (std::size_t i = 0; i < a.pebbles.size(); ++i) {
    CHECK(again.pebbles[i].center == a.pebbles[i].center);
    CHECK(again.pebbles[i].radius == a.pebbles[i].radius);
  }
}

TEST_CASE("pebble fill: a template filled at unit size scales to any size") {
  const Polyhedron& unit = templates()[2].polyhedron();
  const double size = 0.009;
  const PebbleFill small = fill_with_pebbles(unit);
  const PebbleFill real = fill_with_pebbles(unit.transformed(size));
  REQUIRE(real.pebbles.size() == small.pebbles.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < real.pebbles.size(); ++i) {
    worst = std::max(worst, (real.pebbles[i].center - size * small.pebbles[i].center).norm() / size);
    worst = std::max(worst, std::abs(real.pebbles[i].radius - size * small.pebbles[i].radius) / size);
  }
  CHECK(worst < 1e-9);
  const MassProperties scaled = small.properties.scaled(size).with_density(2700.0);
  CHECK(scaled.mass == sfrcdem::testing::approx(real.properties.with_density(2700.0).mass).epsilon(1e-9));
}

TEST_CASE("pebble fill: principal_clump gives a diagonal body and places back exactly") {
  const AggregateTemplateSet& set = templates();
  const PebbleFill fill = fill_with_pebbles(set[3].polyhedron());
  const PebbleClump clump = principal_clump(fill);
  REQUIRE(clump.pebbles.size() == fill.pebbles.size());
  // Re-integrated in the new frame: diagonal and centred to the integrator's accuracy (~1e-4).
  const MassProperties body = union_mass_properties(clump.pebbles);
  CHECK(body.centroid.norm() < 3e-4);
  const double scale = body.inertia.diagonal().maxCoeff();
  CHECK(std::abs(body.inertia(0, 1)) < 3e-4 * scale);
  CHECK(std::abs(body.inertia(0, 2)) < 3e-4 * scale);
  CHECK(std::abs(body.inertia(1, 2)) < 3e-4 * scale);
  CHECK((body.inertia.diagonal() - clump.principal_moments).norm() < 1e-3 * scale);
  // The template's principal frame and the union's nearly coincide (same shape, ~1 % offset).
  CHECK(clump.centroid_in_template.norm() < 0.01);
  // Place it as a builder would, and compare with filling the placed polyhedron's pebbles directly.
  Rng rng(17);
  const AggregatePlacement a = set.draw(rng, 0.01, Vec3(0.05, -0.02, 0.3));
  const Quat qc = a.orientation * clump.orientation_in_template;
  const Vec3 xc = a.position + a.orientation * (a.sieve_size * clump.centroid_in_template);
  for (std::size_t i = 0; i < fill.pebbles.size(); ++i) {
    const Vec3 direct = a.position + a.orientation * (a.sieve_size * fill.pebbles[i].center);
    const Vec3 via_clump = xc + qc * (a.sieve_size * clump.pebbles[i].center);
    CHECK((direct - via_clump).norm() < 1e-12);
  }
}

TEST_CASE("pebble fill: a non-convex body") {
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  v.emplace_back(0.5, 0.5, 0.5);  // apex of an inward dent in the top face
  const Polyhedron dent(v, {{0, 2, 1}, {1, 2, 3}, {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6},
                            {1, 3, 5}, {3, 7, 5}, {4, 5, 8}, {5, 7, 8}, {7, 6, 8}, {6, 4, 8}});
  PebbleFillParams params;
  params.resolution = 64;
  const PebbleFill fill = fill_with_pebbles(dent, params);
  const double d_eq = std::cbrt(6 * dent.volume() / std::numbers::pi);
  CHECK(fill.volume_ratio == sfrcdem::testing::approx(1.0).epsilon(0.03));
  for (const Sphere& p : fill.pebbles) {
    CHECK(dent.signed_distance(p.center) < 0);
    CHECK(p.radius + dent.signed_distance(p.center) <= params.max_protrusion_ratio * d_eq * (1 + 1e-12));
  }
  CHECK_FALSE(fill.properties.volume == 0);
  MESSAGE("dented cube: " << fill.pebbles.size() << " pebbles, V_union/V " << fill.volume_ratio);
}

TEST_CASE("pebble fill: bad parameters throw InputError naming the field") {
  const Polyhedron& body = templates()[0].polyhedron();
  PebbleFillParams p;
  p.min_radius_ratio = 0.0;
  CHECK(error_of([&] { fill_with_pebbles(body, p); }).find("pebble fill: min_radius_ratio") != std::string::npos);
  p = {};
  p.coverage_ratio = 1.5;
  CHECK(error_of([&] { fill_with_pebbles(body, p); }).find("coverage_ratio") != std::string::npos);
  p = {};
  p.resolution = 8;
  CHECK(error_of([&] { fill_with_pebbles(body, p); }).find("resolution") != std::string::npos);
  p = {};
  p.min_radius_ratio = 0.45;  // no point of the body is that deep
  CHECK(error_of([&] { fill_with_pebbles(body, p); }).find("min_radius_ratio") != std::string::npos);
  p = {};
  p.max_protrusion_ratio = -0.1;
  CHECK(error_of([&] { fill_with_pebbles(body, p); }).find("max_protrusion_ratio") != std::string::npos);
}
