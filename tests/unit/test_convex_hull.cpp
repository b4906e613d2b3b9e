#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sfrcdem/specimen/convex_hull.hpp"
#include "sfrcdem/specimen/random.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

namespace {

std::vector<Vec3> random_points(std::uint64_t seed, int n, int kind) {
  Rng rng(seed);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    switch (kind) {
      case 0:  // uniform in a box with unequal sides, off the origin
        p.emplace_back(uniform_real(rng, 2.0, 5.0), uniform_real(rng, -1.0, 0.0), uniform_real(rng, 10.0, 10.5));
        break;
      case 1:  // on a sphere: every point is a vertex
        p.push_back(3.0 * uniform_unit_vector(rng));
        break;
      case 2: {  // in a ball, clustered towards the centre
        const double r = std::pow(uniform01(rng), 2.0);
        p.push_back(r * uniform_unit_vector(rng));
        break;
      }
      default: {  // on a coarse lattice: many coplanar and collinear points
        p.emplace_back(uniform_int(rng, 0, 4) * 0.25, uniform_int(rng, 0, 4) * 0.25, uniform_int(rng, 0, 3) * 0.5);
        break;
      }
    }
  }
  return p;
}

/// Stratified ("jittered") Monte Carlo volume: one random point per cell of a k³ grid over the
/// bounding box.
double monte_carlo_volume(const ConvexHull& hull, std::uint64_t seed, int k) {
  Eigen::AlignedBox3d box;
  for (const Vec3& v : hull.vertices()) box.extend(v);
  const Vec3 size = box.sizes();
  Rng rng(seed);
  long inside = 0;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l) {
        const Vec3 u((i + uniform01(rng)) / k, (j + uniform01(rng)) / k, (l + uniform01(rng)) / k);
        inside += hull.max_plane_distance(box.min() + size.cwiseProduct(u)) <= 0.0;
      }
  return static_cast<double>(inside) / (static_cast<double>(k) * k * k) * size.prod();
}

void check_hull(const ConvexHull& hull, const std::vector<Vec3>& points) {
  const double eps = hull.tolerance();
  const auto v = static_cast<long>(hull.vertex_count());
  const auto e = static_cast<long>(hull.edge_count());
  const auto f = static_cast<long>(hull.face_count());
  CHECK(v - e + f == 2);
  CHECK(2 * e == 3 * f);
  // Every input point inside or within ε: with the vertices, this is "each face plane has the
  // whole set on one side", i.e. convexity.
  double worst = -1e300;
  for (const Vec3& p : points) worst = std::max(worst, hull.max_plane_distance(p));
  CHECK(worst <= eps);
  // Closed, outward, positive volume (the Polyhedron constructor validates the topology).
  const Polyhedron poly = hull.polyhedron();
  CHECK(poly.volume() > 0);
  CHECK(poly.is_convex());
  for (std::size_t k = 0; k < hull.vertex_count(); ++k) CHECK(points[hull.source_indices()[k]] == hull.vertices()[k]);
}

}  // namespace

TEST_CASE("convex hull of 250 random point sets: contains all points, Euler, convex, volume") {
  int volume_checks = 0;
  double worst_volume_error = 0.0;
  for (std::uint64_t seed = 0; seed < 250; ++seed) {
    const int kind = static_cast<int>(seed % 4);
    Rng size_rng(1000 + seed);
    const int n = kind == 3 ? uniform_int(size_rng, 10, 200) : uniform_int(size_rng, 4, 400);
    std::vector<Vec3> points;
    try {
      points = random_points(seed, n, kind);
      const ConvexHull hull(points);
      CAPTURE(seed);
      CAPTURE(n);
      check_hull(hull, points);
      if (kind == 1) CHECK(hull.vertex_count() == points.size());
      if (seed % 5 == 0) {
        const double mc = monte_carlo_volume(hull, seed, 40);
        const double exact = hull.polyhedron().volume();
        worst_volume_error = std::max(worst_volume_error, std::abs(mc / exact - 1.0));
        CHECK(mc == sfrcdem::testing::approx(exact).epsilon(0.01));
        ++volume_checks;
      }
    } catch (const InputError&) {
      // Only a handful of lattice points can be coplanar; nothing else may be rejected.
      CHECK(kind == 3);
      CHECK(n < 20);
    }
  }
  CHECK(volume_checks == 50);
  MESSAGE("worst Monte Carlo volume difference: " << worst_volume_error);
}

TEST_CASE("convex hull: a cube sampled on a 5x5x5 lattice has 8 vertices, 12 triangles, 18 edges") {
  std::vector<Vec3> points;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k) points.emplace_back(0.5 * i - 1, 0.5 * j - 1, 0.5 * k - 1);
  const ConvexHull hull(points);
  CHECK(hull.vertex_count() == 8);
  CHECK(hull.face_count() == 12);
  CHECK(hull.edge_count() == 18);
  for (const Vec3& v : hull.vertices()) CHECK(v.cwiseAbs().minCoeff() == 1.0);
  CHECK(hull.polyhedron().volume() == sfrcdem::testing::approx(8.0).epsilon(1e-14));
  check_hull(hull, points);
}

