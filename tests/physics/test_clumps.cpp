// Rigid clumps moved by the engine: free rotation, no internal contacts, collisions, rest.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "support/scenes.hpp"
#include "support/transition_bound.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

namespace {

/// An asymmetric clump of overlapping pebbles (I1 < I2 < I3) of density 2600.
core::ClumpTemplate asymmetric_clump(std::mt19937_64& rng, double scale = 1e-3) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<core::Pebble> pebbles;
  pebbles.push_back({Vec3::Zero(), scale});
  pebbles.push_back({Vec3(1.3 * scale, 0.2 * scale * u(rng), 0), 0.8 * scale});
  pebbles.push_back({Vec3(-0.4 * scale, 0.9 * scale, 0.3 * scale * u(rng)), 0.6 * scale});
  pebbles.push_back({Vec3(0.2 * scale * u(rng), -0.3 * scale, 0.7 * scale), 0.5 * scale});
  return core::make_clump_template(pebbles, 2600.0);
}

/// A straight rod of n touching balls of radius r along x, centred on the origin.
core::ClumpTemplate straight_rod(int n, double r, double density) {
  std::vector<core::Pebble> pebbles;
  for (int i = 0; i < n; ++i) pebbles.push_back({Vec3(2 * r * (i - 0.5 * (n - 1)), 0, 0), r});
  return core::make_clump_template(pebbles, density);
}

}  // namespace

TEST_CASE("a torque-free clump in the engine conserves angular momentum and energy") {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const core::ClumpTemplate t = asymmetric_clump(rng);
    core::ParticleStore store;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Vec3 spin = 200.0 * Vec3(u(rng), u(rng), u(rng));
    store.add_clump(t, Vec3(0, 0, 0), Quat::UnitRandom(), 0, Vec3(0.01, 0, 0), spin);
    contact::LinearParams lp;
    lp.normal_stiffness = 1e5;
    Simulation<LinearOnly, integrator::VelocityVerlet> sim(std::move(store), linear_table(lp), {});
    const Vec3 l0 = sim.particles().clumps.body[0].angular_momentum;
    const double e0 = sim.energy().kinetic;
    const double period = 2 * std::numbers::pi / spin.norm();
    double worst_energy = 0.0;
    for (int s = 0; s < 100000; ++s) {
      sim.step(1e-3 * period);
      if (s % 1000 == 0) worst_energy = std::max(worst_energy, std::abs(sim.energy().kinetic - e0) / e0);
    }
    const Vec3 l1 = sim.particles().clumps.body[0].angular_momentum;
    CHECK((l1 - l0).norm() < 1e-8 * l0.norm());
    CHECK(worst_energy < 1e-6);
    CHECK(sim.contact_count() == 0);  // overlapping pebbles of one clump never touch
    // Pebbles ride on the body.
    const auto& p = sim.particles();
    const core::RigidBody& rb = p.clumps.body[0];
    CHECK((p.position(1) - (rb.position + rb.orientation * p.clumps.offset[1])).norm() < 1e-15);
  }
}

