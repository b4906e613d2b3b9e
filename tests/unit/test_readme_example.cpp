// The README's C++ example, kept compiling and correct.
#include <doctest/doctest.h>

#include <sfrcdem/sfrcdem.hpp>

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
  sim.run(20000, 1e-6);
  const auto e = sim.energy();
  CHECK(e.body_work > 0);
  CHECK(std::abs(e.residual()) < 1e-3 * e.input());
}
