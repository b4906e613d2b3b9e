// The energy ledger with bonds (docs/model.md §5 tests 2, 3 and 5; §2.8 test 7): an undamped bonded
// chain keeps kinetic + strain energy constant; a vibrating free pair that breaks moves the
// bond's strain energy into E_broken on the break step with a continuous kinetic energy; an
// impacted bonded block with dashpots breaks several bonds and the balance closes to O(dt²).
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "support/scenes.hpp"
#include "support/transition_bound.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using contact::LinearParallelBond;

namespace {

using sfrcdem::testing::rel;  // purely relative (tests/support/approx.hpp)

using Laws = ContactLaws<contact::Linear, LinearParallelBond>;
using Table = core::GroupTable<contact::Linear, LinearParallelBond>;
using Dynamic = Simulation<Laws, integrator::VelocityVerlet>;

/// docs/model.md §2.8 bond (Ē* = 30 GPa, κ̄ = 2, σc = 5 MPa, c = 10 MPa, φ = 30°) in parallel with
/// a linear part E* = 10 GPa, κ = 2, friction 0.5 and dashpots of ratio `damping`.
contact::LinearParallelBondParams damped_bond(double damping) {
  contact::LinearParallelBondParams p;
  p.effective_modulus = 10e9;
  p.stiffness_ratio = 2.0;
  p.friction = 0.5;
  p.normal_damping_ratio = damping;
  p.shear_damping_ratio = damping;
  p.bond_effective_modulus = 30e9;
  p.bond_stiffness_ratio = 2.0;
  p.bond_tensile_strength = 5e6;
  p.bond_cohesion = 10e6;
  p.bond_friction_angle = 30.0;
  return p;
}

Table table_of(const contact::LinearParallelBondParams& bond) {
  Table t({"matrix"});
  t.set_unbonded<LinearParallelBond>(0, 0, bond);  // never-bonded contacts: the linear part
  t.set_bonded<LinearParallelBond>(0, 0, bond);
  return t;
}

/// Σ E_pbstrain over the bonded contacts (PFC energy-pbstrain) [J].
double bond_strain(const Dynamic& sim) {
  double e = 0.0;
  const auto& cl = sim.contacts<LinearParallelBond>();
  for (std::size_t c = 0; c < cl.size(); ++c) e += LinearParallelBond::bond_strain_energy(cl.state[c]);
  return e;
}

/// Velocity Verlet's bounded term Σ dt²/(8m)|F|² + dt²/(8I)|M|² over the free balls
/// (docs/energy.md: ΔE_kin = trapezoidal work + the change of this) [J].
double verlet_term(const Dynamic& sim, double dt) {
  const auto& p = sim.particles();
  double t = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    t += dt * dt / 8 * (p.force(i).squaredNorm() * p.inv_mass[i] + p.torque(i).squaredNorm() * p.inv_inertia[i]);
  return t;
}

}  // namespace

TEST_CASE("undamped bonded chain vibrating in 3D: kinetic + strain energy constant, no drift") {
  // Six balls bonded in a chain, random velocities and spins (stretch, bending, shear and
  // twist all excited), no dashpots, strengths out of reach, 1e5 steps at 1 % of √(m/k).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 1e-3;
  contact::LinearParallelBondParams bond = damped_bond(0.0);
  bond.effective_modulus = 0.0;  // bond only
  bond.bond_tensile_strength = bond.bond_cohesion = 1e15;
  core::ParticleStore store;
  for (int i = 0; i < 6; ++i) {
    core::BallSpec b = ball(Vec3(2 * r * i, 0, 0), r, 2500, 0.05 * Vec3(u(rng), u(rng), u(rng)));
    b.angular_velocity = 50.0 * Vec3(u(rng), u(rng), u(rng));
    store.add_ball(b);
  }
  Dynamic sim(std::move(store), table_of(bond), {});
  CHECK(sim.install_bonds(1e-9) == 5);
  const double m = sim.particles().mass[0], k = 30e9 / (2 * r) * std::numbers::pi * r * r;
  const double dt = 0.01 * std::sqrt(m / k);
  sim.check_time_step(dt);
  const double e0 = sim.energy().input();
  double worst = 0.0, worst_corrected = 0.0, strain_seen = 0.0;
  for (int s = 0; s < 100000; ++s) {
    sim.step(dt);
    if (s % 100 == 0) {
      const auto e = sim.energy();
      worst = std::max(worst, std::abs(e.residual()) / e0);
      worst_corrected = std::max(worst_corrected, std::abs(e.residual() + verlet_term(sim, dt)) / e0);
      strain_seen = std::max(strain_seen, e.strain / e0);
    }
  }
  MESSAGE("undamped bonded chain: worst |residual|/E0 over 1e5 steps " << worst << " (without velocity Verlet's "
                                                                     << "bounded term " << worst_corrected
                                                                     << "), strain share up to " << strain_seen);
  CHECK(sim.bond_count() == 5);
  CHECK(strain_seen > 0.1);  // the bonds really were loaded
  CHECK(worst < 1e-4);       // docs/model.md §5 test 2
  CHECK(worst_corrected < 0.1 * worst);  // bounded, no drift: mostly velocity Verlet's term
  // Bonds only (the linear parts have kn = ks = 0): nothing that starts or ends books anything
  // (2κ|Δd|² with κ = 0, tests/support/transition_bound.hpp).
  CHECK(sim.energy().transition == 0.0);
}