TEST_CASE("two clumps collide: linear momentum conserved, ledger closes") {
  std::mt19937_64 rng(8);
  contact::LinearParams lp;
  lp.normal_stiffness = 2e4;
  lp.shear_stiffness = 1e4;
  lp.friction = 0.4;
  lp.normal_damping_ratio = 0.1;
  lp.shear_damping_ratio = 0.1;
  for (int trial = 0; trial < 5; ++trial) {
    core::ParticleStore store;
    store.add_clump(asymmetric_clump(rng), Vec3(0, 0, 0), Quat::UnitRandom(), 0, Vec3(0.3, 0, 0), Vec3(0, 20, 0));
    store.add_clump(asymmetric_clump(rng), Vec3(5e-3, 0.3e-3, 0), Quat::UnitRandom(), 0, Vec3(-0.3, 0, 0));
    const double m0 = store.clumps.real_mass[0], m1 = store.clumps.real_mass[1];
    Simulation<LinearOnly, integrator::VelocityVerlet> sim(std::move(store), linear_table(lp), {});
    auto momentum = [&] {
      const auto& c = sim.particles().clumps;
      return (m0 * c.body[0].velocity + m1 * c.body[1].velocity).eval();
    };
    const Vec3 p0 = momentum();
    const double e_in = sim.energy().input();
    std::size_t touching = 0;
    const double dt = 2e-7;
    testing::EngineOnsetCount onsets;  // pebble contacts starting and ending: they bound E_transition
    onsets.contacts<contact::Linear>(sim);
    onsets.end_observation(sim.particles(), dt);
    for (int s = 0; s < 40000; ++s) {
      sim.step(dt);
      touching += sim.contact_count() > 0;
      onsets.contacts<contact::Linear>(sim);
      onsets.end_observation(sim.particles(), dt);
    }
    CHECK(touching > 100);
    CHECK((momentum() - p0).norm() < 1e-12 * p0.norm() + 1e-15);
    const auto e = sim.energy();
    CHECK(e.dashpot > 0);
    CHECK(std::abs(e.residual()) < 1e-4 * e_in);
    // The term that closes the balance: each pebble contact's onset or release books at most
    // 2κ|Δd|² (tests/support/transition_bound.hpp).
    MESSAGE("clump collision: transition ", e.transition, " J, bound ", onsets.bound(), " J (", onsets.events(),
            " onsets/releases, max |dd| ", onsets.largest_increment(), " m) of ", e_in, " J put in");
    CHECK(onsets.events() >= 2);
    CHECK(std::abs(e.transition) <= onsets.bound());
  }
}

TEST_CASE("a clump dropped on a floor comes to rest carrying its weight") {
  std::mt19937_64 rng(3);
  contact::LinearParams lp;
  lp.normal_stiffness = 1e4;
  lp.shear_stiffness = 5e3;
  lp.friction = 0.5;
  lp.normal_damping_ratio = 0.3;
  lp.shear_damping_ratio = 0.3;
  core::ParticleStore store;
  store.add_clump(asymmetric_clump(rng), Vec3(0, 0, 3e-3), Quat::UnitRandom(), 0);
  const double weight = store.clumps.real_mass[0] * 9.81;
  using W = boundary::PlaneWall<contact::Linear>;
  Simulation<LinearOnly, integrator::CentralDifference, boundary::Gravity, W> sim(
      std::move(store), linear_table(lp), integrator::CentralDifference{0.5}, boundary::Gravity{},
      W(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, lp, "floor"));
  const double dt = 2e-6;
  testing::EngineOnsetCount onsets;  // pebbles touching and leaving the floor: they bound E_transition
  const auto observe = [&](const auto& s) {
    const W& floor = s.template boundary<W>();
    onsets.wall(floor.name(), floor.shape(), lp, floor.velocity(), s.particles());
    onsets.end_observation(s.particles(), dt);
  };
  observe(sim);
  sim.run(200000, dt, observe);
  CHECK(-sim.boundary<W>().force().z() == sfrcdem::testing::approx(weight).epsilon(1e-3));
  CHECK(sim.particles().clumps.body[0].velocity.norm() < 1e-4);
  CHECK(sim.boundary<W>().contact_count() >= 3);  // rests on three or more pebbles
  // The ledger closes with local damping on a clump: the damping the clump's net force does is
  // booked once (when every pebble's force was booked as well, the residual was −22 % of the
  // input; now 0.5 %, the leapfrog's half-step kinetic energy against stiff floor contacts).
  const observe::EnergyReport e = sim.energy();
  MESSAGE("local damping ", e.local_damping, " J of ", e.input(), " J put in, residual ", e.residual(), " J");
  CHECK(e.local_damping > 0);
  CHECK(std::abs(e.residual()) < 1e-2 * e.input());
  // The term that closes it: each pebble's onset or release on the floor books at most 2κ|Δd|²
  // (tests/support/transition_bound.hpp).
  MESSAGE("clump on the floor: transition ", e.transition, " J, bound ", onsets.bound(), " J (", onsets.events(),
          " onsets/releases, max |dd| ", onsets.largest_increment(), " m)");
  CHECK(onsets.events() >= 3);
  CHECK(std::abs(e.transition) <= onsets.bound());
  // No pebble sinks below the floor by more than the static overlap scale.
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    CHECK(sim.particles().z[i] - sim.particles().radius[i] > -weight / lp.normal_stiffness);
}

