#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sfrcdem/specimen/aggregate_shape.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

namespace {

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no exception";
}

AggregateShapeParams ellipsoid(double r1, double r2, double r3, int n = 24) {
  AggregateShapeParams p;
  p.semi_axis_1 = r1;
  p.semi_axis_2 = r2;
  p.semi_axis_3 = r3;
  p.vertex_count = n;
  p.upper_vertex_count = n / 2;
  return p;
}

}  // namespace

TEST_CASE("aggregate shape: vertices lie on the ellipsoid, split by half, azimuths stratified") {
  const AggregateShapeParams p = ellipsoid(0.01, 0.007, 0.005, 25);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const std::vector<Vec3> v = ellipsoid_vertices(p, seed);
    REQUIRE(v.size() == 25);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Vec3 u(v[i].x() / p.semi_axis_1, v[i].y() / p.semi_axis_2, v[i].z() / p.semi_axis_3);
      CHECK(u.squaredNorm() == sfrcdem::testing::approx(1.0).epsilon(1e-12));
      if (i < 12) CHECK(v[i].z() >= 0.0);
      else CHECK(v[i].z() <= 0.0);
    }
    // Upper half: m = 12 slots of 30°; consecutive azimuths (unwrapped) differ by the spacing
    // ± 2δ of it.
    const double spacing = 2 * std::numbers::pi / 12;
    double previous = std::atan2(v[0].y() / p.semi_axis_2, v[0].x() / p.semi_axis_1);
    for (int i = 1; i < 12; ++i) {
      const double phi = std::atan2(v[i].y() / p.semi_axis_2, v[i].x() / p.semi_axis_1);
      const double step = std::remainder(phi - previous, 2 * std::numbers::pi);
      CHECK(step >= (1 - 2 * p.azimuth_jitter) * spacing - 1e-12);
      CHECK(step <= (1 + 2 * p.azimuth_jitter) * spacing + 1e-12);
      previous = phi;
    }
  }
}

TEST_CASE("aggregate shape: polar angles are uniform in area on the unit hemisphere (KS)") {
  // With R = (1, 1, 1), z = cos θ must be uniform on [0, 1) for the upper half.
  const AggregateShapeParams p = ellipsoid(1, 1, 1, 40);
  std::vector<double> z;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    const std::vector<Vec3> v = ellipsoid_vertices(p, seed);
    for (int i = 0; i < 20; ++i) z.push_back(v[i].z());
  }
  std::sort(z.begin(), z.end());
  const double m = static_cast<double>(z.size());
  double d = 0;
  for (std::size_t i = 0; i < z.size(); ++i) d = std::max({d, std::abs(z[i] - i / m), std::abs(z[i] - (i + 1) / m)});
  CHECK(d < 1.95 / std::sqrt(m));
}

TEST_CASE("aggregate shape: same seed, same shape bit for bit; another seed, another shape") {
  const AggregateShapeParams p = ellipsoid(1.0, 0.8, 0.6);
  const AggregateShape a = AggregateShape::random(p, 77), b = AggregateShape::random(p, 77), c = AggregateShape::random(p, 78);
  CHECK(a.raw_vertices() == b.raw_vertices());
  CHECK(a.polyhedron().vertices() == b.polyhedron().vertices());
  CHECK(a.polyhedron().faces() == b.polyhedron().faces());
  CHECK(a.raw_vertices() != c.raw_vertices());
  CHECK(a.polyhedron().vertices() != c.polyhedron().vertices());
  CHECK(a.unit_volume() != c.unit_volume());
}

