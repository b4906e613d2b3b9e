#pragma once
// The circumferential gauge of the compression test (lab/uniaxial_compression.hpp, "lateral
// strain" in its header comment): the outermost particles at mid-height and the least-squares
// lateral strain of their displacements.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"

namespace sfrcdem::lab {

namespace uniaxial_detail {

/// The particles of the lateral gauge and what ε_l needs from their initial positions.
struct LateralGauge {
  bool cylinder = true;
  double cx = 0.0, cy = 0.0;  ///< axis (cylinder) or section centre (box) [m]
  std::vector<std::uint32_t> radial;      ///< cylinder: the shell
  std::vector<std::uint32_t> x_shell, y_shell;  ///< box: the x-face and y-face shells
  std::vector<double> r0, x0, y0;         ///< initial ρ (cylinder) or x, y of every particle [m]

  void build(const core::ParticleStore& p, const specimen::DomainSpec& d, double shell, double z_lo, double z_hi) {
    cylinder = d.shape == specimen::DomainShape::cylinder;
    cx = cylinder ? 0.0 : 0.5 * d.size.x();
    cy = cylinder ? 0.0 : 0.5 * d.size.y();
    const std::size_t n = p.size();
    r0.assign(n, 0.0), x0.assign(n, 0.0), y0.assign(n, 0.0);
    double rho_max = 0, x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
    for (std::size_t i = 0; i < n; ++i) {
      x0[i] = p.x[i], y0[i] = p.y[i];
      r0[i] = std::hypot(p.x[i] - cx, p.y[i] - cy);
      rho_max = std::max(rho_max, r0[i] + p.radius[i]);
      x_min = std::min(x_min, p.x[i] - p.radius[i]), x_max = std::max(x_max, p.x[i] + p.radius[i]);
      y_min = std::min(y_min, p.y[i] - p.radius[i]), y_max = std::max(y_max, p.y[i] + p.radius[i]);
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      if (p.z[i] < z_lo || p.z[i] > z_hi) continue;
      if (cylinder) {
        if (r0[i] + p.radius[i] >= rho_max - shell && r0[i] > 0) radial.push_back(i);
      } else {
        if (p.x[i] - p.radius[i] <= x_min + shell || p.x[i] + p.radius[i] >= x_max - shell) x_shell.push_back(i);
        if (p.y[i] - p.radius[i] <= y_min + shell || p.y[i] + p.radius[i] >= y_max - shell) y_shell.push_back(i);
      }
    }
  }
  std::size_t size() const { return cylinder ? radial.size() : x_shell.size() + y_shell.size(); }

  double strain(const core::ParticleStore& p) const {
    if (cylinder) {
      double num = 0, den = 0;
      for (std::uint32_t i : radial) {
        const double rho = std::hypot(p.x[i] - cx, p.y[i] - cy);
        num += r0[i] * (rho - r0[i]), den += r0[i] * r0[i];
      }
      return den > 0 ? num / den : 0.0;
    }
    double nx = 0, dx = 0, ny = 0, dy = 0;
    for (std::uint32_t i : x_shell) {
      const double a = x0[i] - cx;
      nx += a * (p.x[i] - x0[i]), dx += a * a;
    }
    for (std::uint32_t i : y_shell) {
      const double a = y0[i] - cy;
      ny += a * (p.y[i] - y0[i]), dy += a * a;
    }
    return 0.5 * ((dx > 0 ? nx / dx : 0.0) + (dy > 0 ? ny / dy : 0.0));
  }
};

}  // namespace uniaxial_detail

}  // namespace sfrcdem::lab
