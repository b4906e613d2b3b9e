#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <set>
#include <vector>

#include "sfrcdem/specimen/random.hpp"

using namespace sfrcdem;
using namespace sfrcdem::specimen;

TEST_CASE("random: the engine stream is the standard's") {
  Rng rng;  // default seed 5489
  rng.discard(9999);
  CHECK(rng() == 9981545732273789042ull);  // [rand.predef]
}

TEST_CASE("random: uniform01 lies in the half-open unit interval on a 2^-53 grid, reproducible") {
  Rng a(99), b(99);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = uniform01(a);
    CHECK((u >= 0.0 && u < 1.0));
    CHECK(std::ldexp(u, 53) == std::floor(std::ldexp(u, 53)));
    CHECK(u == uniform01(b));
    sum += u;
  }
  CHECK(sum / 100000 == sfrcdem::testing::approx(0.5).epsilon(0.01));
}

TEST_CASE("random: uniform_index has no bias (chi-square)") {
  Rng rng(1);
  for (std::size_t n : {3u, 7u, 10u}) {
    std::vector<int> count(n, 0);
    const int m = 70000;
    for (int i = 0; i < m; ++i) ++count[uniform_index(rng, n)];
    double chi2 = 0;
    for (int c : count) chi2 += std::pow(c - m / static_cast<double>(n), 2) / (m / static_cast<double>(n));
    CHECK(chi2 < 30.0);  // far above the 99.9 % point for ≤ 9 degrees of freedom (27.9)
  }
  CHECK(uniform_index(rng, 1) == 0);
  for (int i = 0; i < 1000; ++i) {
    const int k = uniform_int(rng, -2, 2);
    CHECK((k >= -2 && k <= 2));
  }
}

TEST_CASE("random: rotations are unit and uniform, directions uniform") {
  Rng rng(8);
  Mat3 mean = Mat3::Zero();
  Vec3 dir = Vec3::Zero();
  const int m = 50000;
  for (int i = 0; i < m; ++i) {
    const Quat q = uniform_rotation(rng);
    CHECK(q.norm() == sfrcdem::testing::approx(1.0).epsilon(1e-14));
    mean += q.toRotationMatrix();
    dir += uniform_unit_vector(rng);
  }
  // Haar measure: every entry of R averages to 0 (σ ≈ 1/√(3m)).
  CHECK((mean / m).cwiseAbs().maxCoeff() < 5.0 / std::sqrt(3.0 * m));
  CHECK((dir / m).norm() < 5.0 / std::sqrt(3.0 * m) * std::sqrt(3.0));
}

TEST_CASE("random: derived seeds are distinct and stable") {
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 10; ++s)
    for (std::uint64_t k = 0; k < 100; ++k) seen.insert(derive_seed(s, k));
  CHECK(seen.size() == 1000);
  CHECK(derive_seed(1, 2) == derive_seed(1, 2));
  CHECK(derive_seed(1, 2) != derive_seed(2, 1));
}
