#pragma once
// Seeded random numbers for specimen generation, with streams that are the same on every
// platform.
//
// The engine is std::mt19937_64: the standard fixes its output sequence exactly
// ([rand.predef]: the 10000th value from a default-constructed engine is 9981545732273789042).
// The standard *distributions* are not fixed (libstdc++, libc++ and MSVC turn the same bits into
// different numbers), so we turn bits into numbers ourselves:
//   uniform01:      the top 53 bits of one draw, times 2⁻⁵³, so exactly representable in [0, 1);
//   uniform_index:  rejection sampling on the top bits ("bitmask with rejection"), no modulo bias;
//   uniform_rotation: Shoemake (1992), "Uniform random rotations", Graphics Gems III, pp. 124–132.
// So a seed gives the same *bits* everywhere. Whatever is built from them with +, −, ×, ÷ and
// sqrt (all correctly rounded by IEEE 754) is then bit-identical too; values that go through
// sin, cos, acos (uniform_rotation, aggregate azimuths) can differ in the last bit between C
// libraries, though not between runs on one platform.
//
// derive_seed() turns one user seed into independent sub-seeds (one per template, per fibre, ...)
// with the SplitMix64 finaliser (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number
// generators", OOPSLA), so that adding a template does not shift the streams of the others.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>

#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::specimen {

using Rng = std::mt19937_64;

/// SplitMix64 mixing function: a bijection of 64-bit words with good avalanche.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A sub-seed for stream number `stream` of the user seed `seed`.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  return splitmix64(splitmix64(seed) ^ splitmix64(stream + 0x632BE59BD9B4E019ull));
}

/// Uniform in [0, 1), a multiple of 2⁻⁵³.
inline double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Uniform in [a, b).
inline double uniform_real(Rng& rng, double a, double b) { return a + (b - a) * uniform01(rng); }

/// Uniform integer in [0, n), n ≥ 1, without modulo bias.
inline std::size_t uniform_index(Rng& rng, std::size_t n) {
  if (n <= 1) return 0;
  const std::uint64_t range = static_cast<std::uint64_t>(n - 1);
  std::uint64_t mask = range;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  mask |= mask >> 32;
  for (;;) {  // accepts with probability > 1/2 per draw
    const std::uint64_t x = rng() & mask;
    if (x <= range) return static_cast<std::size_t>(x);
  }
}

/// Uniform integer in [lo, hi] (inclusive), lo ≤ hi.
inline int uniform_int(Rng& rng, int lo, int hi) {
  return lo + static_cast<int>(uniform_index(rng, static_cast<std::size_t>(hi - lo) + 1));
}

/// A rotation drawn uniformly from SO(3) (Haar measure), Shoemake's subgroup algorithm.
inline Quat uniform_rotation(Rng& rng) {
  const double u1 = uniform01(rng), u2 = uniform01(rng), u3 = uniform01(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * std::numbers::pi * u2, t3 = 2.0 * std::numbers::pi * u3;
  // Eigen's constructor order is (w, x, y, z).
  return Quat(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3));
}

/// A direction drawn uniformly on the unit sphere (Archimedes: z uniform in [−1, 1]).
inline Vec3 uniform_unit_vector(Rng& rng) {
  const double z = 2.0 * uniform01(rng) - 1.0;
  const double phi = 2.0 * std::numbers::pi * uniform01(rng);
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

}  // namespace sfrcdem::specimen
