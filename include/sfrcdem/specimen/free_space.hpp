#pragma once
// Free space for aggregate placement (builder.hpp, step 1): a voxel field of the distance to the
// nearest placed aggregate (or fibre ball, when the fibres came first), so random positions that
// cannot fit are skipped before the exact separating-axis test.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/polyhedron.hpp"

namespace sfrcdem::specimen::builder_detail {

/// A voxel field of (a lower bound on) the distance to the nearest placed aggregate, so random
/// positions whose neighbourhood is certainly taken are skipped without a full test: a new
/// aggregate's centroid lies at least its inscribed radius from the surface of every other
/// aggregate (its inscribed ball is inside it), plus the gap. Distances are exact point–polyhedron
/// distances, evaluated only where the cheap plane bound cannot rule the voxel out.
class FreeSpace {
 public:
  FreeSpace(const Eigen::AlignedBox3d& box, double h) : origin_(box.min()), h_(h) {
    for (int k = 0; k < 3; ++k) dims_[k] = std::max(1L, static_cast<long>(std::ceil(box.sizes()[k] / h)));
    dist_.assign(static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]), std::numeric_limits<float>::max());
  }
  /// Records an aggregate (template polyhedron `unit` placed by `a`), exact up to distance `reach`.
  void add(const Polyhedron& unit, const AggregatePlacement& a, double bounding_radius, double reach) {
    const double big = bounding_radius + reach + h_;
    const Mat3 rt = a.orientation.toRotationMatrix().transpose();
    long lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::max(0L, static_cast<long>(std::floor((a.position[k] - big - origin_[k]) / h_)));
      hi[k] = std::min(dims_[k] - 1, static_cast<long>(std::floor((a.position[k] + big - origin_[k]) / h_)));
    }
    for (long z = lo[2]; z <= hi[2]; ++z)
      for (long y = lo[1]; y <= hi[1]; ++y)
        for (long x = lo[0]; x <= hi[0]; ++x) {
          float& d = dist_[static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x)];
          const Vec3 c = origin_ + h_ * Vec3(x + 0.5, y + 0.5, z + 0.5);
          const Vec3 local = rt * (c - a.position) / a.sieve_size;
          const double plane = a.sieve_size * unit.max_plane_distance(local);  // ≤ the true distance
          if (plane >= std::min<double>(d, reach)) continue;
          const double exact = plane <= 0 ? 0.0 : a.sieve_size * unit.signed_distance(local);
          d = std::min(d, static_cast<float>(exact));
        }
  }
  /// Records a ball (a fibre's) as taken space, exact up to distance `reach` from its surface.
  void add_ball(const Vec3& c, double r, double reach) {
    const double big = r + reach + h_;
    long lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::max(0L, static_cast<long>(std::floor((c[k] - big - origin_[k]) / h_)));
      hi[k] = std::min(dims_[k] - 1, static_cast<long>(std::floor((c[k] + big - origin_[k]) / h_)));
    }
    for (long z = lo[2]; z <= hi[2]; ++z)
      for (long y = lo[1]; y <= hi[1]; ++y)
        for (long x = lo[0]; x <= hi[0]; ++x) {
          float& d = dist_[static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x)];
          const Vec3 v = origin_ + h_ * Vec3(x + 0.5, y + 0.5, z + 0.5);
          d = std::min(d, static_cast<float>(std::max(0.0, (v - c).norm() - r)));  // r < 0 is allowed
        }
  }
  /// False if no point within the voxel of x can be `clearance` away from every aggregate.
  bool may_fit(const Vec3& x, double clearance) const {
    long v[3];
    for (int k = 0; k < 3; ++k) v[k] = std::clamp(static_cast<long>(std::floor((x[k] - origin_[k]) / h_)), 0L, dims_[k] - 1);
    const float d = dist_[static_cast<std::size_t>((v[2] * dims_[1] + v[1]) * dims_[0] + v[0])];
    return d >= clearance - 0.51 * h_ * std::sqrt(3.0);  // x is within h√3/2 of the voxel centre
  }

 private:
  Vec3 origin_;
  double h_;
  long dims_[3] = {1, 1, 1};
  std::vector<float> dist_;
};

}  // namespace sfrcdem::specimen::builder_detail
