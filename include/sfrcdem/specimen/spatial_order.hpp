#pragma once
// Balls stored in space-filling-curve order. The packer leaves the matrix balls in the random
// order they were placed in, so a ball's bonded neighbours sit anywhere in the particle arrays
// and every contact of a test reads two cache lines from memory. Sorted along a Morton curve of
// cells, neighbours in all three directions sit close in the arrays (the study-size SHPB step
// 6 % faster, bench/RESULTS.md §0.10). The balls themselves are unchanged, only their order.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/specimen/sphere_union.hpp"

namespace sfrcdem::specimen {

namespace spatial_order_detail {
/// The low 10 bits of v spread to every third bit.
inline std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}
}  // namespace spatial_order_detail

/// Morton key of cell (i, j, k), each below 1024.
inline std::uint32_t morton_key(std::uint32_t i, std::uint32_t j, std::uint32_t k) {
  using spatial_order_detail::spread_bits;
  return spread_bits(i) | (spread_bits(j) << 1) | (spread_bits(k) << 2);
}

/// Reorders `balls` along the Morton curve of cubic cells of edge `cell` [m] (stable: balls of
/// one cell keep their order, so the result depends on the input alone). The cell is widened
/// so that the extent fits 1024 cells per axis.
inline void order_by_cell(std::vector<Sphere>& balls, double cell) {
  require_positive("spatial order cell", cell);
  if (balls.size() < 2) return;
  Vec3 lo = balls[0].center, hi = balls[0].center;
  for (std::size_t n = 0; n < balls.size(); ++n) {
    if (!balls[n].center.allFinite())
      throw SimulationError("spatial order: ball " + std::to_string(n) + " has a non-finite centre");
    lo = lo.cwiseMin(balls[n].center), hi = hi.cwiseMax(balls[n].center);
  }
  cell = std::max(cell, (hi - lo).maxCoeff() / 1023.0);
  std::vector<std::uint32_t> key(balls.size());
  for (std::size_t n = 0; n < balls.size(); ++n) {
    const Vec3 c = (balls[n].center - lo) / cell;
    key[n] = morton_key(static_cast<std::uint32_t>(c.x()), static_cast<std::uint32_t>(c.y()),
                        static_cast<std::uint32_t>(c.z()));
  }
  std::vector<std::size_t> order(balls.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  std::vector<Sphere> sorted;
  sorted.reserve(balls.size());
  for (std::size_t n : order) sorted.push_back(balls[n]);
  balls = std::move(sorted);
}

}  // namespace sfrcdem::specimen
