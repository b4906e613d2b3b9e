#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "sfrcdem/specimen/orientation.hpp"
#include "sfrcdem/specimen/random.hpp"

using namespace sfrcdem;
using specimen::orientation;

TEST_CASE("orientation: sign convention follows (b - a) x (c - a)") {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  CHECK(orientation(a, b, c, Vec3(0.2, 0.3, 1.0)) == 1);
  CHECK(orientation(a, b, c, Vec3(0.2, 0.3, -1.0)) == -1);
  CHECK(orientation(a, b, c, Vec3(0.2, 0.3, 0.0)) == 0);
  // Far below the floating-point filter: only the exact stage can decide these.
  CHECK(orientation(a, b, c, Vec3(0.5, 0.5, 1e-300)) == 1);
  CHECK(orientation(a, b, c, Vec3(0.5, 0.5, -1e-300)) == -1);
}

TEST_CASE("orientation: exact on coplanar points with large offsets, antisymmetric under swaps") {
  specimen::Rng rng(11);
  int zeros = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    // Points on the plane z = x + 2y with coordinates that are small integers times 2^-10, shifted
    // far from the origin: the plane equation holds exactly, though floating point sees noise.
    auto on_plane = [&] {
      const double x = std::floor(specimen::uniform_real(rng, -1000, 1000)) * 0x1p-10 + 4096.0;
      const double y = std::floor(specimen::uniform_real(rng, -1000, 1000)) * 0x1p-10 + 4096.0;
      return Vec3(x, y, x + 2 * y);
    };
    const Vec3 a = on_plane(), b = on_plane(), c = on_plane(), d = on_plane();
    zeros += orientation(a, b, c, d) == 0;
    // Move d off the plane by one unit in the last place of z.
    const Vec3 up(d.x(), d.y(), std::nextafter(d.z(), 1e300));
    const int s = orientation(a, b, c, up);
    const Vec3 n = (b - a).cross(c - a);
    if (n.norm() > 0) {
      // Above the plane means along +z relative to it here iff the normal has n_z > 0.
      CHECK(s == (n.z() > 0 ? 1 : -1));
      CHECK(orientation(b, a, c, up) == -s);
      CHECK(orientation(b, c, a, up) == s);
    }
  }
  CHECK(zeros == 2000);
}
