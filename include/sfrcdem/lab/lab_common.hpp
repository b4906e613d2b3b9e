#pragma once
// What the lab tests share: crack counts by group and mode, a least-squares line fit, the
// nominal section of a specimen's mould.
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <vector>

#include "sfrcdem/contact/bond_geometry.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/observe/crack_log.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"

namespace sfrcdem::lab {

/// Crack modes counted per group, in this order: tension, shear, softening_exhausted
/// (contact::BreakMode 1, 2, 3).
inline constexpr std::size_t kCrackModes = 3;

/// Cumulative cracks of the log as [group·kCrackModes + mode − 1].
inline std::vector<std::size_t> crack_counts(const observe::CrackLog& log) {
  const std::size_t groups = log.group_names().size();
  std::vector<std::size_t> n(groups * kCrackModes, 0);
  for (std::uint32_t g = 0; g < groups; ++g)
    for (std::size_t m = 0; m < kCrackModes; ++m)
      n[g * kCrackModes + m] = log.count(g, static_cast<contact::BreakMode>(m + 1));
  return n;
}

struct LineFit {
  double slope = std::numeric_limits<double>::quiet_NaN();
  double intercept = std::numeric_limits<double>::quiet_NaN();
  double r2 = std::numeric_limits<double>::quiet_NaN();  ///< coefficient of determination [-]
};

/// Ordinary least squares y ≈ slope·x + intercept (centred sums, so large offsets are harmless).
inline LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return f;
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < n; ++k) mx += x[k], my += y[k];
  mx /= n, my /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    sxx += (x[k] - mx) * (x[k] - mx), sxy += (x[k] - mx) * (y[k] - my), syy += (y[k] - my) * (y[k] - my);
  }
  if (!(sxx > 0)) return f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  f.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
  return f;
}

/// Nominal section of the mould across its axis z [m²]: π D²/4 or size_x·size_y.
inline double nominal_area(const specimen::DomainSpec& d) { return d.section_area(); }

}  // namespace sfrcdem::lab
