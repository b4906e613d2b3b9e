#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <random>

#include "sfrcdem/contact/contact_frame.hpp"

using namespace sfrcdem;

TEST_CASE("rotate_into_plane keeps the magnitude and lands in the new plane") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss;
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 n_old = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
    Vec3 v = Vec3(gauss(rng), gauss(rng), gauss(rng));
    v -= n_old * n_old.dot(v);
    const Vec3 n_new = (n_old + 0.3 * Vec3(gauss(rng), gauss(rng), gauss(rng))).normalized();
    const double twist = 0.1 * gauss(rng);
    const Vec3 r = contact::rotate_into_plane(v, n_old, n_new, twist);
    CHECK(r.norm() == sfrcdem::testing::approx(v.norm()).epsilon(1e-12));
    CHECK(std::abs(r.dot(n_new)) < 1e-12 * (1 + v.norm()));
    // A pure twist turns the vector by the twist angle about the normal.
    const Vec3 t = contact::rotate_into_plane(v, n_old, n_old, twist);
    // atan2 of (|v × t|, v·t): acos loses half the digits at small angles.
    CHECK(std::atan2(v.cross(t).norm(), v.dot(t)) == sfrcdem::testing::approx(std::abs(twist)).epsilon(1e-9));
  }
}

TEST_CASE("the frame rotation is the smallest rotation taking n_old to n_new, tilts beyond 90 degrees included") {
  // Reference: Eigen's quaternion between two vectors (an independent construction of the same
  // rotation), applied to an in-plane vector. Tilts from 0 to ~160° (cos down to -0.95); the
  // rotation's normalised-axis branch takes cos ≤ 0.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss;
  int beyond_90 = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 n_old = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
    const Vec3 n_new = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
    if (n_old.dot(n_new) < -0.95) continue;
    beyond_90 += n_old.dot(n_new) < 0;
    Vec3 v = Vec3(gauss(rng), gauss(rng), gauss(rng));
    v -= n_old * n_old.dot(v);
    const Vec3 expected = Eigen::Quaterniond::FromTwoVectors(n_old, n_new) * v;
    const Vec3 r = contact::rotate_into_plane(v, n_old, n_new, 0.0);
    CHECK((r - expected).norm() <= 1e-12 * v.norm());
  }
  CHECK(beyond_90 > 500);
}
