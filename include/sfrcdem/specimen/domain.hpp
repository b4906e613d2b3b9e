#pragma once
// The builder's mould (builder.hpp): the cylinder or box of the spec, asked what placement and
// relaxation need of its walls: does a ball fit, how deep it reaches through them, the push that
// takes it out, and a uniform random point inside.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/specimen/random.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"

namespace sfrcdem::specimen::builder_detail {

class Domain {
 public:
  explicit Domain(const DomainSpec& s) : spec_(s) {}
  bool is_cylinder() const { return spec_.shape == DomainShape::cylinder; }
  double radius() const { return 0.5 * spec_.diameter; }
  double height() const { return spec_.height; }
  const Vec3& size() const { return spec_.size; }
  double volume() const { return spec_.volume(); }
  Eigen::AlignedBox3d box() const {
    if (is_cylinder()) return {Vec3(-radius(), -radius(), 0.0), Vec3(radius(), radius(), height())};
    return {Vec3::Zero(), spec_.size};
  }

  /// How deep the ball (c, r) reaches through the walls [m]; ≤ 0 inside.
  double wall_overlap(const Vec3& c, double r) const {
    double ov = -std::numeric_limits<double>::infinity();
    if (is_cylinder()) {
      ov = std::max({std::sqrt(c.x() * c.x() + c.y() * c.y()) + r - radius(), r - c.z(), c.z() + r - height()});
    } else {
      for (int k = 0; k < 3; ++k) ov = std::max({ov, r - c[k], c[k] + r - spec_.size[k]});
    }
    return ov;
  }
  bool contains(const Vec3& c, double r) const { return wall_overlap(c, r) <= 0.0; }
  bool contains_point(const Vec3& c) const { return wall_overlap(c, 0.0) <= 0.0; }

  /// The displacement that takes the ball (c, r) out of every wall it crosses.
  Vec3 wall_push(const Vec3& c, double r) const {
    Vec3 d = Vec3::Zero();
    if (is_cylinder()) {
      const double rho = std::sqrt(c.x() * c.x() + c.y() * c.y());
      const double ov = rho + r - radius();
      if (ov > 0 && rho > 0) d -= ov * Vec3(c.x() / rho, c.y() / rho, 0.0);
      if (r - c.z() > 0) d.z() += r - c.z();
      if (c.z() + r - height() > 0) d.z() -= c.z() + r - height();
    } else {
      for (int k = 0; k < 3; ++k) {
        if (r - c[k] > 0) d[k] += r - c[k];
        if (c[k] + r - spec_.size[k] > 0) d[k] -= c[k] + r - spec_.size[k];
      }
    }
    return d;
  }

  /// A point uniform in the mould shrunk by `margin` on every wall (margin < half the smallest
  /// dimension). Cylinder: (x, y) by rejection in the square, z uniform.
  Vec3 sample(Rng& rng, double margin) const {
    if (is_cylinder()) {
      const double r = radius() - margin;
      for (;;) {
        const double x = uniform_real(rng, -r, r), y = uniform_real(rng, -r, r);
        if (x * x + y * y <= r * r) return {x, y, uniform_real(rng, margin, height() - margin)};
      }
    }
    return {uniform_real(rng, margin, spec_.size.x() - margin), uniform_real(rng, margin, spec_.size.y() - margin),
            uniform_real(rng, margin, spec_.size.z() - margin)};
  }

 private:
  DomainSpec spec_;
};

}  // namespace sfrcdem::specimen::builder_detail
