#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sfrcdem/specimen/convex_hull.hpp"
#include "sfrcdem/specimen/polyhedron.hpp"
#include "sfrcdem/specimen/random.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

namespace {

/// Axis-aligned box [0, a] × [0, b] × [0, c] as 12 outward triangles.
Polyhedron box(double a, double b, double c) {
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back((k & 1) * a, ((k >> 1) & 1) * b, ((k >> 2) & 1) * c);
  const std::vector<Polyhedron::Face> f = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                           {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return Polyhedron(v, f);
}

/// Unit cube whose top face is replaced by an inward pyramid with apex (0.5, 0.5, 0.5).
Polyhedron dented_cube() {
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  v.emplace_back(0.5, 0.5, 0.5);  // 8: apex of the dent
  const std::vector<Polyhedron::Face> f = {{0, 2, 1}, {1, 2, 3}, {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                                           {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5},
                                           // the top ring 4-5-7-6 joined to the apex, oriented outward (up)
                                           {4, 5, 8}, {5, 7, 8}, {7, 6, 8}, {6, 4, 8}};
  return Polyhedron(v, f);
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no exception";
}

void check_matrix(const Mat3& a, const Mat3& b, double tol) {
  CHECK((a - b).norm() <= tol * (1.0 + b.norm()));
}

}  // namespace

TEST_CASE("polyhedron: unit cube is exact") {
  const Polyhedron cube = box(1, 1, 1);
  CHECK(cube.volume() == sfrcdem::testing::approx(1.0).epsilon(1e-15));
  CHECK((cube.centroid() - Vec3(0.5, 0.5, 0.5)).norm() < 1e-15);
  CHECK(cube.surface_area() == sfrcdem::testing::approx(6.0).epsilon(1e-15));
  const MassProperties mp = cube.mass_properties(2400.0);
  CHECK(mp.mass == sfrcdem::testing::approx(2400.0).epsilon(1e-15));
  check_matrix(mp.inertia, Mat3::Identity() * 2400.0 / 6.0, 1e-14);
  CHECK(cube.is_convex());
  CHECK(cube.vertex_count() - cube.edge_count() + cube.face_count() == 2);
}

TEST_CASE("polyhedron: rotated, translated box: inertia R diag Rᵀ, principal frame recovers R") {
  Rng rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    const double a = uniform_real(rng, 0.5, 3), b = uniform_real(rng, 0.5, 3), c = uniform_real(rng, 0.5, 3);
    const Quat q = uniform_rotation(rng);
    const Vec3 t(uniform_real(rng, -100, 100), uniform_real(rng, -100, 100), uniform_real(rng, -100, 100));
    const double rho = 2650.0;
    const Polyhedron body = box(a, b, c).transformed(1.0, q, t);
    const MassProperties mp = body.mass_properties(rho);
    const double m = rho * a * b * c;
    CHECK(mp.volume == sfrcdem::testing::approx(a * b * c).epsilon(1e-12));
    CHECK(mp.mass == sfrcdem::testing::approx(m).epsilon(1e-12));
    const Mat3 r = q.toRotationMatrix();
    CHECK((mp.centroid - (t + r * Vec3(a, b, c) / 2)).norm() < 1e-11 * t.norm());
    const Vec3 d(m * (b * b + c * c) / 12, m * (c * c + a * a) / 12, m * (a * a + b * b) / 12);
    check_matrix(mp.inertia, r * d.asDiagonal() * r.transpose(), 1e-10);
    const PrincipalFrame pf = principal_frame(mp.inertia);
    Vec3 sorted = d;
    std::sort(sorted.data(), sorted.data() + 3);
    CHECK((pf.moments - sorted).norm() < 1e-10 * sorted.norm());
    CHECK(pf.axes.determinant() == sfrcdem::testing::approx(1.0).epsilon(1e-12));
    check_matrix(pf.axes * pf.moments.asDiagonal() * pf.axes.transpose(), mp.inertia, 1e-10);
    // In the principal frame the body's inertia is diagonal.
    const MassProperties body_frame = mp.transformed(pf.orientation().conjugate());
    CHECK((body_frame.inertia - Mat3(pf.moments.asDiagonal())).norm() < 1e-9 * sorted.norm());
  }
}

TEST_CASE("polyhedron: corner tetrahedron matches the analytic inertia") {
  // Vertices O, aX, bY, cZ: V = abc/6, centroid (a, b, c)/4, and about the centroid
  // ∫x'² = 3Va²/80, ∫x'y' = −Vab/80, so I_xx = 3m(b² + c²)/80, I_xy = +m·ab/80.
  const double a = 1.0, b = 2.0, c = 3.0, rho = 7800.0;
  const std::vector<Vec3> v = {{0, 0, 0}, {a, 0, 0}, {0, b, 0}, {0, 0, c}};
  const Polyhedron tet(v, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  const double vol = a * b * c / 6, m = rho * vol;
  CHECK(tet.volume() == sfrcdem::testing::approx(vol).epsilon(1e-15));
  CHECK((tet.centroid() - Vec3(a, b, c) / 4).norm() < 1e-15);
  Mat3 exact;
  exact << 3 * m * (b * b + c * c) / 80, m * a * b / 80, m * a * c / 80,
           m * a * b / 80, 3 * m * (a * a + c * c) / 80, m * b * c / 80,
           m * a * c / 80, m * b * c / 80, 3 * m * (a * a + b * b) / 80;
  check_matrix(tet.mass_properties(rho).inertia, exact, 1e-14);
  // The same from the hull of the four points, moved and turned.
  Rng rng(9);
  const Quat q = uniform_rotation(rng);
  const Vec3 t(5, -7, 11);
  std::vector<Vec3> moved;
  for (const Vec3& p : v) moved.push_back(t + q * p);
  const MassProperties mp = ConvexHull(moved).polyhedron().mass_properties(rho);
  check_matrix(mp.inertia, q.toRotationMatrix() * exact * q.toRotationMatrix().transpose(), 1e-12);
}

TEST_CASE("polyhedron: hull of points on a sphere converges to the sphere") {
  const double r = 0.01, rho = 2700.0;
  const double v_exact = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double i_exact = 0.4 * rho * v_exact * r * r;
  double previous = 1.0;
  for (int n : {100, 1000, 10000}) {
    std::vector<Vec3> p;  // Fibonacci lattice: quasi-uniform
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - (2.0 * i + 1.0) / n;
      const double s = std::sqrt(1.0 - z * z);
      p.push_back(r * Vec3(s * std::cos(golden * i), s * std::sin(golden * i), z));
    }
    const MassProperties mp = ConvexHull(p).polyhedron().mass_properties(rho);
    const double ev = std::abs(mp.volume / v_exact - 1.0);
    const double ei = (mp.inertia - i_exact * Mat3::Identity()).norm() / i_exact;
    MESSAGE(n << " points: volume error " << ev << ", inertia error " << ei);
    CHECK(ev < previous);
    CHECK(ei < 4.0 * ev);
    previous = ev;
  }
  CHECK(previous < 1e-3);
}

TEST_CASE("polyhedron: inside test and signed distance, convex and not") {
  const Polyhedron cube = box(1, 1, 1);
  CHECK(cube.signed_distance(Vec3(0.5, 0.5, 0.5)) == sfrcdem::testing::approx(-0.5));
  CHECK(cube.signed_distance(Vec3(0.9, 0.5, 0.5)) == sfrcdem::testing::approx(-0.1));
  CHECK(cube.signed_distance(Vec3(2.0, 0.5, 0.5)) == sfrcdem::testing::approx(1.0));
  CHECK(cube.signed_distance(Vec3(2.0, 2.0, 0.5)) == sfrcdem::testing::approx(std::sqrt(2.0)));
  CHECK(cube.signed_distance(Vec3(2.0, 2.0, 2.0)) == sfrcdem::testing::approx(std::sqrt(3.0)));
  CHECK(cube.contains(Vec3(0.2, 0.3, 0.4)));
  CHECK_FALSE(cube.contains(Vec3(1.2, 0.3, 0.4)));
  CHECK(cube.winding_number(Vec3(0.2, 0.3, 0.4)) == sfrcdem::testing::approx(1.0));
  CHECK(std::abs(cube.winding_number(Vec3(3.0, 0.3, 0.4))) < 1e-12);

  const Polyhedron dent = dented_cube();
  CHECK_FALSE(dent.is_convex());
  CHECK(dent.volume() == sfrcdem::testing::approx(1.0 - 0.5 / 3.0).epsilon(1e-14));
  CHECK(dent.contains(Vec3(0.5, 0.5, 0.3)));
  CHECK_FALSE(dent.contains(Vec3(0.5, 0.5, 0.8)));  // in the dent
  CHECK(dent.contains(Vec3(0.1, 0.5, 0.85)));
  CHECK_FALSE(dent.contains(Vec3(0.1, 0.5, 0.95)));
  CHECK(dent.signed_distance(Vec3(0.5, 0.5, 0.3)) == sfrcdem::testing::approx(-0.2));  // nearest: the apex
  // Above the apex, inside the dent: distance to the dent's faces x + z = 1 etc.
  CHECK(dent.signed_distance(Vec3(0.5, 0.5, 0.9)) == sfrcdem::testing::approx(0.4 / std::sqrt(2.0)));
  // Random points: the sign agrees with the winding number, the magnitude with the plane bound.
  Rng rng(1);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(uniform_real(rng, -0.5, 1.5), uniform_real(rng, -0.5, 1.5), uniform_real(rng, -0.5, 1.5));
    const double s = dent.signed_distance(p);
    CHECK((s < 0) == (dent.winding_number(p) > 0.5));
    CHECK(std::abs(s) == sfrcdem::testing::approx(dent.distance_to_surface(p)));
    const double sc = cube.signed_distance(p);
    CHECK((sc <= 0) == cube.contains(p));
  }
}