TEST_CASE("the critical step of a long rigid rod does not fall with its length") {
  // A rod of N touching balls (radius r) on a row of N fixed balls, one spring k under each
  // pebble. Exact: vertical translation √(M/(N k)), rocking √(I_⊥/Σ k x_i²); spin about its own
  // axis is limited by lever r only, so the estimate must stay near a single ball's √(m_b/k)
  // whatever N (one lever N·r for all axes would make it ~1/N).
  const double r = 0.5e-3, k = 1e6, density = 7800.0;
  const double m_ball = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  for (int n : {3, 10, 30}) {
    const core::ClumpTemplate t = straight_rod(n, r, density);
    core::ParticleStore store;
    store.add_clump(t, Vec3(0, 0, 2 * r), Quat::Identity(), 0);
    for (int i = 0; i < n; ++i) {
      // Radius 0.9 r (fixed balls apart from each other), overlapping the pebble above by 1e-3 r.
      const std::size_t b = store.add_ball(ball({2 * r * (i - 0.5 * (n - 1)), 0, 0.101 * r}, 0.9 * r, density));
      store.set_fixed(b, true);
    }
    contact::LinearParams lp;
    lp.normal_stiffness = k;
    lp.shear_stiffness = k / 1.5;
    Simulation<LinearOnly, integrator::VelocityVerlet> sim(std::move(store), linear_table(lp), {});
    sim.step(1e-12);  // detect the contacts
    REQUIRE(sim.contact_count() == static_cast<std::size_t>(n));
    const core::RigidBody& body = sim.particles().clumps.body[0];
    double sum_kx2 = 0.0;
    for (int i = 0; i < n; ++i) sum_kx2 += k * std::pow(2 * r * (i - 0.5 * (n - 1)), 2);
    const double translation = std::sqrt(body.mass / (n * k));
    const double rocking = std::sqrt(body.principal_inertia.maxCoeff() / sum_kx2);
    const double estimate = sim.critical_time_step().critical;
    CAPTURE(n);
    CHECK(estimate <= translation);
    CHECK(estimate <= rocking);
    CHECK(estimate >= 0.4 * std::sqrt(m_ball / k));
  }
}

TEST_CASE("a rotation step that cannot be solved names the clump") {
  // A non-finite angular momentum (what a NaN moment leaves) has no midpoint solution: the
  // error names the body, not just the solver, so the user can find it.
  std::vector<core::Pebble> rod;
  for (int k = 0; k < 5; ++k) rod.push_back({Vec3(2e-3 * k, 0, 0), 1e-3});
  const core::ClumpTemplate t = core::make_clump_template(rod, 7800.0);
  core::ParticleStore store;
  store.add_ball({Vec3(0, 0.5, 0), Vec3::Zero(), Vec3::Zero(), 1e-3, 2600.0});  // a ball first: pebble numbers are not body numbers
  store.add_clump(t, Vec3(0, 0, 0), Quat::Identity(), 0, Vec3::Zero(), Vec3(0, 10, 0));
  contact::LinearParams lp;
  lp.normal_stiffness = 1e5;
  Simulation<LinearOnly, integrator::VelocityVerlet> sim(std::move(store), linear_table(lp), {});
  sim.step(1e-6);
  sim.particles().clumps.body[0].angular_momentum.y() = std::numeric_limits<double>::quiet_NaN();
  std::string message;
  try {
    sim.step(1e-6);
  } catch (const SimulationError& e) {
    message = e.what();
  }
  MESSAGE(message);
  CHECK(message.find("clump 0 (pebbles 1 to 5") != std::string::npos);
  CHECK(message.find("did not converge") != std::string::npos);
}

