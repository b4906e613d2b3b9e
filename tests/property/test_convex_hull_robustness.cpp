// The convex hull on degenerate inputs, over many seeds: points on the faces of a cube, a
// circle with two apexes, exact duplicates, a small integer lattice, a slab a few ε thick,
// a sphere jittered at 1e-12 — each also shifted far from the origin. Every hull must be closed
// (Euler), convex, and hold every input point within its tolerance ε.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sfrcdem/specimen/convex_hull.hpp"
#include "sfrcdem/specimen/random.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

namespace {

std::vector<Vec3> degenerate_points(std::uint64_t seed, int kind) {
  Rng rng(seed);
  const int n = uniform_int(rng, 4, 300);
  const Vec3 offset = (seed / 6) % 2 ? Vec3(1e6, -3e5, 7e4) : Vec3::Zero();
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    Vec3 x;
    switch (kind) {
      case 0: {  // on the faces of a cube: many coplanar points
        const int f = uniform_int(rng, 0, 5);
        x = Vec3(uniform_real(rng, -1, 1), uniform_real(rng, -1, 1), uniform_real(rng, -1, 1));
        x[f / 2] = f % 2 ? 1.0 : -1.0;
        break;
      }
      case 1: {  // a circle and two apexes: the cone faces all meet the circle's plane
        const double a = uniform_real(rng, 0, 2 * std::numbers::pi);
        x = i < 2 ? Vec3(0, 0, i ? 1.0 : -1.0) : Vec3(std::cos(a), std::sin(a), 0);
        break;
      }
      case 2: {  // exact duplicates of ten points
        Rng pick(seed * 7 + static_cast<std::uint64_t>(uniform_int(rng, 0, 9)));
        x = uniform_unit_vector(pick);
        break;
      }
      case 3:  // a 3 × 3 × 3 lattice
        x = Vec3(uniform_int(rng, 0, 2), uniform_int(rng, 0, 2), uniform_int(rng, 0, 2));
        break;
      case 4:  // a slab 1e-9 thick plus one point off it: facets a few ε from coplanar
        x = Vec3(uniform_real(rng, 0, 1), uniform_real(rng, 0, 1), 1e-9 * uniform01(rng));
        if (i == 0) x.z() = 0.5;
        break;
      default:  // a sphere with 1e-12 jitter: near-duplicates and near-coplanar quadruples
        x = uniform_unit_vector(rng) + 1e-12 * uniform_unit_vector(rng);
        break;
    }
    p.push_back(3.0 * x + offset);
  }
  return p;
}

}  // namespace

TEST_CASE("convex hull on 1800 degenerate point sets") {
  int built = 0, rejected = 0;
  for (std::uint64_t seed = 0; seed < 1800; ++seed) {
    const int kind = static_cast<int>(seed % 6);
    const std::vector<Vec3> p = degenerate_points(seed, kind);
    CAPTURE(seed);
    CAPTURE(kind);
    try {
      const ConvexHull hull(p);
      double worst = -1e300;
      for (const Vec3& x : p) worst = std::max(worst, hull.max_plane_distance(x));
      CHECK(worst <= hull.tolerance());
      CHECK(static_cast<long>(hull.vertex_count()) - static_cast<long>(hull.edge_count()) +
                static_cast<long>(hull.face_count()) == 2);
      CHECK(hull.polyhedron().is_convex());
      if ((kind == 0 || kind == 3) && seed % 4 == 0) {
        // No vertex is redundant: each lies more than ε outside the hull of the others (points
        // inside a cube face or on a lattice edge must have been dropped).
        for (std::size_t v = 0; v < hull.vertex_count(); ++v) {
          std::vector<Vec3> others;
          for (std::size_t w = 0; w < hull.vertex_count(); ++w)
            if (w != v) others.push_back(hull.vertices()[w]);
          try {
            CHECK(ConvexHull(others).max_plane_distance(hull.vertices()[v]) > hull.tolerance());
          } catch (const InputError&) {  // the others are flat: v is extreme
          }
        }
      }
      if (kind == 1) {  // both apexes are vertices
        const auto& src = hull.source_indices();
        CHECK(std::find(src.begin(), src.end(), 0u) != src.end());
        CHECK(std::find(src.begin(), src.end(), 1u) != src.end());
      }
      ++built;
    } catch (const InputError&) {
      // Only sets that really are degenerate: duplicates of < 4 distinct points, or a lattice
      // sample that is flat.
      CHECK((kind == 2 || kind == 3));
      ++rejected;
    }
  }
  MESSAGE(built << " hulls built, " << rejected << " degenerate sets rejected");
}
