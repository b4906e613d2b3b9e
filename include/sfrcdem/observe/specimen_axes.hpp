#pragma once
// The frame of a specimen that the derived measurements are read in (docs/measurements.md §5):
// its load axis, the centre of its lateral section and its extent, taken once from the
// particles before the test, so "core", "edge", "along" and "across" mean the same instant
// after instant.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::observe {

struct SpecimenAxes {
  Vec3 centre = Vec3::Zero();  ///< middle of the specimen on its axis [m]
  Vec3 axis = Vec3::UnitZ();   ///< unit load axis
  double radius = 0.0;         ///< largest distance of a particle's surface from the axis [m]
  double half_length = 0.0;    ///< half the extent along the axis [m]

  /// Distance of x from the axis line [m].
  double radial_distance(const Vec3& x) const {
    const Vec3 d = x - centre;
    return (d - d.dot(axis) * axis).norm();
  }
  /// Signed distance of x from the middle section, along the axis [m].
  double axial_coordinate(const Vec3& x) const { return (x - centre).dot(axis); }
  /// Two unit vectors that span the section normal to the axis (right-handed with it).
  void section_basis(Vec3& e1, Vec3& e2) const {
    const Vec3 helper = std::abs(axis.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    e1 = (helper - helper.dot(axis) * axis).normalized();
    e2 = axis.cross(e1);
  }
};

/// The axes of the particles `p` loaded along `axis` (need not be unit).
inline SpecimenAxes specimen_axes(const core::ParticleStore& p, const Vec3& axis) {
  if (p.size() == 0) throw InputError("specimen axes: the specimen has no particles");
  if (!(axis.norm() > 0) || !axis.allFinite()) throw InputError("specimen axes: the load axis must be a finite non-zero vector");
  SpecimenAxes a;
  a.axis = axis.normalized();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  Vec3 lateral = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double s = p.position(i).dot(a.axis);
    lo = std::min(lo, s - p.radius[i]);
    hi = std::max(hi, s + p.radius[i]);
    lateral += p.position(i) - s * a.axis;
  }
  lateral /= static_cast<double>(p.size());
  a.centre = lateral + 0.5 * (lo + hi) * a.axis;
  a.half_length = 0.5 * (hi - lo);
  for (std::size_t i = 0; i < p.size(); ++i) a.radius = std::max(a.radius, a.radial_distance(p.position(i)) + p.radius[i]);
  return a;
}

}  // namespace sfrcdem::observe