TEST_CASE("local damping does not spin a long rod about its own axis") {
  // A straight fibre of 30 balls (r = 0.5 mm): its moment of inertia about its own axis is about
  // 5(r/L)² = 1/700 of the others. A couple perpendicular to the rod (normal forces at its two
  // ends, as in a packing) has no part along the axis, so no damping of it may spin the rod
  // about the axis: damping per space-frame component did (a share of the large couple landed on
  // the light axis; dense packings spun fibres up to ~1,700 m/s), damping per principal axis does
  // not. Checked over random orientations and couples turning about the rod: the spin about the
  // axis stays at round-off of the rocking, damping takes energy out, and the rod rocks slower than
  // undamped (with per-space damping the rod spun about its axis and rocked up to 13× faster).
  const double r = 0.5e-3, density = 7800.0;
  const core::ClumpTemplate t = straight_rod(30, r, density);
  // The rod's own axis: the principal axis of the least moment, in space.
  auto rod_axis = [](const core::RigidBody& b) {
    int k = 0;
    b.principal_inertia.minCoeff(&k);
    return (b.orientation * Vec3::Unit(k)).eval();
  };
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss;
  for (int trial = 0; trial < 8; ++trial) {
    const Quat q0 = Quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
    auto rocking_after = [&](double alpha, double& worst_spin_share, double& damping_energy) {
      core::ParticleStore p;
      p.add_clump(t, Vec3::Zero(), q0, 0);
      const double dt = 1e-6, force = 1e-3;  // 1 mN on each end
      worst_spin_share = 0.0, damping_energy = 0.0;
      std::mt19937_64 steps_rng(100 + trial);  // the same couples with and without damping
      std::uniform_real_distribution<double> turns(0.0, 1.0);
      for (int s = 0; s < 2000; ++s) {
        // The couple turns about the rod from step to step (its contacts change), so the rocking
        // and the couple are not parallel and their components' signs differ.
        const Vec3 axis = rod_axis(p.clumps.body[0]);
        const Vec3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
        const double turn = 2.0 * std::numbers::pi * turns(steps_rng);
        const Vec3 across = std::cos(turn) * e1 + std::sin(turn) * e2;
        for (std::size_t i = 0; i < p.size(); ++i) p.fx[i] = p.fy[i] = p.fz[i] = 0.0;
        p.fx[0] = -force * across.x(), p.fy[0] = -force * across.y(), p.fz[0] = -force * across.z();
        p.fx[29] = force * across.x(), p.fy[29] = force * across.y(), p.fz[29] = force * across.z();
        damping_energy += integrator::clump_motion::damped_kick(p, dt, alpha);
        integrator::clump_motion::drift(p, dt);
        const Vec3 w = p.clumps.body[0].angular_velocity;
        worst_spin_share = std::max(worst_spin_share, std::abs(w.dot(rod_axis(p.clumps.body[0]))) / w.norm());
      }
      return p.clumps.body[0].angular_velocity.norm();
    };
    double spin_damped = 0, spin_free = 0, damping = 0, damping_free = 0;
    const double damped = rocking_after(0.7, spin_damped, damping);
    const double free = rocking_after(0.0, spin_free, damping_free);
    CAPTURE(trial);
    MESSAGE("rod: spin share damped ", spin_damped, ", undamped ", spin_free, "; rocking ", damped, " against ", free,
            " rad/s undamped");
    CHECK(spin_damped < 1e-6);
    CHECK(spin_free < 1e-6);
    CHECK(damping > 0.0);
    CHECK(damped < free);
  }
}