TEST_CASE("aggregate shape: normalised to centroid, principal axes and unit sieve size") {
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const AggregateShape s = AggregateShape::random(ellipsoid(1.0, 0.75, 0.5, 20 + static_cast<int>(seed % 11)), seed);
    const MassProperties mp = s.polyhedron().mass_properties();
    CHECK(mp.centroid.norm() < 1e-12);
    const Mat3& i = mp.inertia;
    const double scale = i.diagonal().maxCoeff();
    CHECK(std::abs(i(0, 1)) < 1e-10 * scale);
    CHECK(std::abs(i(0, 2)) < 1e-10 * scale);
    CHECK(std::abs(i(1, 2)) < 1e-10 * scale);
    CHECK(i(0, 0) <= i(1, 1));  // x: smallest moment (long axis)
    CHECK(i(1, 1) <= i(2, 2));
    CHECK(s.statistics().sieve_size == sfrcdem::testing::approx(1.0).epsilon(1e-9));
    CHECK(sieve_size(s.polyhedron()) == sfrcdem::testing::approx(1.0).epsilon(1e-9));
    CHECK(s.polyhedron().is_convex());
    CHECK(s.polyhedron().vertex_count() == s.raw_vertices().size());  // an ellipsoid's points are all extreme
    const ShapeStatistics& st = s.statistics();
    CHECK(st.long_extent >= st.intermediate_extent);
    CHECK(st.intermediate_extent >= st.short_extent);
    CHECK((st.sphericity > 0.7 && st.sphericity < 1.0));
  }
}

TEST_CASE("aggregate shape: flat ellipsoids give flat polyhedra, elongated ones elongated") {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const ShapeStatistics flat = AggregateShape::random(ellipsoid(1.0, 0.95, 0.2, 30), seed).statistics();
    const ShapeStatistics rod = AggregateShape::random(ellipsoid(1.0, 0.25, 0.22, 30), seed).statistics();
    const ShapeStatistics round = AggregateShape::random(ellipsoid(1.0, 0.95, 0.9, 30), seed).statistics();
    CAPTURE(seed);
    CHECK(flat.flatness < 0.3);
    CHECK(flat.elongation > 0.7);
    CHECK(rod.elongation < 0.35);
    CHECK(rod.flatness > 0.6);
    CHECK(round.elongation > 0.75);
    CHECK(round.flatness > 0.75);
  }
}

TEST_CASE("sieve size: box min(I, (I + S)/√2); ellipsoid √((I² + S²)/2)") {
  auto box = [](double a, double b, double c) {
    std::vector<Vec3> v;
    for (int k = 0; k < 8; ++k) v.emplace_back((k & 1) * a, ((k >> 1) & 1) * b, ((k >> 2) & 1) * c);
    return ConvexHull(v).polyhedron();
  };
  CHECK(sieve_size(box(3.0, 2.0, 1.8)) == sfrcdem::testing::approx(2.0).epsilon(1e-9));
  CHECK(sieve_size(box(3.0, 2.0, 0.5)) == sfrcdem::testing::approx(2.5 / std::sqrt(2.0)).epsilon(1e-9));
  // Dense points on an ellipsoid with diameters 3, 2, 1: D → √((4 + 1)/2).
  std::vector<Vec3> p;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, s = std::sqrt(1.0 - z * z);
    p.emplace_back(1.5 * s * std::cos(golden * i), 1.0 * s * std::sin(golden * i), 0.5 * z);
  }
  CHECK(sieve_size(ConvexHull(p).polyhedron()) == sfrcdem::testing::approx(std::sqrt(2.5)).epsilon(2e-3));
}