TEST_CASE("polyhedron: scaling and density follow similarity") {
  const Polyhedron cube = box(1, 2, 3);
  const MassProperties mp = cube.mass_properties(1000.0);
  const MassProperties big = cube.transformed(2.5).mass_properties(1000.0);
  const MassProperties expected = mp.scaled(2.5);
  CHECK(big.volume == sfrcdem::testing::approx(expected.volume));
  CHECK((big.centroid - expected.centroid).norm() < 1e-12);
  check_matrix(big.inertia, expected.inertia, 1e-12);
  check_matrix(mp.with_density(3000.0).inertia, 3.0 * mp.inertia, 1e-15);
}

TEST_CASE("polyhedron: bad surfaces throw InputError naming the face") {
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  std::vector<Polyhedron::Face> f = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                     {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  auto open = f;
  open.pop_back();
  CHECK(error_of([&] { Polyhedron p(v, open); }).find("not closed") != std::string::npos);
  auto flipped = f;
  std::swap(flipped[3][0], flipped[3][1]);
  CHECK(error_of([&] { Polyhedron p(v, flipped, "aggregate 3: "); }).find("aggregate 3: faces[") != std::string::npos);
  auto inward = f;
  for (auto& t : inward) std::swap(t[0], t[1]);
  CHECK(error_of([&] { Polyhedron p(v, inward); }).find("oriented outward") != std::string::npos);
  auto out_of_range = f;
  out_of_range[5][2] = 8;
  CHECK(error_of([&] { Polyhedron p(v, out_of_range); }).find("faces[5]") != std::string::npos);
  auto bad_vertex = v;
  bad_vertex[6].y() = INFINITY;
  CHECK(error_of([&] { Polyhedron p(bad_vertex, f); }).find("vertices[6]") != std::string::npos);
}