TEST_CASE("vibrating free pair breaks its bond: E_pbstrain moves to E_broken, kinetic energy continuous") {
  // Two free balls (r = 1 mm) bonded at touch, thrown together at 1 m/s each with a little
  // shear and spin: they compress (linear part + bond, dashpots β = 0.2), rebound and pull
  // the bond apart until it breaks; then they fly apart. docs/model.md §5 test 5.
  const double r = 1e-3;
  struct Measured {
    double worst = 0.0;            ///< max |residual| / input over the run
    double worst_corrected = 0.0;  ///< the same with velocity Verlet's bounded term taken out
  };
  auto run = [&](double dt) {
    core::ParticleStore store;
    core::BallSpec a = ball(Vec3(0, 0, 0), r, 2500, Vec3(1.0, 0.05, 0.0));
    core::BallSpec b = ball(Vec3(2 * r, 0, 0), r, 2500, Vec3(-1.0, -0.05, 0.02));
    a.angular_velocity = Vec3(0, 0, 30);
    b.angular_velocity = Vec3(10, 0, -20);
    store.add_ball(a);
    store.add_ball(b);
    Dynamic sim(std::move(store), table_of(damped_bond(0.2)), {});
    sim.install_bond(0, 1);
    sim.check_time_step(dt);
    const double input = sim.energy().input();
    Measured out;
    testing::EngineOnsetCount onsets;  // the linear part starting and ending: it bounds E_transition
    onsets.contacts<LinearParallelBond>(sim);
    onsets.end_observation(sim.particles(), dt);
    double kinetic_prev = sim.energy().kinetic, pb_prev = bond_strain(sim), broken_prev = 0.0;
    double balance_prev = 0.0, largest_kinetic_step = 0.0;
    bool broke = false;
    const std::size_t steps = static_cast<std::size_t>(6e-6 / dt);
    for (std::size_t s = 0; s < steps; ++s) {
      sim.step(dt);
      onsets.contacts<LinearParallelBond>(sim);
      onsets.end_observation(sim.particles(), dt);
      const auto e = sim.energy();
      const double pb = bond_strain(sim);
      // residual = −(change of the bounded term) when every contact books its work; the term
      // is 0 at the start (the bond is installed stress free, F⁰ = 0).
      const double balance = e.residual() + verlet_term(sim, dt);
      out.worst = std::max(out.worst, std::abs(e.residual()) / input);
      out.worst_corrected = std::max(out.worst_corrected, std::abs(balance) / input);
      if (!broke && sim.bond_count() == 0) {
        broke = true;
        const double gained = e.broken - broken_prev, dropped = pb_prev - pb;
        const double kinetic_step = e.kinetic - kinetic_prev;
        MESSAGE("pair, dt = " << dt << ": break at t = " << sim.time() << " s, E_pbstrain dropped " << dropped
                              << " J, E_broken gained " << gained << " J (difference " << (gained - dropped) / gained
                              << " of it), crack record " << sim.cracks().events()[0].energy << " J, kinetic step "
                              << kinetic_step << " J (largest before " << largest_kinetic_step
                              << " J), balance step " << balance - balance_prev << " J");
        REQUIRE(sim.cracks().size() == 1);
        CHECK(sim.cracks().events()[0].mode == contact::BreakMode::tension);
        CHECK(dropped > 1e-6);
        // They differ by the trapezoidal work ½F̄·Δd of the break step.
        CHECK(gained == rel(dropped, 2e-3));
        CHECK(sim.cracks().events()[0].energy == rel(dropped, 5e-3));  // updated values: one step more (O(dt))
        // No jump: the step's kinetic change is a step's work, not the released energy.
        CHECK(std::abs(kinetic_step) < 1e-2 * gained);
        CHECK(std::abs(kinetic_step) <= 1.01 * largest_kinetic_step);
        // The balance total is unchanged across the break step (beyond velocity Verlet's term).
        CHECK(std::abs(balance - balance_prev) < 1e-12 * input);
      }
      if (!broke) largest_kinetic_step = std::max(largest_kinetic_step, std::abs(e.kinetic - kinetic_prev));
      kinetic_prev = e.kinetic, pb_prev = pb, broken_prev = e.broken, balance_prev = balance;
    }
    CHECK(broke);
    const auto e = sim.energy();
    CHECK(e.dashpot > 0.01 * input);  // the dashpots did work
    CHECK(e.kinetic > 0.1 * input);   // the pieces fly apart
    // The term that closes the balance: the linear part parts (under the bond, then for good)
    // and each onset or release books at most 2κ|Δd|² (tests/support/transition_bound.hpp).
    MESSAGE("pair, dt = " << dt << ": transition " << e.transition << " J, bound " << onsets.bound() << " J ("
                          << onsets.events() << " onsets/releases, max |dd| " << onsets.largest_increment()
                          << " m) of " << input << " J put in");
    CHECK(onsets.events() >= 1);
    CHECK(std::abs(e.transition) <= onsets.bound());
    return out;
  };
  const Measured m1 = run(5e-10), m2 = run(2.5e-10);
  MESSAGE("pair: worst |residual|/input " << m1.worst << " at dt = 5e-10 s, " << m2.worst << " at dt = 2.5e-10 s (ratio "
                                          << m1.worst / m2.worst << "); without velocity Verlet's bounded term "
                                          << m1.worst_corrected << ", " << m2.worst_corrected);
  CHECK(m1.worst < 1e-6);
  CHECK(m2.worst < 1e-6);
  CHECK(m1.worst / m2.worst > 3.5);  // O(dt²)
  CHECK(m1.worst / m2.worst < 4.5);
  CHECK(m1.worst_corrected < 1e-2 * m1.worst);  // what is left is that term alone
}