TEST_CASE("aggregate templates: K normalised templates, stable sub-seeds, random placements") {
  const AggregateTemplateSetParams params;
  const AggregateTemplateSet set(params, 2024);
  REQUIRE(set.size() == 5);
  AggregateTemplateSetParams seven = params;
  seven.template_count = 7;
  const AggregateTemplateSet more(seven, 2024);
  for (std::size_t k = 0; k < set.size(); ++k) {
    CHECK(set[k].statistics().sieve_size == sfrcdem::testing::approx(1.0).epsilon(1e-9));
    CHECK(set[k].polyhedron().vertices() == more[k].polyhedron().vertices());  // K does not shift streams
    const auto& sp = set.shape_params()[k];
    CHECK(sp.vertex_count >= params.vertex_count_min);
    CHECK(sp.vertex_count <= params.vertex_count_max);
    CHECK(sp.semi_axis_2 / sp.semi_axis_1 >= params.intermediate_ratio_min);
    CHECK(sp.semi_axis_3 / sp.semi_axis_2 <= params.short_ratio_max);
    MESSAGE("template " << k << ": N = " << set[k].polyhedron().vertex_count() << ", V = " << set[k].unit_volume()
                        << ", I/L = " << set[k].statistics().elongation << ", S/I = " << set[k].statistics().flatness
                        << ", sphericity " << set[k].statistics().sphericity << ", d_eq/D = "
                        << set[k].statistics().equivalent_diameter);
  }
  // Placements: uniform templates, Haar-uniform rotations (E[R] = 0), exact scaling.
  Rng rng(5);
  std::vector<int> counts(set.size(), 0);
  Mat3 mean = Mat3::Zero();
  const int m = 20000;
  for (int i = 0; i < m; ++i) {
    const AggregatePlacement a = set.draw(rng, 0.012);
    ++counts[a.template_index];
    mean += a.orientation.toRotationMatrix();
  }
  mean /= m;
  CHECK(mean.cwiseAbs().maxCoeff() < 0.03);
  for (int c : counts) CHECK(std::abs(c - m / 5) < 4 * std::sqrt(m / 5.0));
  const AggregatePlacement a = set.draw(rng, 0.012, Vec3(0.1, 0.2, 0.3));
  const Polyhedron placed = set.placed(a);
  CHECK(placed.volume() == sfrcdem::testing::approx(set.volume(a)).epsilon(1e-12));
  CHECK(set.volume(a) == sfrcdem::testing::approx(set[a.template_index].unit_volume() * std::pow(0.012, 3)).epsilon(1e-14));
  CHECK((placed.centroid() - a.position).norm() < 1e-12);
  CHECK(sieve_size(placed) == sfrcdem::testing::approx(0.012).epsilon(1e-8));
}

TEST_CASE("aggregate templates: draw_for_volume follows the gradation and the target volume") {
  const AggregateTemplateSet set(AggregateTemplateSetParams{}, 7);
  const Gradation g({{5e-3, 0.0}, {10e-3, 40.0}, {16e-3, 100.0}});
  Rng rng(3);
  const double target = 1.5e-4;  // m³
  const std::vector<AggregatePlacement> a = set.draw_for_volume(rng, g, target);
  double total = 0.0, fine = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    total += set.volume(a[i]);
    if (a[i].sieve_size < 10e-3) fine += set.volume(a[i]);
    if (i > 0) CHECK(a[i].sieve_size <= a[i - 1].sieve_size);
  }
  MESSAGE(a.size() << " aggregates, volume " << total / target << " of the target, " << fine / total
                   << " by volume below 10 mm (curve: 0.40)");
  CHECK(total == sfrcdem::testing::approx(target).epsilon(0.02));
  CHECK(fine / total == sfrcdem::testing::approx(0.40).epsilon(0.05));
}

TEST_CASE("aggregate shape: bad parameters throw InputError naming the field") {
  AggregateShapeParams p;
  p.vertex_count = 5;
  CHECK(error_of([&] { AggregateShape::random(p, 1); }).find("vertex_count") != std::string::npos);
  p = {};
  p.upper_vertex_count = 22;
  CHECK(error_of([&] { AggregateShape::random(p, 1); }).find("upper_vertex_count") != std::string::npos);
  p = {};
  p.azimuth_jitter = 0.7;
  CHECK(error_of([&] { AggregateShape::random(p, 1); }).find("azimuth_jitter") != std::string::npos);
  p = {};
  p.semi_axis_2 = -1;
  CHECK(error_of([&] { AggregateShape::random(p, 1); }).find("semi_axis_2 must be > 0") != std::string::npos);
  AggregateTemplateSetParams t;
  t.short_ratio_max = 0.5;
  CHECK(error_of([&] { AggregateTemplateSet s(t, 1); }).find("aggregate templates: short_ratio_max") != std::string::npos);
  t = {};
  t.vertex_count_min = 40;
  CHECK(error_of([&] { AggregateTemplateSet s(t, 1); }).find("vertex_count_max") != std::string::npos);
  t = {};
  t.upper_vertex_fraction = 0.05;
  CHECK(error_of([&] { AggregateTemplateSet s(t, 1); }).find("upper_vertex_fraction") != std::string::npos);
  const AggregateTemplateSet ok(AggregateTemplateSetParams{}, 1);
  Rng rng(1);
  CHECK(error_of([&] { ok.draw(rng, 0.0); }).find("sieve_size") != std::string::npos);
}
