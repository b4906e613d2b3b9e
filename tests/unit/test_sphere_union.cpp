#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sfrcdem/specimen/random.hpp"
#include "sfrcdem/specimen/sphere_union.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

namespace {

struct AxialUnion {
  double volume, axial, transverse;  ///< at unit density, about the centroid
};

/// Two equal spheres of radius r with centres ±s on an axis: each cross-section is the larger
/// of two concentric discs, a² = r² − (|x| − s)², so the union's V, I_axial = ∫πa⁴/2 and
/// I_transverse = ∫(πa⁴/4 + πa²x²) are 1-D polynomial integrals (composite Simpson, exact to
/// round-off at this step count).
AxialUnion two_sphere_union(double r, double s) {
  const int n = 20000;
  const double lo = 0.0, hi = s + r, h = (hi - lo) / n;
  double v = 0, ia = 0, it = 0;
  for (int i = 0; i <= n; ++i) {
    const double x = lo + i * h;
    const double u = x - s;
    const double a2 = std::max(0.0, r * r - u * u);
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    v += w * std::numbers::pi * a2;
    ia += w * 0.5 * std::numbers::pi * a2 * a2;
    it += w * (0.25 * std::numbers::pi * a2 * a2 + std::numbers::pi * a2 * x * x);
  }
  const double f = 2.0 * h / 3.0;  // ×2 for x < 0
  return {v * f, ia * f, it * f};
}

double tensor_error(const Mat3& a, const Mat3& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST_CASE("sphere union: one sphere") {
  const double r = 0.004, rho = 2650;
  const Sphere s{Vec3(0.1, -0.2, 0.3), r};
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  double previous = 1.0;
  for (int res : {40, 80, 160, 320}) {
    const MassProperties p = union_mass_properties(std::span(&s, 1), rho, res);
    const double ev = std::abs(p.volume * rho / m - 1.0);
    const double ei = tensor_error(p.inertia, 0.4 * m * r * r * Mat3::Identity());
    MESSAGE("resolution " << res << ": volume error " << ev << ", inertia error " << ei);
    CHECK((p.centroid - s.center).norm() < 1e-9 * r);
    CHECK(std::max(ev, ei) < 0.75 * previous);
    previous = std::max(ev, ei);
  }
  CHECK(previous < 1e-4);
}

TEST_CASE("sphere union: two touching spheres, I_axial = 0.8 m r², I_transverse = 2.8 m r²") {
  const double r = 0.5e-3, rho = 7800;
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;  // one sphere
  Rng rng(12);
  for (int trial = 0; trial < 5; ++trial) {
    const Quat q = trial == 0 ? Quat::Identity() : uniform_rotation(rng);
    const Vec3 axis = q * Vec3::UnitX();
    const Vec3 c(0.01, 0.02, -0.03);
    const std::vector<Sphere> s = {{c - r * axis, r}, {c + r * axis, r}};
    const MassProperties p = union_mass_properties(s, rho);
    CHECK(p.mass == sfrcdem::testing::approx(2 * m).epsilon(1e-3));
    CHECK((p.centroid - c).norm() < 1e-6 * r);
    const Mat3 rot = q.toRotationMatrix();
    const Mat3 exact = rot * Vec3(0.8 * m * r * r, 2.8 * m * r * r, 2.8 * m * r * r).asDiagonal() * rot.transpose();
    const double e = tensor_error(p.inertia, exact);
    if (trial == 0) MESSAGE("touching spheres, inertia error " << e);
    CHECK(e < 0.01);
  }
}

TEST_CASE("sphere union: two overlapping spheres against the exact lens geometry") {
  const double r = 1.0, rho = 1.0;
  for (double s : {0.2, 0.5, 0.8}) {  // half the centre distance, in radii
    const AxialUnion exact = two_sphere_union(r, s);
    // Closed form of the volume: 2π(2r³/3 + r²s − s³/3).
    CHECK(exact.volume == sfrcdem::testing::approx(2 * std::numbers::pi * (2.0 / 3.0 + s - s * s * s / 3.0)).epsilon(1e-10));
    const std::vector<Sphere> sp = {{Vec3(0, 0, -s), r}, {Vec3(0, 0, s), r}};
    const MassProperties p = union_mass_properties(sp, rho);
    CHECK(p.volume == sfrcdem::testing::approx(exact.volume).epsilon(1e-3));
    CHECK(p.inertia(2, 2) == sfrcdem::testing::approx(exact.axial).epsilon(0.01));
    CHECK(p.inertia(0, 0) == sfrcdem::testing::approx(exact.transverse).epsilon(0.01));
    CHECK(p.inertia(1, 1) == sfrcdem::testing::approx(exact.transverse).epsilon(0.01));
    CHECK(std::abs(p.inertia(0, 1)) < 1e-6 * exact.transverse);
    MESSAGE("s/r = " << s << ": volume error " << p.volume / exact.volume - 1 << ", axial " << p.inertia(2, 2) / exact.axial - 1
                     << ", transverse " << p.inertia(0, 0) / exact.transverse - 1);
    // Summing pebble inertias would be wrong by the lens: make sure we are not doing that.
    CHECK(p.volume < 2 * 4.0 / 3.0 * std::numbers::pi - 0.1);
  }
}

TEST_CASE("sphere union: disjoint spheres equal the parallel-axis sum; far from the origin") {
  Rng rng(3);
  std::vector<Sphere> s;
  for (int i = 0; i < 6; ++i) s.push_back({Vec3(3.0 * i, uniform_real(rng, -1, 1), 0.5 * i), uniform_real(rng, 0.3, 1.0)});
  double m = 0;
  Vec3 cm = Vec3::Zero();
  for (const Sphere& p : s) {
    const double mi = 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius, 3);
    m += mi;
    cm += mi * p.center;
  }
  cm /= m;
  Mat3 inertia = Mat3::Zero();
  for (const Sphere& p : s) {
    const double mi = 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius, 3);
    const Vec3 d = p.center - cm;
    inertia += 0.4 * mi * p.radius * p.radius * Mat3::Identity() + mi * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }
  const MassProperties u = union_mass_properties(s, 1.0, 320);
  CHECK(u.volume == sfrcdem::testing::approx(m).epsilon(2e-3));
  CHECK((u.centroid - cm).norm() < 1e-3);
  CHECK(tensor_error(u.inertia, inertia) < 2e-3);
  // The same set moved far away gives the same inertia (coordinates are taken relative to the box).
  std::vector<Sphere> far = s;
  for (Sphere& p : far) p.center += Vec3(1e4, -2e4, 3e4);
  const MassProperties uf = union_mass_properties(far, 1.0, 320);
  CHECK(tensor_error(uf.inertia, u.inertia) < 1e-9);
  CHECK((uf.centroid - u.centroid - Vec3(1e4, -2e4, 3e4)).norm() < 1e-8);
}

TEST_CASE("sphere union: bad inputs throw InputError naming the field") {
  auto error_of = [](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const std::vector<Sphere> none;
  CHECK(error_of([&] { union_mass_properties(none); }).find("spheres must not be empty") != std::string::npos);
  const std::vector<Sphere> bad = {{Vec3::Zero(), 1.0}, {Vec3::Zero(), 1.0}, {Vec3::Zero(), -1.0}};
  CHECK(error_of([&] { union_mass_properties(bad); }).find("spheres[2].radius") != std::string::npos);
  const std::vector<Sphere> ok = {{Vec3::Zero(), 1.0}};
  CHECK(error_of([&] { union_mass_properties(ok, 1.0, 4); }).find("resolution") != std::string::npos);
  CHECK(error_of([&] { union_mass_properties(ok, -1.0); }).find("density") != std::string::npos);
}
