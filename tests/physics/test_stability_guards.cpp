// Stability guards (observe/stability_guard.hpp): each one stops a run that has gone wrong,
// with a message naming the particle or contact, its phase and group and the likely cause,
// and a driver's checkpoint never holds a state that failed them.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <sfrcdem/engine.hpp>

#include "support/scenes.hpp"
#include "support/shpb_scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using TwoPhase = core::GroupTable<contact::Linear>;

namespace {

contact::LinearParams soft(double modulus) {
  contact::LinearParams lp;
  lp.effective_modulus = modulus;
  lp.stiffness_ratio = 1.5;
  return lp;
}

/// Phases "matrix" and "fiber" with one linear group between all of them.
TwoPhase two_phases(const contact::LinearParams& lp) {
  TwoPhase t({"matrix", "fiber"});
  t.set_unbonded<contact::Linear>(0, 0, lp);
  t.set_unbonded<contact::Linear>(0, 1, lp);
  t.set_unbonded<contact::Linear>(1, 1, lp);
  return t;
}

/// The message of the SimulationError thrown within `steps` steps of dt, or "" if none.
template <class Sim>
std::string error_within(Sim& sim, int steps, double dt) {
  try {
    for (int s = 0; s < steps; ++s) sim.step(dt);
  } catch (const SimulationError& e) {
    return e.what();
  }
  return "";
}

shpb::ShpbRunOptions quiet_run() {
  shpb::ShpbRunOptions o;
  o.print_warnings = false;
  return o;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("guard: a NaN velocity is named with its particle and phase at the next rebuild") {
  core::ParticleStore store;
  store.add_ball(ball({0, 0, 0}, 1e-3));
  core::BallSpec f = ball({5e-3, 0, 0}, 1e-3);
  f.phase = 1;
  store.add_ball(f);
  Simulation<LinearOnly, integrator::VelocityVerlet> sim(std::move(store), two_phases(soft(1e8)), {});
  const double dt = 1e-7;
  sim.run(5, dt);
  sim.particles().vy[1] = std::numeric_limits<double>::quiet_NaN();
  const std::string m = error_within(sim, 10, dt);
  MESSAGE(m);
  CHECK(has(m, "particle 1 (phase fiber)"));
  CHECK(has(m, "velocity is not finite"));
  CHECK(has(m, "time step 1e-07 s"));  // the likely cause is stated with the numbers
}

TEST_CASE("guard: a contact pushed through more than half a radius stops the run, naming both balls and the group") {
  core::ParticleStore store;
  store.add_ball(ball({0, 0, 0}, 1e-3, 2500, {20, 0, 0}));
  core::BallSpec f = ball({2.2e-3, 0, 0}, 1e-3, 2500, {-20, 0, 0});
  f.phase = 1;
  store.add_ball(f);
  // 1 MPa: far too soft for 40 m/s, the balls interpenetrate; without the guard they would
  // pass through each other.
  Simulation<LinearOnly, integrator::VelocityVerlet> sim(std::move(store), two_phases(soft(1e6)), {});
  sim.options().skin = 0.2e-3;  // rebuilds as the balls close
  const double dt = 2e-7;
  const std::string m = error_within(sim, 2000, dt);
  MESSAGE(m);
  CHECK(has(m, "contact of particle 0 (phase matrix) and particle 1 (phase fiber), group"));
  CHECK(has(m, "of the smaller radius (limit 0.5)"));
  // With the guard off the same run goes on (the test can fail).
  core::ParticleStore again;
  again.add_ball(ball({0, 0, 0}, 1e-3, 2500, {20, 0, 0}));
  again.add_ball(ball({2.2e-3, 0, 0}, 1e-3, 2500, {-20, 0, 0}));
  Simulation<LinearOnly, integrator::VelocityVerlet> off(std::move(again), two_phases(soft(1e6)), {});
  off.options().skin = 0.2e-3;
  off.options().guards.max_overlap_fraction = 0;
  CHECK(error_within(off, 2000, dt).empty());
}

TEST_CASE("guard: a particle outside the domain box stops the run") {
  core::ParticleStore store;
  store.add_ball(ball({0, 0, 0}, 1e-3));
  store.add_ball(ball({0, 0, 3e-3}, 1e-3, 2500, {0, 0, 50}));
  Simulation<LinearOnly, integrator::VelocityVerlet> sim(std::move(store), linear_table(soft(1e8)), {});
  sim.options().guards.domain_min = Vec3::Constant(-0.01);
  sim.options().guards.domain_max = Vec3::Constant(0.01);
  const double dt = 1e-6;
  const std::string m = error_within(sim, 1000, dt);  // 50 m/s leaves the 10 mm box in 0.2 ms
  MESSAGE(m);
  CHECK(has(m, "particle 1 (phase ball) left the domain"));
  CHECK(has(m, "with speed 50 m/s"));
}

TEST_CASE("guard: an unstable time step is caught by its energy growth before anything is NaN") {
  // A bonded 4 x 3 x 3 block with small random velocities, its bonds unbreakable: with the
  // time-step check off and dt = 4 x the critical step, central differences amplify the
  // highest modes (at 2.5 x they grow too slowly to move a particle half a skin in 5000 steps); kinetic energy soon exceeds all the energy the block was given.
  using Laws = ContactLaws<contact::Linear, contact::LinearParallelBond>;
  auto block = [] {
    core::ParticleStore store;
    int n = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k, ++n) {
          const double h = std::sin(12.9898 * n) * 43758.5453, u = h - std::floor(h);
          store.add_ball(ball({i * 2e-3, j * 2e-3, k * 2e-3}, 1e-3, 2500, {0.01 * (u - 0.5), 0.01 * (0.5 - u), 0.0}));
        }
    contact::LinearParallelBondParams bond;
    bond.effective_modulus = 1e9;
    bond.stiffness_ratio = 1.5;
    bond.bond_effective_modulus = 1e9;
    bond.bond_stiffness_ratio = 1.5;
    bond.bond_tensile_strength = 1e15;
    bond.bond_cohesion = 1e15;
    core::GroupTable<contact::Linear, contact::LinearParallelBond> groups({"matrix"});
    groups.set_unbonded<contact::Linear>(0, 0, bond);
    groups.set_bonded<contact::LinearParallelBond>(0, 0, bond);
    Simulation<Laws, integrator::VelocityVerlet> sim(std::move(store), std::move(groups), {});
    sim.install_bonds(1e-5);
    sim.options().check_time_step = false;
    return sim;
  };
  auto unstable = block();
  const double dt = 4.0 * unstable.critical_time_step().critical;
  const std::string m = error_within(unstable, 5000, dt);
  MESSAGE(m);
  CHECK(has(m, "the integration is creating energy"));
  CHECK(has(m, "x the work put in"));
  CHECK(has(m, "set by particle"));
  // The same block at a stable step runs on.
  auto stable = block();
  CHECK(error_within(stable, 5000, 0.5 * stable.critical_time_step().critical).empty());
}

TEST_CASE("guard: an SHPB run gone bad stops, names the last good checkpoint, and that checkpoint resumes") {
  using Bar = shpb::SplitHopkinsonBar<BondedShpbSim>;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sfrcdem_test_guards";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "checkpoint.bin";
  shpb::ShpbRunOptions opt;
  opt.print_warnings = false;
  Bar whole(shpb_setup(), breaking_lattice());
  const shpb::SplitHopkinsonResult a = whole.run(opt);

  opt.checkpoint_path = file;
  opt.checkpoint_every_dem_steps = 200;
  opt.checkpoint_interval_s = 1e9;
  Bar bad(shpb_setup(), breaking_lattice());
  std::string m;
  try {
    bad.run([](const Bar& x) {
      // A corrupted state (as a NaN input or a bug would leave) after the checkpoint of step 400.
      if (x.dem_steps() == 450) const_cast<Bar&>(x).specimen().particles().vx[17] = std::numeric_limits<double>::quiet_NaN();
    }, opt);
  } catch (const SimulationError& e) {
    m = e.what();
  }
  MESSAGE(m);
  CHECK(has(m, "particle 17 (phase matrix)"));
  CHECK(has(m, "the last good state is in " + file.string() + " (DEM step 400)"));
  Bar resumed(shpb_setup(), breaking_lattice());
  resumed.load_checkpoint(file);
  CHECK(resumed.dem_steps() == 400);
  const shpb::SplitHopkinsonResult b = resumed.run(quiet_run());
  CHECK(b.waves.three_wave.peak_stress == a.waves.three_wave.peak_stress);
  std::filesystem::remove_all(dir);
}
