#pragma once
// Carrying a stored in-plane vector (shear force, bond shear force, bending moment) from the
// old contact plane into the new one (docs/model.md §1.4). We use the exact rotation that maps
// n_old onto n_new followed by the rigid twist about n_new, so magnitudes are kept exactly
// (objectivity) and the result lies in the new plane to round-off.
#include <cmath>

#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::contact {

/// The rotation of one contact over one step: the smallest rotation taking unit `n_old` to unit
/// `n_new`, then `twist_angle` about `n_new`, then removal of any residual normal part
/// (round-off). Built once per contact and step and applied to each of its stored vectors (the
/// linear part's shear force, a bond's shear force and bending moment): the axis, the tilt's
/// sine and cosine and the twist's are computed once instead of once per vector, with the same
/// arithmetic, so the result is bit for bit that of building it for each vector.
class FrameRotation {
 public:
  FrameRotation(const Vec3& n_old, const Vec3& n_new, double twist_angle) : n_(n_new) {
    // Rodrigues with the unnormalised axis a = n_old × n_new (|a| = sinθ): k·sinθ = a and
    // k(1 − cosθ) = a·sinθ/(1 + cosθ), so no square root or division waits on the normals
    // (they sit on every contact's dependency chain). Tilts beyond 90° (never a step's) take
    // the unit axis.
    a_ = n_old.cross(n_new);
    c_ = n_old.dot(n_new);  // cos of the tilt
    tilt_ = a_.x() != 0.0 || a_.y() != 0.0 || a_.z() != 0.0;
    if (tilt_) {
      if (c_ > 0.0) {
        w_ = 1.0 / (1.0 + c_);
      } else {
        const double s = a_.norm();
        w_ = (1.0 - c_) / (s * s);
      }
    }
    twist_ = twist_angle != 0.0;
    if (twist_) {
      // Per-step twists are tiny (~1e-4 rad): the series is exact to round-off below 1e-3 rad
      // (next terms φ⁴/24, φ⁵/120) and saves a sin/cos per contact.
      const double t2 = twist_angle * twist_angle;
      const bool small = std::abs(twist_angle) < 1e-3;
      ct_ = small ? 1.0 - 0.5 * t2 : std::cos(twist_angle);
      st_ = small ? twist_angle * (1.0 - t2 / 6.0) : std::sin(twist_angle);
    }
  }
  /// `v` carried into the new plane.
  [[gnu::always_inline]] Vec3 apply(const Vec3& v) const {
    Vec3 r = v;
    // Rodrigues: r cosθ + (k × r) sinθ + k (k·r)(1 − cosθ) = r cosθ + a × r + a (a·r) w
    if (tilt_) r = r * c_ + a_.cross(r) + a_ * (a_.dot(r) * w_);
    if (twist_) r = r * ct_ + n_.cross(r) * st_ + n_ * (n_.dot(r) * (1.0 - ct_));
    return r - n_ * n_.dot(r);
  }

 private:
  Vec3 n_, a_ = Vec3::Zero();
  double c_ = 1.0, w_ = 0.0, ct_ = 1.0, st_ = 0.0;  ///< w = (1 − cosθ)/sin²θ
  bool tilt_ = false, twist_ = false;
};

/// Rotates `v` by the smallest rotation taking unit `n_old` to unit `n_new`, then by
/// `twist_angle` about `n_new`, then removes any residual normal part (round-off).
inline Vec3 rotate_into_plane(const Vec3& v, const Vec3& n_old, const Vec3& n_new, double twist_angle) {
  return FrameRotation(n_old, n_new, twist_angle).apply(v);
}

/// Same for a vector with a normal part (bond moments): the twist part follows the normal,
/// the in-plane part is rotated like a shear vector.
inline Vec3 rotate_with_frame(const Vec3& v, const Vec3& n_old, const Vec3& n_new, double twist_angle) {
  const double along = v.dot(n_old);
  return rotate_into_plane(v - along * n_old, n_old, n_new, twist_angle) + along * n_new;
}

}  // namespace sfrcdem::contact
