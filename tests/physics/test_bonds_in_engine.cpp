// Bonded laws inside the engine: installation, breakage, crack log and the energy ledger.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using contact::LinearParallelBond;
using Laws = ContactLaws<contact::Linear, LinearParallelBond>;

namespace {

/// docs/model.md §2.8 reference bond: r = 1 mm, Ē* = 30 GPa, κ̄ = 2, σc = 5 MPa, c = 10 MPa, φ = 30°.
contact::LinearParallelBondParams reference_bond() {
  contact::LinearParallelBondParams p;
  p.normal_stiffness = 0.0;  // linear part off: only the bond acts
  p.shear_stiffness = 0.0;
  p.bond_effective_modulus = 30e9;
  p.bond_stiffness_ratio = 2.0;
  p.bond_tensile_strength = 5e6;
  p.bond_cohesion = 10e6;
  p.bond_friction_angle = 30.0;
  return p;
}

core::GroupTable<contact::Linear, LinearParallelBond> bonded_table(const contact::LinearParallelBondParams& bond) {
  core::GroupTable<contact::Linear, LinearParallelBond> t({"matrix"});
  contact::LinearParams lin;
  t.set_unbonded<contact::Linear>(0, 0, lin);
  t.set_bonded<LinearParallelBond>(0, 0, bond);
  return t;
}

}  // namespace

TEST_CASE("a bonded pair pulled apart breaks at sigma_c A, logs one tension crack, and the ledger closes") {
  const double r = 1e-3, speed = 1e-2;  // both velocities imposed: no inertia
  core::ParticleStore store;
  store.add_ball(ball({0, 0, 0}, r));
  store.add_ball(ball({2 * r, 0, 0}, r));
  store.set_fixed(0, true);
  store.set_fixed(1, true);
  store.set_velocity(1, Vec3(speed, 0, 0));
  Simulation<Laws, integrator::VelocityVerlet> sim(std::move(store), bonded_table(reference_bond()), {});
  CHECK(sim.install_bonds(1e-9) == 1);
  CHECK(sim.bond_count() == 1);
  const double area = std::numbers::pi * r * r;
  double peak = 0.0, elongation_at_peak = 0.0;
  const double dt = 1e-8;
  for (int s = 0; s < 10000 && sim.bond_count() == 1; ++s) {
    sim.step(dt);
    const double f = sim.particles().fx[1];  // force of the bond on ball 1 (its velocity is imposed)
    if (-f > peak) peak = -f, elongation_at_peak = sim.particles().x[1] - 2 * r;
  }
  CHECK(sim.bond_count() == 0);
  CHECK(peak == sfrcdem::testing::approx(5e6 * area).epsilon(0.005));
  CHECK(elongation_at_peak == sfrcdem::testing::approx(5e6 / 1.5e13).epsilon(0.005));
  REQUIRE(sim.cracks().size() == 1);
  const observe::CrackEvent& crack = sim.cracks().events()[0];
  CHECK(crack.mode == contact::BreakMode::tension);
  CHECK(crack.position.x() == sfrcdem::testing::approx(r + 0.5 * elongation_at_peak).epsilon(1e-3));
  CHECK(std::abs(crack.normal.x()) == sfrcdem::testing::approx(1.0));
  CHECK(crack.radius == sfrcdem::testing::approx(r));
  CHECK(crack.energy == sfrcdem::testing::approx(0.5 * 5e6 * area * 5e6 / 1.5e13).epsilon(0.01));
  CHECK(sim.cracks().count("matrix-matrix") == 1);
  const auto e = sim.energy();
  CHECK(e.broken == sfrcdem::testing::approx(crack.energy).epsilon(0.01));
  CHECK(e.boundary_work == sfrcdem::testing::approx(e.broken).epsilon(1e-6));
  CHECK(std::abs(e.residual()) < 1e-9 * e.boundary_work);
  // The linear part has no springs (kn = ks = 0): its release when the balls part books
  // exactly 0 (2κ|Δd|² with κ = 0, tests/support/transition_bound.hpp).
  CHECK(e.transition == 0.0);
}

