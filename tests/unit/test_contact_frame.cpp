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
