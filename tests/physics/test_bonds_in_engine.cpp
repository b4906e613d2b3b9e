// Bonded laws inside the engine: installation, breakage, crack log and the energy ledger.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <numbers>

#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using contact::LinearParallelBond;
using Laws = ContactLaws<contact::Linear, LinearParallelBond>;

namespace {

/// MODEL.md §2.8 reference bond: r = 1 mm, Ē* = 30 GPa, κ̄ = 2, σc = 5 MPa, c = 10 MPa, φ = 30°.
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
}
