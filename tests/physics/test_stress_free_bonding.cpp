// Stress-free bonding (contact::BondInstall::stress_free): a packing whose contacts overlap is
// bonded without carrying the overlap forces into the bonded specimen. The same packing
// bonded the PFC way (bond_only) keeps k_n·δ in every linear part, and moves.
#include <doctest/doctest.h>

#include <numbers>
#include <random>

#include "support/approx.hpp"
#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using contact::BondInstall;
using contact::LinearParallelBond;
using Laws = ContactLaws<contact::Linear, LinearParallelBond>;
using Sim = Simulation<Laws, integrator::VelocityVerlet>;

namespace {

constexpr double kR = 1e-3;  // mean radius [m]

/// A mortar-like parallel bond (linear part E* 10 GPa, κ 1.5; bond Ē* 24 GPa, σc 5 MPa, c 10 MPa):
/// weak enough that the overlap forces of the packing below (~10³ N) break it at once.
contact::LinearParallelBondParams mortar_bond() {
  contact::LinearParallelBondParams p;
  p.effective_modulus = 10e9;
  p.stiffness_ratio = 1.5;
  p.friction = 0.5;
  p.bond_effective_modulus = 24e9;
  p.bond_stiffness_ratio = 1.5;
  p.bond_tensile_strength = 5e6;
  p.bond_cohesion = 10e6;
  p.bond_friction_angle = 30.0;
  return p;
}

core::GroupTable<contact::Linear, LinearParallelBond> table(const contact::LinearParallelBondParams& bond = mortar_bond()) {
  core::GroupTable<contact::Linear, LinearParallelBond> t({"matrix"});
  contact::LinearParams lin;
  lin.effective_modulus = 10e9;
  lin.stiffness_ratio = 1.5;
  lin.friction = 0.5;
  t.set_unbonded<contact::Linear>(0, 0, lin);
  t.set_bonded<LinearParallelBond>(0, 0, bond);
  return t;
}

/// A jittered 6×6×6 cubic lattice of balls of radius 0.98–1.05 mm at spacing 1.9 mm: every
/// lattice neighbour overlaps by 3–10 % of the radius, as a packing squeezed in its mould.
Sim overlapping_packing(std::uint64_t seed, BondInstall how) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> radius(0.98 * kR, 1.05 * kR), jitter(-0.01 * kR, 0.01 * kR);
  core::ParticleStore store;
  const double a = 1.9 * kR;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k) store.add_ball(ball(Vec3(i * a + jitter(rng), j * a + jitter(rng), k * a + jitter(rng)), radius(rng)));
  Sim sim(std::move(store), table(), {});
  sim.options().bond_install = how;
  sim.install_bonds(0.0);  // every overlapping pair
  return sim;
}

double max_speed(const Sim& sim) {
  double v = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) v = std::max(v, sim.particles().velocity(i).norm());
  return v;
}
double max_force(const Sim& sim) {
  double f = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) f = std::max(f, sim.particles().force(i).norm());
  return f;
}

}  // namespace

TEST_CASE("a packing bonded stress free stays at rest for 10^4 undamped steps and breaks no bond") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    Sim sim = overlapping_packing(seed, BondInstall::stress_free);
    const std::size_t bonds = sim.bond_count();
    REQUIRE(bonds > 500);  // 3·6²·5 = 540 lattice neighbours
    const double volume = std::pow(6 * 1.9 * kR, 3);
    const double dt = 0.5 * sim.critical_time_step().critical;
    sim.run(10000, dt);
    // Scales: an overlap force k_n·δ ≈ 1.6e7 N/m × 0.1 mm ≈ 1.6e3 N, and the speed it would give
    // a ball in one oscillation period, ~1 m/s. The stress-free state is an exact equilibrium,
    // so both stay at round-off level.
    CHECK(max_force(sim) < 1e-9);     // [N]
    CHECK(max_speed(sim) < 1e-12);    // [m/s]
    CHECK(sim.cracks().size() == 0);
    CHECK(sim.bond_count() == bonds);
    CHECK(std::abs(observe::mean_pressure(sim, volume)) < 1.0);  // [Pa]
  }
}

