#pragma once
// The one header that includes xsimd. Particle loops step through the padded columns of
// core::ParticleStore in whole batches (the padding is a multiple of every batch width).
#include <algorithm>
#include <limits>
#include <vector>

#include <xsimd/xsimd.hpp>

#include "sfrcdem/core/particle_store.hpp"

namespace sfrcdem::detail {

using Batch = xsimd::batch<double>;
inline constexpr std::size_t kBatchSize = Batch::size;
static_assert(core::kSimdPadding % kBatchSize == 0, "padding must hold whole SIMD batches");

inline Batch load(const double* p) { return Batch::load_aligned(p); }
inline void store(double* p, const Batch& b) { b.store_aligned(p); }
inline Batch abs(const Batch& b) { return xsimd::abs(b); }
inline Batch sign(const Batch& b) { return xsimd::sign(b); }  // −1, 0 or +1
inline double reduce_add(const Batch& b) { return xsimd::hadd(b); }
inline Batch max(const Batch& a, const Batch& b) { return xsimd::max(a, b); }
inline double reduce_max(const Batch& b) {
  alignas(64) double lanes[kBatchSize];
  b.store_aligned(lanes);
  double m = lanes[0];
  for (std::size_t k = 1; k < kBatchSize; ++k) m = lanes[k] > m || lanes[k] != lanes[k] ? lanes[k] : m;
  return m;  // NaN propagates, so a NaN velocity forces a rebuild and its finiteness check
}
/// `value`, or NaN if `probe` is not finite (a non-finite state must reach the checks).
inline double with_nan_of(double value, double probe) {
  return probe - probe == 0.0 ? value : std::numeric_limits<double>::quiet_NaN();
}
/// with_nan_of over per-chunk partials: the largest value, NaN if the probes' sum (in chunk
/// order) is not finite.
inline double with_nan_of_chunks(const std::vector<double>& values, const std::vector<double>& probes) {
  double value = 0.0, probe = 0.0;
  for (std::size_t k = 0; k < values.size(); ++k) value = std::max(value, values[k]), probe += probes[k];
  return with_nan_of(value, probe);
}

}  // namespace sfrcdem::detail
