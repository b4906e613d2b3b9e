#pragma once
// doctest::Approx(x).epsilon(e) accepts |a − x| < e·(1 + max(|a|, |x|)): with its default scale
// of 1 the tolerance is absolute for small values, so Approx(3e-7).epsilon(0.005) would accept
// almost anything. Our physical values are small in SI units, so every test compares with a
// purely relative tolerance: approx(x).epsilon(e) means |a − x| < e·max(|a|, |x|). For a value
// that should be zero, compare |a| with an explicit absolute bound instead.
#include <doctest/doctest.h>

#include <limits>

namespace sfrcdem::testing {
// The smallest normal scale instead of 0, so that an exact match (0 == 0) still passes.
inline doctest::Approx approx(double value) {
  return doctest::Approx(value).scale(std::numeric_limits<double>::min());
}
}  // namespace sfrcdem::testing
