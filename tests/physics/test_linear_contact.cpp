// The linear law inside the engine against the analytic answers of MODEL.md §1.6.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

namespace {

struct ImpactResult {
  double restitution, dashpot_energy, initial_kinetic_relative, contact_time;
};

/// Head-on impact of balls R = 1 mm and 2 mm (ρ = 2500) with E* = 1 GPa, closing speed v.
template <class Integ>
ImpactResult head_on_impact(double beta, Integ integrator) {
  contact::LinearParams lp;
  lp.effective_modulus = 1e9;
  lp.stiffness_ratio = 2.0;
  lp.normal_damping_ratio = beta;
  core::ParticleStore store;
  const double v = 0.1;
  store.add_ball(ball({0, 0, 0}, 1e-3, 2500, {v / 2, 0, 0}));
  store.add_ball(ball({3e-3 + 1e-6, 0, 0}, 2e-3, 2500, {-v / 2, 0, 0}));
  const double m1 = store.mass[0], m2 = store.mass[1], mc = m1 * m2 / (m1 + m2);
  const double kn = std::numbers::pi * 1e-6 * 1e9 / 3e-3;
  const double tc = std::numbers::pi / std::sqrt(kn / mc);
  Simulation<LinearOnly, Integ> sim(std::move(store), linear_table(lp), integrator);
  const double dt = tc / 400;
  const double p0 = m1 * v / 2 - m2 * v / 2;
  double first_touch = -1, last_touch = -1;
  for (int s = 0; s < 4000; ++s) {
    sim.step(dt);
    if (sim.contact_count() > 0) {
      if (first_touch < 0) first_touch = sim.time();
      last_touch = sim.time();
    }
  }
  const auto& p = sim.particles();
  const double v_rel_out = p.vx[1] - p.vx[0];
  const double p1 = m1 * p.vx[0] + m2 * p.vx[1];
  CHECK(std::abs(p1 - p0) < 1e-15);
  const auto e = sim.energy();
  return {v_rel_out / v, e.dashpot / (0.5 * mc * v * v), 0.0, last_touch - first_touch + dt};
}

}  // namespace

TEST_CASE("two-ball normal impact: restitution and dashpot energy (MODEL.md §1.6.2)") {
  for (const double beta : {0.0, 0.05, 0.1, 0.2, 0.5}) {
    CAPTURE(beta);
    const double expected = std::exp(-std::numbers::pi * beta / std::sqrt(1 - beta * beta));
    const ImpactResult r = head_on_impact(beta, integrator::VelocityVerlet{});
    CHECK(r.restitution == doctest::Approx(expected).epsilon(0.01));
    if (beta > 0) CHECK(r.dashpot_energy == doctest::Approx(1 - expected * expected).epsilon(0.01));
    const ImpactResult c = head_on_impact(beta, integrator::CentralDifference{0.0});
    CHECK(c.restitution == doctest::Approx(expected).epsilon(0.01));
  }
}

TEST_CASE("contact duration of an undamped impact is pi/omega") {
  const ImpactResult r = head_on_impact(0.0, integrator::VelocityVerlet{});
  CHECK(r.contact_time == doctest::Approx(9.366e-6).epsilon(0.01));
}

TEST_CASE("ball resting on a wall under gravity: overlap = m g / kn") {
  contact::LinearParams lp;
  lp.normal_stiffness = 1e5;
  lp.shear_stiffness = 1e5;
  lp.normal_damping_ratio = 0.3;
  for (const double radius : {0.5e-3, 1e-3, 3e-3}) {
    CAPTURE(radius);
    core::ParticleStore store;
    store.add_ball(ball({0, 0, radius}, radius));
    const double m = store.mass[0];
    using W = boundary::PlaneWall<contact::Linear>;
    Simulation<LinearOnly, integrator::CentralDifference, boundary::Gravity, W> sim(
        std::move(store), linear_table(lp), integrator::CentralDifference{0.7}, boundary::Gravity{},
        W(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, lp, "floor"));
    const double dt = 0.1 * std::sqrt(m / 1e5);
    sim.run(20000, dt);
    const double overlap = radius - sim.particles().z[0];
    CHECK(overlap == doctest::Approx(m * 9.81 / 1e5).epsilon(1e-3));
    CHECK(sim.boundary<W>().force().z() == doctest::Approx(-m * 9.81).epsilon(1e-3));
  }
}
