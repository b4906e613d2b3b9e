// The Verlet list and the engine's contact detection against an O(N²) search, over many
// seeded random polydisperse configurations and through many steps of motion (skin logic).
#include <doctest/doctest.h>

#include <random>
#include <set>
#include <utility>

#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

namespace {

core::ParticleStore random_cloud(std::mt19937_64& rng, std::size_t n, double box, double r_min, double r_max,
                                 double speed) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  core::ParticleStore store;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = r_min + (r_max - r_min) * u(rng);
    const Vec3 x(box * u(rng), box * u(rng), box * u(rng));
    const Vec3 v(speed * (2 * u(rng) - 1), speed * (2 * u(rng) - 1), speed * (2 * u(rng) - 1));
    store.add_ball(ball(x, r, 2500, v));
  }
  return store;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const core::ParticleStore& p, double extra) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.radius[i] + p.radius[j] + extra;
      if ((p.position(j) - p.position(i)).squaredNorm() < reach * reach) pairs.insert({i, j});
    }
  return pairs;
}

}  // namespace

TEST_CASE("Verlet list equals the brute-force pair set (500 random polydisperse clouds)") {
  std::mt19937_64 rng(20261214);
  std::uniform_int_distribution<int> count(2, 400);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    CAPTURE(trial);
    const double r_min = 1e-4 * (1 + 9 * u(rng)), ratio = 1 + 3 * u(rng);
    const std::size_t n = static_cast<std::size_t>(count(rng));
    const double box = std::cbrt(static_cast<double>(n)) * r_min * ratio * (2 + 6 * u(rng));
    const core::ParticleStore p = random_cloud(rng, n, box, r_min, r_min * ratio, 0.0);
    neighbor::VerletList list(0.3 * r_min * u(rng));
    list.build(p);
    std::set<std::pair<std::uint32_t, std::uint32_t>> found;
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t k = list.offsets()[i]; k < list.offsets()[i + 1]; ++k) {
        found.insert({i, list.neighbors()[k]});
        CHECK(list.find(i, list.neighbors()[k]) == k);
      }
    CHECK(found.size() == list.pair_count());  // no duplicates
    CHECK(found == brute_force_pairs(p, list.skin()));
  }
}

TEST_CASE("Verlet list with a few large particles: cells for the small ones, the brute-force pairs on any thread count") {
  // A matrix of small balls with 0.5–5 % of balls 3–10× larger (an SFRC specimen's aggregate
  // pebbles among matrix balls), ties in the radii, an exclusion rule, and enough particles for
  // several chunks, so the large ones' pairs cross chunk and row boundaries.
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto excluded = [](std::size_t i, std::size_t j) { return (i + 3 * j) % 11 == 0; };
  std::size_t large_pairs = 0;
  for (int trial = 0; trial < 40; ++trial) {
    CAPTURE(trial);
    const std::size_t n = 2 + static_cast<std::size_t>(3000 * u(rng) * u(rng));
    const double r = 1e-4, big = r * (3 + 7 * u(rng)), large_share = 0.005 + 0.045 * u(rng);
    const double box = std::cbrt(static_cast<double>(n)) * r * (2.2 + 2 * u(rng));
    core::ParticleStore p;
    for (std::size_t i = 0; i < n; ++i) {
      const bool large = u(rng) < large_share;
      const double radius = large ? big * (0.6 + 0.4 * u(rng)) : (u(rng) < 0.3 ? r : r * (0.7 + 0.3 * u(rng)));
      p.add_ball(ball(Vec3(box * u(rng), box * u(rng), box * u(rng)), radius, 2500, Vec3::Zero()));
    }
    const double skin = 0.2 * r * u(rng);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> expected;
    for (const auto& pair : brute_force_pairs(p, skin))
      if (!excluded(pair.first, pair.second)) expected.push_back(pair);
    double r_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) r_max = std::max(r_max, p.radius[i]);
    std::vector<std::uint32_t> reference;
    for (int threads : {1, 2, 4}) {
      CAPTURE(threads);
      neighbor::VerletList list(skin);
      list.build(p, excluded, threads);
      std::vector<std::pair<std::uint32_t, std::uint32_t>> found;
      for (std::uint32_t i = 0; i < p.size(); ++i)
        for (std::uint32_t k = list.offsets()[i]; k < list.offsets()[i + 1]; ++k) found.push_back({i, list.neighbors()[k]});
      CHECK(found == expected);  // the same pairs in the same order (rows ascending), no duplicate
      if (threads == 1) reference = list.neighbors();
      else CHECK(list.neighbors() == reference);
      // With the large ones a small fraction the cells are sized for the small ones.
      if (n > 400) CHECK(list.cell_edge() < 2 * r_max + skin);
    }
    for (const auto& [i, j] : expected) large_pairs += p.radius[i] > 2 * r || p.radius[j] > 2 * r;
  }
  CHECK(large_pairs > 1000);  // the large particles' search really ran
}

TEST_CASE("every touching pair is a contact at every step of a moving cloud (skin logic)") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  contact::LinearParams lp;
  lp.normal_stiffness = 50.0;  // soft, so balls pass through each other and pairs churn
  lp.shear_stiffness = 20.0;
  lp.friction = 0.3;
  std::size_t checked_pairs = 0;
  for (int trial = 0; trial < 40; ++trial) {
    CAPTURE(trial);
    const double r_min = 1e-3, ratio = 1 + 2 * u(rng);
    const std::size_t n = 20 + static_cast<std::size_t>(120 * u(rng));
    const double box = std::cbrt(static_cast<double>(n)) * 4e-3;
    Simulation<LinearOnly, integrator::VelocityVerlet> sim(random_cloud(rng, n, box, r_min, r_min * ratio, 0.5),
                                                           linear_table(lp), {});
    sim.options().skin = 0.2e-3;
    sim.options().guards.max_overlap_fraction = 0;  // the balls are meant to pass through each other
    const double dt = 2e-5;  // each ball moves ≤ 0.87e-5 m per step: many steps between rebuilds
    for (int s = 0; s < 150; ++s) {
      sim.step(dt);
      const auto touching = brute_force_pairs(sim.particles(), 0.0);
      const auto& cl = sim.contacts<contact::Linear>();
      std::set<std::pair<std::uint32_t, std::uint32_t>> contacts;
      for (std::size_t c = 0; c < cl.size(); ++c) contacts.insert({cl.i[c], cl.j[c]});
      CHECK(contacts == touching);
      checked_pairs += touching.size();
    }
    CHECK(sim.neighbors().builds() < 150);  // the skin saved rebuilds
    CHECK(sim.neighbors().builds() > 1);    // and motion forced some
  }
  CHECK(checked_pairs > 1000);
}

TEST_CASE("a non-finite radius stops the Verlet list with a message, not a list built around it") {
  core::ParticleStore p;
  p.add_ball(ball(Vec3(0, 0, 0), 1e-3, 2500, Vec3::Zero()));
  p.add_ball(ball(Vec3(3e-3, 0, 0), 1e-3, 2500, Vec3::Zero()));
  p.radius[1] = std::numeric_limits<double>::quiet_NaN();
  neighbor::VerletList list(1e-4);
  CHECK_THROWS_WITH_AS(list.build(p), doctest::Contains("a radius or the skin is not finite"), SimulationError);
}