TEST_CASE("bonds installed in bulk, one by one, or by gap give the same simulation bit for bit") {
  // A jittered cubic lattice of touching balls under a shear velocity field: all three ways of
  // installing the same bonds must leave identical states, so the bulk path skips no check.
  const double r = 1e-3;
  auto make = [&] {
    core::ParticleStore store;
    std::uint64_t h = 12345;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        for (int k = 0; k < 6; ++k) {
          h = h * 6364136223846793005ull + 1442695040888963407ull;
          const double jitter = 1e-5 * static_cast<double>(h >> 40) / static_cast<double>(1ull << 24);
          store.add_ball(ball({2 * r * i + jitter, 2 * r * j, 2 * r * k}, r, 2500.0, Vec3(0.01 * k, 0, 0)));
        }
    contact::LinearParallelBondParams bond = reference_bond();
    bond.normal_stiffness = 1e6;
    bond.shear_stiffness = 5e5;
    return Simulation<Laws, integrator::VelocityVerlet>(std::move(store), bonded_table(bond), {});
  };
  auto by_gap = make();
  const std::size_t installed = by_gap.install_bonds(2e-5);
  CHECK(installed > 400);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  const auto& cl = by_gap.contacts<LinearParallelBond>();
  for (std::size_t c = 0; c < cl.size(); ++c) pairs.emplace_back(cl.i[c], cl.j[c]);
  REQUIRE(pairs.size() == installed);
  // The installer reserved room for exactly its bonds: no growth slack in the bond states.
  CHECK(cl.state.capacity() == cl.size());
  auto bulk = make();
  bulk.install_bonds(pairs);
  auto single = make();
  for (const auto& [a, b] : pairs) single.install_bond(a, b);
  for (int s = 0; s < 200; ++s) by_gap.step(1e-7), bulk.step(1e-7), single.step(1e-7);
  CHECK(bulk.bond_count() == installed);
  CHECK(single.bond_count() == installed);
  const auto& p0 = by_gap.particles();
  for (std::size_t i = 0; i < p0.size(); ++i) {
    CHECK(bulk.particles().x[i] == p0.x[i]);
    CHECK(single.particles().x[i] == p0.x[i]);
    CHECK(bulk.particles().fz[i] == p0.fz[i]);
  }
}

TEST_CASE("scattered bond strengths depend on the bond seed and the pair, not on the order of installation") {
  const double r = 1e-3;
  auto make = [&](std::uint64_t seed) {
    core::ParticleStore store;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        for (int k = 0; k < 5; ++k) store.add_ball(ball({2 * r * i, 2 * r * j, 2 * r * k}, r));
    contact::LinearParallelBondParams bond = reference_bond();
    bond.bond_strength_scatter = 0.3;
    Simulation<Laws, integrator::VelocityVerlet> sim(std::move(store), bonded_table(bond), {});
    sim.options().bond_seed = seed;
    return sim;
  };
  auto forward = make(42);
  const std::size_t installed = forward.install_bonds(1e-9);
  REQUIRE(installed == 300);  // 3 · 5 · 5 · 4 lattice links
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  const auto& cf = forward.contacts<LinearParallelBond>();
  for (std::size_t c = 0; c < cf.size(); ++c) pairs.emplace_back(cf.j[c], cf.i[c]);  // swapped ends
  std::reverse(pairs.begin(), pairs.end());
  auto reversed = make(42);
  reversed.install_bonds(pairs);
  auto other_seed = make(43);
  other_seed.install_bonds(1e-9);
  using Key = std::pair<std::uint32_t, std::uint32_t>;
  auto factors = [](const auto& sim) {
    std::map<Key, std::pair<float, float>> m;
    const auto& cl = sim.template contacts<LinearParallelBond>();
    for (std::size_t c = 0; c < cl.size(); ++c)
      m[{std::min(cl.i[c], cl.j[c]), std::max(cl.i[c], cl.j[c])}] = {cl.state[c].tensile_factor,
                                                                     cl.state[c].cohesion_factor};
    return m;
  };
  const auto f = factors(forward), g = factors(reversed), h = factors(other_seed);
  REQUIRE(f.size() == installed);
  CHECK(g == f);
  std::size_t same = 0, spread = 0;
  for (const auto& [pair, ft] : f) {
    same += h.at(pair) == ft;
    spread += std::abs(ft.first - 1.0f) > 0.05f;
  }
  CHECK(same == 0);            // another seed draws every bond anew
  CHECK(spread > installed / 2);  // and the draws really scatter (|z| > 1/6 for most bonds)
}