TEST_CASE("the same packing bonded the PFC way (bond only) carries its overlap forces and moves") {
  Sim sim = overlapping_packing(1, BondInstall::bond_only);
  const std::size_t bonds = sim.bond_count();
  const double volume = std::pow(6 * 1.9 * kR, 3);
  sim.step(0.5 * sim.critical_time_step().critical);  // forces of the bonded packing
  // k_n δ per contact, about 4 contacts per ball per axis direction: tens of MPa locked in.
  CHECK(observe::mean_pressure(sim, volume) > 1e6);
  const double dt = 0.5 * sim.critical_time_step().critical;
  sim.run(10000, dt);
  CHECK(max_speed(sim) > 1e-2);
  CHECK(sim.bond_count() < bonds);
}

TEST_CASE("a bond installed stress free on an overlap: the linear part counts from the installed overlap") {
  // Two balls overlapping by δ0 = 0.05 r, bonded stress free, then pressed together by Δ and
  // pulled apart by Δ (velocities imposed, so the forces are the springs' alone):
  // pressed: linear k_n·Δ + bond k̄n·A·Δ (not k_n·(δ0 + Δ)); pulled: the linear part carries
  // nothing (its force would be negative), the bond k̄n·A·Δ in tension.
  contact::LinearParallelBondParams p = mortar_bond();
  p.bond_tensile_strength = p.bond_cohesion = 1e12;  // elastic: the springs alone
  const double delta0 = 0.05 * kR, delta = 0.01 * kR, speed = 1e-3;
  for (int sign : {+1, -1}) {
    CAPTURE(sign);
    core::ParticleStore store;
    store.add_ball(ball({0, 0, 0}, kR));
    store.add_ball(ball({2 * kR - delta0, 0, 0}, kR));
    store.set_fixed(0, true);
    store.set_fixed(1, true);
    store.set_velocity(1, Vec3(-sign * speed, 0, 0));
    Sim sim(std::move(store), table(p), {});
    sim.options().bond_install = BondInstall::stress_free;
    REQUIRE(sim.install_bonds(0.0) == 1);
    const double dt = delta / speed / 1000;
    sim.run(1000, dt);
    const double kn = std::numbers::pi * kR * kR * p.effective_modulus / (2 * kR);
    const double kbar_a = p.bond_effective_modulus / (2 * kR) * std::numbers::pi * kR * kR;
    const double force_on_1 = sim.particles().fx[1];  // + x pushes ball 1 away from ball 0
    const double expected = sign > 0 ? (kn + kbar_a) * delta : -kbar_a * delta;
    CHECK(force_on_1 == approx(expected).epsilon(1e-6));
    const auto& state = sim.contacts<LinearParallelBond>().state[0];
    CHECK(LinearParallelBond::is_bonded(state));
    CHECK(state.linear.normal_force == approx(sign > 0 ? kn * delta : 0.0).epsilon(1e-6));
  }
}

TEST_CASE("unbonded contacts of a packing bonded stress free start at rest too; bonded the PFC way they push") {
  // The same overlapping lattice with only two pairs in three bonded: the unbonded overlaps
  // (as a fibre pressed against an aggregate in a built specimen) are contacts the first step
  // finds. Stress free, they start at zero force at their overlap (ContactLaw::start_at_rest);
  // bond only, they carry k_n·δ and the packing moves.
  for (BondInstall how : {BondInstall::stress_free, BondInstall::bond_only}) {
    CAPTURE(static_cast<int>(how));
    Sim all = overlapping_packing(4, how);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (std::size_t c = 0; c < all.contacts<LinearParallelBond>().size(); ++c) {
      const auto& cl = all.contacts<LinearParallelBond>();
      if ((cl.i[c] + cl.j[c]) % 3 != 0) pairs.emplace_back(cl.i[c], cl.j[c]);
    }
    Sim sim(all.particles(), table(), {});
    sim.options().bond_install = how;
    sim.install_bonds(pairs);
    REQUIRE(sim.bond_count() == pairs.size());
    const double dt = 0.5 * sim.critical_time_step().critical;
    sim.run(2000, dt);
    const std::size_t unbonded = sim.contacts<contact::Linear>().size();  // the group's unbonded law
    if (how == BondInstall::stress_free) {
      CHECK(unbonded > 100);  // the unbonded overlaps are there, as contacts
      CHECK(max_force(sim) < 1e-9);
      CHECK(max_speed(sim) < 1e-12);
      CHECK(sim.cracks().size() == 0);
    } else {
      CHECK(max_speed(sim) > 1e-2);
    }
  }
}
