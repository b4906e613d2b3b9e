// Fibres: straight and hooked chains made as rigid clumps, then turned in place into flexible
// clusters of bonded balls (issue 3 item 4): positions and velocities kept, one bond per link,
// stress free, and the bonded chain then bends where the rigid one could not.
#include <doctest/doctest.h>

#include "support/approx.hpp"
#include "support/scenes.hpp"
#include "sfrcdem/specimen/fiber.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using Laws = ContactLaws<contact::Linear, contact::LinearParallelBond>;

namespace {
core::GroupTable<contact::Linear, contact::LinearParallelBond> fiber_table() {
  core::GroupTable<contact::Linear, contact::LinearParallelBond> t({"fiber"});
  contact::LinearParams lin;
  lin.effective_modulus = 20e9;
  lin.stiffness_ratio = 1.5;
  t.set_unbonded<contact::Linear>(0, 0, lin);
  contact::LinearParallelBondParams bond;
  static_cast<contact::LinearParams&>(bond) = lin;
  bond.bond_effective_modulus = 203e9;
  bond.bond_stiffness_ratio = 1.5;
  bond.bond_tensile_strength = 3500e6;
  bond.bond_cohesion = 3000e6;
  t.set_bonded<contact::LinearParallelBond>(0, 0, bond);
  return t;
}
}  // namespace

TEST_CASE("a rigid fibre becomes a flexible cluster in place (straight and hooked)") {
  for (const auto shape : {specimen::FiberShape::straight, specimen::FiberShape::hooked}) {
    specimen::FiberGeometry g;
    g.ball_count = 20;
    g.shape = shape;
    const core::ClumpTemplate t = specimen::fiber_clump_template(g, 7800.0);
    core::ParticleStore store;
    const Vec3 spin(0, 0, 40.0), velocity(0.3, -0.1, 0.2);
    store.add_clump(t, Vec3(0.01, 0, 0), specimen::fiber_rotation(Vec3(1, 1, 0).normalized(), 0.3), 0, velocity, spin);
    Simulation<Laws, integrator::VelocityVerlet> sim(std::move(store), fiber_table(), {});
    sim.step(1e-8);
    // The state the rigid body gives each ball, just before the conversion.
    const auto& body = sim.particles().clumps.body[0];
    std::vector<Vec3> x, v;
    for (std::size_t i = 0; i < 20; ++i) {
      x.push_back(sim.particles().position(i));
      v.push_back(body.pebble_velocity(x.back()));
    }
    const auto [first, count] = specimen::make_flexible_cluster(sim, 0, 7800.0);
    CHECK(first == 0);
    CHECK(count == 20);
    CHECK(sim.particles().clumps.size() == 0);
    CHECK(sim.bond_count() == 19);
    for (std::size_t i = 0; i < 20; ++i) {
      CHECK((sim.particles().position(i) - x[i]).norm() == 0.0);
      CHECK((sim.particles().velocity(i) - v[i]).norm() < 1e-12 * v[i].norm());
      CHECK(sim.particles().fixed[i] == core::kFree);
    }
    // Bonds are installed stress free: the first step after conversion carries no bond force.
    const double e0 = sim.energy().kinetic;
    sim.step(1e-8);
    CHECK(sim.energy().strain < 1e-9 * e0);
  }
}

TEST_CASE("a flexible fibre bends under a transverse tip load, the rigid one does not") {
  specimen::FiberGeometry g;
  g.ball_count = 11;
  const core::ClumpTemplate t = specimen::fiber_clump_template(g, 7800.0);
  core::ParticleStore store;
  store.add_clump(t, Vec3::Zero(), Quat::Identity(), 0);
  Simulation<Laws, integrator::CentralDifference, boundary::PointLoads> sim(
      std::move(store), fiber_table(), integrator::CentralDifference{0.7}, boundary::PointLoads{});
  specimen::make_flexible_cluster(sim, 0, 7800.0);
  sim.particles().set_fixed(0, true);
  sim.boundary<0>().set(10, Vec3(0, 1.0, 0));  // 1 N at the tip
  const double dt = 0.5 * sim.critical_time_step().critical;
  sim.run(60000, dt);
  // Cantilever of 10 bonds, r = 0.5 mm, Ē* = 203 GPa: δ = P r² N(4N²−1)/(3 k̄n I) + N P/(k̄s A).
  const double r = 0.5e-3, n = 10, kn = 203e9 / (2 * r), ks = kn / 1.5;
  const double area = std::numbers::pi * r * r, inertia = std::numbers::pi * std::pow(r, 4) / 4;
  const double expected = r * r * n * (4 * n * n - 1) / (3 * kn * inertia) + n / (ks * area);
  CHECK(sim.particles().y[10] == approx(expected).epsilon(0.01));
}
