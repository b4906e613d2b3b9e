#pragma once
// A uniform grid of spheres: the builder's broad phase (aggregate, pebble and fibre grids during
// placement; the static packer's neighbour lists). Each sphere is binned into every cell its box
// covers, so two spheres of any sizes that intersect share a cell.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::specimen::builder_detail {

/// Ids of spheres binned into the cells their bounding boxes cover; a query visits every id in
/// the cells that the query box covers, once. So any two spheres that intersect share a cell,
/// whatever their sizes. Insertion order is kept per cell, so visits are deterministic.
class SphereGrid {
 public:
  SphereGrid() = default;
  SphereGrid(const Eigen::AlignedBox3d& box, double cell) { reset(box, cell); }

  void reset(const Eigen::AlignedBox3d& box, double cell) {
    require_positive("sphere grid cell", cell);
    origin_ = box.min();
    h_ = cell;
    for (int k = 0; k < 3; ++k) dims_[k] = std::max(1L, static_cast<long>(std::ceil(box.sizes()[k] / cell)));
    // Bound the grid: a huge box with a tiny cell would exhaust memory; coarser cells only cost time.
    while (static_cast<double>(dims_[0]) * dims_[1] * dims_[2] > 4e6) {
      h_ *= 1.26;
      for (int k = 0; k < 3; ++k) dims_[k] = std::max(1L, static_cast<long>(std::ceil(box.sizes()[k] / h_)));
    }
    cells_.assign(static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]), {});
    stamp_.clear();
    epoch_ = 0;
  }
  void clear() {
    for (auto& c : cells_) c.clear();
  }

  void insert(std::uint32_t id, const Vec3& c, double r) {
    if (id >= stamp_.size()) stamp_.resize(static_cast<std::size_t>(id) + 1, 0);
    long lo[3], hi[3];
    range(c, r, lo, hi);
    for (long z = lo[2]; z <= hi[2]; ++z)
      for (long y = lo[1]; y <= hi[1]; ++y)
        for (long x = lo[0]; x <= hi[0]; ++x) cells_[index(x, y, z)].push_back(id);
  }

  /// Calls pred(id) for each id near the box of (c, reach) until it returns true; returns
  /// whether it did.
  template <class Pred>
  bool any(const Vec3& c, double reach, Pred&& pred) const {
    if (++epoch_ == 0) {  // wrapped: clear the stamps once every 2³² queries
      std::fill(stamp_.begin(), stamp_.end(), 0);
      epoch_ = 1;
    }
    long lo[3], hi[3];
    range(c, reach, lo, hi);
    for (long z = lo[2]; z <= hi[2]; ++z)
      for (long y = lo[1]; y <= hi[1]; ++y)
        for (long x = lo[0]; x <= hi[0]; ++x)
          for (std::uint32_t id : cells_[index(x, y, z)]) {
            if (stamp_[id] == epoch_) continue;
            stamp_[id] = epoch_;
            if (pred(id)) return true;
          }
    return false;
  }
  template <class F>
  void each(const Vec3& c, double reach, F&& f) const {
    any(c, reach, [&](std::uint32_t id) {
      f(id);
      return false;
    });
  }

 private:
  void range(const Vec3& c, double r, long lo[3], long hi[3]) const {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::clamp(static_cast<long>(std::floor((c[k] - r - origin_[k]) / h_)), 0L, dims_[k] - 1);
      hi[k] = std::clamp(static_cast<long>(std::floor((c[k] + r - origin_[k]) / h_)), 0L, dims_[k] - 1);
    }
  }
  std::size_t index(long x, long y, long z) const { return static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x); }

  Vec3 origin_ = Vec3::Zero();
  double h_ = 1.0;
  long dims_[3] = {1, 1, 1};
  std::vector<std::vector<std::uint32_t>> cells_;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t epoch_ = 0;
};

}  // namespace sfrcdem::specimen::builder_detail
