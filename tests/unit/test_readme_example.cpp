// The README's C++ example, kept compiling and correct.
#include <doctest/doctest.h>

#include <sfrcdem/sfrcdem.hpp>

#include "support/transition_bound.hpp"

using namespace sfrcdem;

TEST_CASE("README example: ten balls dropped on a floor; the ledger closes") {
  core::ParticleStore balls;
  for (int k = 0; k < 10; ++k) {
    core::BallSpec b;
    b.position = Vec3(0, 0, 0.001 + 0.0025 * k);
    b.radius = 0.001;
    b.density = 2500;
    balls.add_ball(b);
  }
  contact::LinearParams law;
  law.effective_modulus = 1e8;
  law.stiffness_ratio = 1.5;
  law.friction = 0.5;
  law.normal_damping_ratio = 0.2;
  core::GroupTable<contact::Linear> groups({"ball"});
  groups.set_unbonded<contact::Linear>(0, 0, law);
  using Floor = boundary::PlaneWall<contact::Linear>;
  Simulation<ContactLaws<contact::Linear>, integrator::VelocityVerlet, boundary::Gravity, Floor> sim(
      std::move(balls), std::move(groups), integrator::VelocityVerlet{}, boundary::Gravity{},
      Floor(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, law, "floor"));
  // (The README runs sim.run(20000, 1e-6); the same run, observed.)
  testing::EngineOnsetCount onsets;  // balls touching and parting: they bound E_transition
  const auto observe = [&](const auto& s) {
    const Floor& floor = s.template boundary<Floor>();
    onsets.contacts<contact::Linear>(s);
    onsets.wall(floor.name(), floor.shape(), law, floor.velocity(), s.particles());
    onsets.end_observation(s.particles(), 1e-6);
  };
  observe(sim);
  sim.run(20000, 1e-6, observe);
  const auto e = sim.energy();
  CHECK(e.body_work > 0);
  CHECK(std::abs(e.residual()) < 1e-3 * e.input());
  // The term that closes the balance: each onset or release books at most 2κ|Δd|²
  // (tests/support/transition_bound.hpp).
  MESSAGE("README: transition " << e.transition << " J, bound " << onsets.bound() << " J (" << onsets.events()
                                << " onsets/releases, max |dd| " << onsets.largest_increment() << " m) of "
                                << e.input() << " J put in");
  CHECK(onsets.events() >= 2);
  CHECK(std::abs(e.transition) <= onsets.bound());
}
