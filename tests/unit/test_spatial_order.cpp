#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "sfrcdem/specimen/spatial_order.hpp"

using namespace sfrcdem;
using specimen::Sphere;

namespace {
double mean_step(const std::vector<Sphere>& balls) {
  double sum = 0.0;
  for (std::size_t n = 1; n < balls.size(); ++n) sum += (balls[n].center - balls[n - 1].center).norm();
  return sum / static_cast<double>(balls.size() - 1);
}
bool same_ball(const Sphere& a, const Sphere& b) { return a.center == b.center && a.radius == b.radius; }
}  // namespace

TEST_CASE("Morton keys interleave the cell indices bit by bit") {
  CHECK(specimen::morton_key(1, 0, 0) == 1u);
  CHECK(specimen::morton_key(0, 1, 0) == 2u);
  CHECK(specimen::morton_key(0, 0, 1) == 4u);
  CHECK(specimen::morton_key(3, 0, 0) == 9u);             // x bits at 0 and 3
  CHECK(specimen::morton_key(1023, 1023, 1023) == (1u << 30) - 1);
  // x 010, y 101, z 111: per bit from the top, z y x = 110 101 110
  CHECK(specimen::morton_key(2, 5, 7) == 0b110101110u);
}

TEST_CASE("ordering by cell is a stable permutation along the curve, and brings neighbours close") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.02);
  std::uniform_real_distribution<double> r(0.3e-3, 0.7e-3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Sphere> balls(500 + 100 * static_cast<std::size_t>(trial));
    for (Sphere& s : balls) s = {Vec3(u(rng), u(rng), 2.0 * u(rng)), r(rng)};
    balls[7] = balls[3];  // a duplicate: stability decides its place
    const std::vector<Sphere> before = balls;
    const double cell = 1.4e-3;
    specimen::order_by_cell(balls, cell);
    REQUIRE(balls.size() == before.size());
    // A permutation: every ball of the input once.
    std::vector<bool> used(before.size(), false);
    for (const Sphere& s : balls) {
      bool found = false;
      for (std::size_t k = 0; k < before.size() && !found; ++k)
        if (!used[k] && same_ball(before[k], s)) used[k] = found = true;
      CHECK(found);
    }
    // Keys along the output never decrease (the lower corner is the input's, cell as given).
    Vec3 lo = before[0].center;
    for (const Sphere& s : before) lo = lo.cwiseMin(s.center);
    auto key = [&](const Sphere& s) {
      const Vec3 c = (s.center - lo) / cell;
      return specimen::morton_key(static_cast<std::uint32_t>(c.x()), static_cast<std::uint32_t>(c.y()),
                                  static_cast<std::uint32_t>(c.z()));
    };
    for (std::size_t n = 1; n < balls.size(); ++n) CHECK(key(balls[n - 1]) <= key(balls[n]));
    // Consecutive balls lie a few cells apart; in the random input they are ~half the box apart.
    CHECK(mean_step(balls) < 0.25 * mean_step(before));
  }
}

TEST_CASE("ordering by cell refuses a non-finite centre and a non-positive cell") {
  std::vector<Sphere> balls{{Vec3(0, 0, 0), 1e-3}, {Vec3(std::nan(""), 0, 0), 1e-3}};
  CHECK_THROWS_WITH_AS(specimen::order_by_cell(balls, 1e-3), "spatial order: ball 1 has a non-finite centre",
                       SimulationError);
  std::vector<Sphere> ok{{Vec3(0, 0, 0), 1e-3}, {Vec3(1e-3, 0, 0), 1e-3}};
  CHECK_THROWS_AS(specimen::order_by_cell(ok, 0.0), InputError);
}
