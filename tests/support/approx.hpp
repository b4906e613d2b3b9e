#pragma once
// doctest::Approx(x).epsilon(e) accepts |a − x| < e·(1 + max(|a|, |x|)): with its default scale
// of 1 the tolerance is absolute for small values, so Approx(3e-7).epsilon(0.005) would accept
// almost anything. Our physical values are small in SI units, so every test compares with a
// purely relative tolerance: approx(x).epsilon(e) means |a − x| < e·max(|a|, |x|). For a value
// that should be zero, compare |a| with an explicit absolute bound instead.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

namespace sfrcdem::testing {
// The smallest normal scale instead of 0, so that an exact match (0 == 0) still passes.
inline doctest::Approx approx(double value) {
  return doctest::Approx(value).scale(std::numeric_limits<double>::min());
}
/// approx(expected) within a relative `tolerance` (default: the rounding of a few operations).
inline doctest::Approx rel(double expected, double tolerance = 1e-12) { return approx(expected).epsilon(tolerance); }
/// |a/b − 1|: for a bound checked and printed as a number, CHECK(relative_error(a, b) <= 1e-3).
inline double relative_error(double a, double b) { return std::abs(a / b - 1.0); }
}  // namespace sfrcdem::testing