TEST_CASE("impacted bonded block breaks several bonds: the ledger closes to O(dt^2)") {
  // A free 3 × 3 × 3 bonded block (r = 1 mm, σc = 2 MPa, c = 4 MPa, dashpots β = 0.2,
  // friction 0.5) hit on a face, slightly off-centre, by a ball of the same material at 4 m/s:
  // 16 of its 54 bonds break and unbonded contacts form and part. Balance: E_kin0 = E_kin +
  // E_strain + E_slip + E_dashpot + E_broken + E_transition, to O(dt²).
  const double r = 1e-3;
  auto run = [&](double dt, double& worst, std::size_t& cracks) {
    core::ParticleStore store;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) store.add_ball(ball(2 * r * Vec3(i, j, k), r));
    store.add_ball(ball(Vec3(-2.02 * r, 2.3 * r, 2.1 * r), r, 2500, Vec3(4.0, 0.0, 0.0)));
    contact::LinearParallelBondParams weak = damped_bond(0.2);
    weak.bond_tensile_strength = 2e6;
    weak.bond_cohesion = 4e6;
    Dynamic sim(std::move(store), table_of(weak), {});
    CHECK(sim.install_bonds(1e-9) == 54);  // the striker is 0.02 r away: not bonded
    sim.check_time_step(dt);
    const double input = sim.energy().input();
    worst = 0.0;
    double pb_max = 0.0;
    const std::size_t steps = static_cast<std::size_t>(4e-5 / dt);
    for (std::size_t s = 0; s < steps; ++s) {
      sim.step(dt);
      if (s % 10 == 0) {
        const auto e = sim.energy();
        worst = std::max(worst, std::abs(e.residual()) / input);
        pb_max = std::max(pb_max, bond_strain(sim));
      }
    }
    cracks = sim.cracks().size();
    const auto e = sim.energy();
    MESSAGE("block, dt = " << dt << ": " << cracks << " cracks (" << sim.cracks().count(0u, contact::BreakMode::tension)
                           << " tension, " << sim.cracks().count(0u, contact::BreakMode::shear) << " shear; " << e.broken << " J broken), dashpot " << e.dashpot
                           << " J, slip " << e.slip << " J, transition " << e.transition << " J, kinetic "
                           << e.kinetic << " J of " << input << " J, worst |residual|/input " << worst);
    CHECK(e.dashpot > 0.0);
    CHECK(e.broken > 0.0);
    CHECK(pb_max > 0.0);
    CHECK(std::abs(e.transition) < 1e-3 * input);
  };
  double worst1 = 0, worst2 = 0;
  std::size_t cracks1 = 0, cracks2 = 0;
  run(1e-9, worst1, cracks1);
  run(5e-10, worst2, cracks2);
  MESSAGE("block: worst |residual|/input " << worst1 << " at dt = 1e-9 s, " << worst2 << " at dt = 5e-10 s (ratio "
                                           << worst1 / worst2 << ")");
  CHECK(cracks1 >= 3);
  CHECK(cracks2 >= 3);
  CHECK(worst1 < 1e-6);
  CHECK(worst2 < 1e-6);
  CHECK(worst1 / worst2 > 2.5);  // O(dt²), up to the different break sequences
}