TEST_CASE("convex hull: points on edges and faces processed first are not kept as vertices") {
  // Edge midpoints and face centres of a box listed before its corners.
  std::vector<Vec3> points = {{0.5, 0, 0}, {0.5, 1, 1}, {0, 0.5, 0}, {1, 0.5, 1}, {0.5, 0.5, 0}, {0.5, 0.5, 1},
                              {0, 0, 0.5}, {1, 1, 0.5}, {0.5, 0.5, 0.5}};
  for (int c = 0; c < 8; ++c) points.emplace_back(c & 1, (c >> 1) & 1, (c >> 2) & 1);
  const ConvexHull hull(points);
  CHECK(hull.vertex_count() == 8);
  CHECK(hull.face_count() == 12);
  check_hull(hull, points);
}

TEST_CASE("convex hull: a pyramid over a densely sampled square base") {
  std::vector<Vec3> points;
  Rng rng(3);
  for (int i = 0; i < 300; ++i) points.emplace_back(uniform_real(rng, 0, 1), uniform_real(rng, 0, 1), 0.0);
  points.emplace_back(0, 0, 0);
  points.emplace_back(1, 0, 0);
  points.emplace_back(0, 1, 0);
  points.emplace_back(1, 1, 0);
  points.emplace_back(0.5, 0.5, 0.7);
  const ConvexHull hull(points);
  CHECK(hull.vertex_count() == 5);
  CHECK(hull.face_count() == 6);
  CHECK(hull.polyhedron().volume() == sfrcdem::testing::approx(0.7 / 3).epsilon(1e-13));
  check_hull(hull, points);
}

TEST_CASE("convex hull: near-duplicate points change nothing") {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const std::vector<Vec3> base = random_points(seed, 60, 1);
    std::vector<Vec3> points = base;
    Rng rng(seed + 77);
    for (const Vec3& p : base)
      for (int copy = 0; copy < 3; ++copy) points.push_back(p + 1e-13 * uniform_unit_vector(rng));
    const ConvexHull clean(base), noisy(points);
    CHECK(noisy.vertex_count() == clean.vertex_count());
    CHECK(noisy.face_count() == clean.face_count());
    CHECK(noisy.polyhedron().volume() == sfrcdem::testing::approx(clean.polyhedron().volume()).epsilon(1e-10));
    check_hull(noisy, points);
  }
}

TEST_CASE("convex hull: bad inputs throw InputError naming the problem") {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const std::vector<Vec3> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  CHECK(message([&] { ConvexHull h(three); }).find("points must hold at least 4") != std::string::npos);
  std::vector<Vec3> flat;
  for (int i = 0; i < 10; ++i) flat.emplace_back(i % 3, i / 3, 0.0);
  CHECK(message([&] { ConvexHull h(flat); }).find("coplanar") != std::string::npos);
  std::vector<Vec3> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  CHECK(message([&] { ConvexHull h(line); }).find("collinear") != std::string::npos);
  std::vector<Vec3> same(5, Vec3(1, 2, 3));
  CHECK(message([&] { ConvexHull h(same); }).find("coincident") != std::string::npos);
  std::vector<Vec3> nan = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, std::nan("")}};
  CHECK(message([&] { ConvexHull h(nan); }).find("points[3]") != std::string::npos);
  ConvexHullOptions bad;
  bad.relative_tolerance = -1;
  CHECK(message([&] { ConvexHull h(line, bad); }).find("relative_tolerance") != std::string::npos);
}

TEST_CASE("convex hull: large point sets (1e5 in a ball, 1e4 on a sphere)") {
  for (int n : {1000, 10000, 100000}) {
    const std::vector<Vec3> ball = random_points(5, n, 2);
    const std::vector<Vec3> sphere = random_points(6, n / 10, 1);
    const auto t0 = std::chrono::steady_clock::now();
    const ConvexHull h1(ball);
    const auto t1 = std::chrono::steady_clock::now();
    const ConvexHull h2(sphere);
    const auto t2 = std::chrono::steady_clock::now();
    MESSAGE(n << " points in a ball: " << h1.vertex_count() << " vertices, "
              << std::chrono::duration<double, std::milli>(t1 - t0).count() << " ms; " << n / 10
              << " points on a sphere (all vertices): " << std::chrono::duration<double, std::milli>(t2 - t1).count()
              << " ms");
    CHECK(h1.vertex_count() > 4);
    CHECK(h2.vertex_count() == sphere.size());
  }
}
