// Deterministic parallel loops (core/parallel.hpp) and the threaded integrator passes: every
// chunk runs once, the error a serial loop meets first is the one reported, and the particle
// passes give the same bits on any thread count.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/integrator/central_difference.hpp"
#include "sfrcdem/integrator/velocity_verlet.hpp"
#include "sfrcdem/simulation.hpp"
#include "support/scenes.hpp"

using namespace sfrcdem;
using sfrcdem::testing::ball;

namespace {

/// Free balls with random velocities, spins and forces; a few fixed ones.
core::ParticleStore random_store(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  core::ParticleStore p;
  for (std::size_t i = 0; i < n; ++i) {
    p.add_ball(ball(Vec3(u(rng), u(rng), u(rng)), 1e-3 * (1.5 + u(rng)), 2500, Vec3(u(rng), u(rng), u(rng))));
    p.wx[i] = 100 * u(rng), p.wy[i] = 100 * u(rng), p.wz[i] = 100 * u(rng);
    if (i % 97 == 0) p.fixed[i] = core::kFixed;
  }
  return p;
}
void random_forces(core::ParticleStore& p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.fx[i] = 1e-2 * u(rng), p.fy[i] = 1e-2 * u(rng), p.fz[i] = 1e-2 * u(rng);
    p.tx[i] = 1e-5 * u(rng), p.ty[i] = 1e-5 * u(rng), p.tz[i] = 1e-5 * u(rng);
  }
}
bool same_bits(const core::Column& a, const core::Column& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
bool same_motion(const core::ParticleStore& a, const core::ParticleStore& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z) && same_bits(a.vx, b.vx) &&
         same_bits(a.vy, b.vy) && same_bits(a.vz, b.vz) && same_bits(a.wx, b.wx) && same_bits(a.wy, b.wy) &&
         same_bits(a.wz, b.wz);
}

/// Ten steps of an integrator with forces drawn per step; returns the store and the integrator.
template <class Integ>
std::pair<core::ParticleStore, Integ> integrate(Integ integ, int threads) {
  core::ParticleStore p = random_store(5 * core::kChunkSize + 37, 11);
  integ.set_threads(threads);
  random_forces(p, 100);
  integ.start(p, 1e-6);
  for (int s = 0; s < 10; ++s) {
    integ.pre_force(p, 1e-6);
    random_forces(p, 200 + s);
    integ.post_force(p, 1e-6);
  }
  return {std::move(p), integ};
}

}  // namespace

TEST_CASE("for_each_chunk runs every chunk once and reports the first chunk's error") {
  REQUIRE(core::threads_available());
  for (int threads : {1, 2, 4}) {
    CAPTURE(threads);
    std::vector<std::atomic<int>> runs(37);
    core::for_each_chunk(runs.size(), threads, [&](std::size_t k) { ++runs[k]; });
    bool once = true;
    for (const auto& r : runs) once = once && r.load() == 1;
    CHECK(once);
    // Chunks 7 and 3 throw: chunk 3's error is the one a serial loop would meet first.
    CHECK_THROWS_WITH_AS(core::for_each_chunk(runs.size(), threads,
                                              [&](std::size_t k) {
                                                if (k == 7 || k == 3) throw std::runtime_error("chunk " + std::to_string(k));
                                              }),
                         "chunk 3", std::runtime_error);
  }
  CHECK(core::chunk_count(0) == 0);
  CHECK(core::chunk_count(core::kChunkSize) == 1);
  CHECK(core::chunk_count(core::kChunkSize + 1) == 2);
}

TEST_CASE("the default thread count reaches new simulations and refuses a count below 1") {
  CHECK_THROWS_AS(core::set_default_threads(0), std::invalid_argument);
  core::set_default_threads(3);
  CHECK(SimulationOptions{}.threads == 3);
  core::set_default_threads(1);
  CHECK(SimulationOptions{}.threads == 1);
}

TEST_CASE("the integrators' particle passes give the same bits on 1, 2 and 3 threads") {
  const auto [vv1, vi1] = integrate(integrator::VelocityVerlet{}, 1);
  const auto [cd1, ci1] = integrate(integrator::CentralDifference{0.3}, 1);
  CHECK(ci1.dissipated_energy() > 0);  // the damping sum is a real reduction over the chunks
  for (int threads : {2, 3}) {
    CAPTURE(threads);
    const auto [vv, vi] = integrate(integrator::VelocityVerlet{}, threads);
    CHECK(same_motion(vv, vv1));
    CHECK(vi.max_speed_squared() == vi1.max_speed_squared());
    CHECK(vi.constraint_work() == vi1.constraint_work());
    const auto [cd, ci] = integrate(integrator::CentralDifference{0.3}, threads);
    CHECK(same_motion(cd, cd1));
    CHECK(ci.max_speed_squared() == ci1.max_speed_squared());
    CHECK(ci.dissipated_energy() == ci1.dissipated_energy());
  }
}

TEST_CASE("a NaN velocity in any chunk reaches max_speed_squared on every thread count") {
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    core::ParticleStore p = random_store(4 * core::kChunkSize, 12);
    p.vy[3 * core::kChunkSize + 5] = std::numeric_limits<double>::quiet_NaN();
    integrator::VelocityVerlet v;
    v.set_threads(threads);
    v.pre_force(p, 1e-6);
    CHECK(std::isnan(v.max_speed_squared()));
    integrator::CentralDifference c;
    c.set_threads(threads);
    c.pre_force(p, 1e-6);
    CHECK(std::isnan(c.max_speed_squared()));
  }
}
