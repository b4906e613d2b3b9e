// Same input → same output, bit for bit; a checkpointed run resumes bit for bit.
#include <doctest/doctest.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <filesystem>
#include <random>

#include "sfrcdem/io/checkpoint.hpp"
#include "support/approx.hpp"
#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;

namespace {

using Laws = ContactLaws<contact::Linear, contact::LinearParallelBond>;
using Floor = boundary::PlaneWall<contact::Linear>;
using Sim = Simulation<Laws, integrator::CentralDifference, boundary::Gravity, Floor>;

/// The scene's laws, floor and bonds around a set of particles.
Sim bonded_on_floor(core::ParticleStore store, double bond_strength_scale = 1.0) {
  contact::LinearParams lin;
  lin.normal_stiffness = 2e4;
  lin.shear_stiffness = 1e4;
  lin.friction = 0.5;
  lin.normal_damping_ratio = 0.1;
  contact::LinearParallelBondParams bond;
  static_cast<contact::LinearParams&>(bond) = lin;
  bond.bond_normal_stiffness = 2e9;
  bond.bond_shear_stiffness = 1e9;
  bond.bond_tensile_strength = 2e4 * bond_strength_scale;
  bond.bond_cohesion = 4e4 * bond_strength_scale;
  core::GroupTable<contact::Linear, contact::LinearParallelBond> table({"ball"});
  table.set_unbonded<contact::Linear>(0, 0, lin);
  table.set_bonded<contact::LinearParallelBond>(0, 0, bond);
  Sim sim(std::move(store), std::move(table), integrator::CentralDifference{0.1}, boundary::Gravity{},
          Floor(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, lin, "floor"));
  sim.install_bonds(0.2e-3);
  // Soft balls that pile up deep into each other: bit-for-bit reproducibility is the point.
  sim.options().guards.max_overlap_fraction = 0;
  return sim;
}

void add_spinning_clump(core::ParticleStore& store, std::mt19937_64& rng, Vec3 position) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<core::Pebble> pebbles = {{Vec3::Zero(), 0.8e-3}, {Vec3(0.9e-3, 0, 0), 0.6e-3}};
  const core::ClumpTemplate t = core::make_clump_template(pebbles, 2600);
  const Quat q = Quat(1.0 + u(rng), u(rng), u(rng), u(rng)).normalized();  // seeded, not Eigen's rand()
  store.add_clump(t, position, q, 0, Vec3::Zero(), Vec3(0, 30, 0));
}

/// A bonded, frictional, damped heap of balls and clumps falling on a floor; bonds break.
Sim make_scene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  core::ParticleStore store;
  for (int i = 0; i < 120; ++i)
    store.add_ball(ball(Vec3(3e-3 * u(rng), 3e-3 * u(rng), 4e-3 + 3e-3 * u(rng)), 0.5e-3 * (1.4 + 0.3 * u(rng)), 2500,
                        0.1 * Vec3(u(rng), u(rng), u(rng))));
  add_spinning_clump(store, rng, Vec3(0, 0, 9e-3));
  return bonded_on_floor(std::move(store));
}

/// A jittered bonded block of side³ balls (r ≈ 0.5 mm) thrown at the floor with a clump on
/// top: it stays in one piece long enough to keep thousands of contacts while bonds break.
Sim make_block(std::uint64_t seed, int side) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  core::ParticleStore store;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k)
        store.add_ball(ball(Vec3(1e-3 * (i + 0.05 * u(rng)), 1e-3 * (j + 0.05 * u(rng)), 0.6e-3 + 1e-3 * (k + 0.05 * u(rng))),
                            0.5e-3 * (1.0 + 0.05 * u(rng)), 2500, Vec3(0.2 * u(rng), 0.2 * u(rng), -2.0 + 0.2 * u(rng))));
  add_spinning_clump(store, rng, Vec3(0.5e-3 * side, 0.5e-3 * side, 1e-3 * side + 1.5e-3));
  return bonded_on_floor(std::move(store), 10.0);
}

bool same_bits(const core::Column& a, const core::Column& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
bool same_state(const Sim& a, const Sim& b) {
  const auto &p = a.particles(), &q = b.particles();
  return same_bits(p.x, q.x) && same_bits(p.y, q.y) && same_bits(p.z, q.z) && same_bits(p.vx, q.vx) &&
         same_bits(p.vz, q.vz) && same_bits(p.wy, q.wy) && a.contact_count() == b.contact_count() &&
         a.bond_count() == b.bond_count() && a.cracks().size() == b.cracks().size() &&
         a.energy().slip == b.energy().slip && a.energy().dashpot == b.energy().dashpot &&
         a.energy().local_damping == b.energy().local_damping;
}

}  // namespace

TEST_CASE("the same seed gives the same run, bit for bit; another seed differs") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Sim a = make_scene(seed), b = make_scene(seed), c = make_scene(seed + 100);
    for (int s = 0; s < 3000; ++s) a.step(1e-6), b.step(1e-6), c.step(1e-6);
    CHECK(a.cracks().size() > 0);
    CHECK(same_state(a, b));
    CHECK_FALSE(same_state(a, c));
  }
}

TEST_CASE("a run checkpointed midway and resumed is identical to the uninterrupted run") {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sfrcdem_test_checkpoint.bin";
  for (std::uint64_t seed : {4u, 5u}) {
    Sim a = make_scene(seed);
    for (int s = 0; s < 1500; ++s) a.step(1e-6);
    io::save_checkpoint(a, file);
    for (int s = 0; s < 1500; ++s) a.step(1e-6);

    Sim b = make_scene(seed);  // same set-up, then the saved state
    io::load_checkpoint(b, file);
    CHECK(b.step_count() == 1500);
    for (int s = 0; s < 1500; ++s) b.step(1e-6);
    CHECK(a.cracks().size() > 0);
    CHECK(same_state(a, b));
    CHECK(a.time() == b.time());
  }
  // A checkpoint of another simulation type is refused with a clear message.
  Simulation<LinearOnly, integrator::VelocityVerlet> other(core::ParticleStore{}, linear_table({}), {});
  CHECK_THROWS_WITH_AS(io::load_checkpoint(other, file), doctest::Contains("expected section"), InputError);
  std::filesystem::remove(file);
}

namespace {
std::string file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("a resumed run re-sorts its contacts on the same steps as the uninterrupted one") {
  // The bonded block breaks and scatters after the checkpoint, so its lists are put back in
  // particle order there; the decision reads the list alone, so both runs agree bit for bit.
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sfrcdem_test_resort.bin";
  Sim a = make_block(6, 11);
  for (int s = 0; s < 400; ++s) a.step(1e-6);
  io::save_checkpoint(a, file);
  const std::uint64_t sorts_before = a.contact_sorts();
  for (int s = 0; s < 1600; ++s) a.step(1e-6);
  Sim b = make_block(6, 11);
  io::load_checkpoint(b, file);
  for (int s = 0; s < 1600; ++s) b.step(1e-6);
  CHECK(a.contact_sorts() > sorts_before);
  CHECK(b.contact_sorts() == a.contact_sorts() - sorts_before);
  CHECK(same_state(a, b));
  io::save_checkpoint(b, file);
  const std::string resumed = file_bytes(file);
  io::save_checkpoint(a, file);
  CHECK(file_bytes(file) == resumed);
  std::filesystem::remove(file);
}

TEST_CASE("1, 2 and 4 threads give the same run, bit for bit (state, bonds, cracks, energy)") {
  REQUIRE(core::threads_available());  // built without OpenMP this test could not fail
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sfrcdem_test_threads.bin";
  for (std::uint64_t seed : {6u, 7u}) {
    CAPTURE(seed);
    std::string reference;
    for (int threads : {1, 2, 4}) {
      CAPTURE(threads);
      Sim sim = make_block(seed, 11);
      sim.options().threads = threads;
      for (int s = 0; s < 2000; ++s) sim.step(1e-6);
      // Several chunks of contacts and of particles, so the parallel paths really run.
      CHECK(sim.contact_count() > 2 * core::kChunkSize);
      CHECK(sim.particles().size() > core::kChunkSize);
      CHECK(sim.cracks().size() > 50);
      CHECK(sim.contact_sorts() > 0);  // the contact lists were re-sorted during the run
      io::save_checkpoint(sim, file);  // every column, contact state, crack, tally and the step count
      if (threads == 1) reference = file_bytes(file);
      else CHECK(file_bytes(file) == reference);
    }
  }
  std::filesystem::remove(file);
}

TEST_CASE("a floor with thousands of contacts, gravity and the list check give the same bits on 1, 2 and 4 threads") {
  // The wall's contact loop, gravity and the neighbour-list check run over particle chunks on
  // several threads only above a few hundred candidates: a 60 x 60 layer of balls dropped on
  // the floor, pressed into it and sliding (3,600 candidates over four chunks), takes them.
  REQUIRE(core::threads_available());
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sfrcdem_test_floor_threads.bin";
  std::string reference;
  Vec3 reference_force = Vec3::Zero();
  for (int threads : {1, 2, 4}) {
    CAPTURE(threads);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    core::ParticleStore store;
    for (int i = 0; i < 60; ++i)
      for (int j = 0; j < 60; ++j)
        store.add_ball(ball(Vec3(1.02e-3 * i, 1.02e-3 * j, 0.497e-3 + 0.002e-3 * u(rng)), 0.5e-3, 2500,
                            Vec3(0.1 * u(rng), 0.1 * u(rng), -0.1 + 0.05 * u(rng))));
    contact::LinearParams lin;
    lin.normal_stiffness = 20;  // soft: a contact lasts ~0.8 ms, the whole run
    lin.shear_stiffness = 10;
    lin.friction = 0.5;
    lin.normal_damping_ratio = 0.3;
    core::GroupTable<contact::Linear, contact::LinearParallelBond> table({"ball"});
    table.set_unbonded<contact::Linear>(0, 0, lin);
    Sim sim(std::move(store), std::move(table), integrator::CentralDifference{0.1}, boundary::Gravity{},
            Floor(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, lin, "floor"));
    sim.options().threads = threads;
    for (int s = 0; s < 300; ++s) sim.step(1e-6);
    const auto& floor = sim.boundary<Floor>();
    CHECK(floor.contact_count() > 2000);  // most of the layer presses on the floor
    CHECK(sim.particles().size() > 3 * core::kChunkSize);
    CHECK(sim.neighbors().builds() > 1);  // the list check ran and asked for a rebuild
    CHECK(floor.force().z() < 0);        // the balls push the floor down
    io::save_checkpoint(sim, file);
    const std::string bytes = file_bytes(file);
    if (threads == 1) reference = bytes, reference_force = floor.force();
    else {
      CHECK(bytes == reference);  // every column, the floor's contact states and tally, the energy
      CHECK(floor.force() == reference_force);
    }
  }
  std::filesystem::remove(file);
}

TEST_CASE("two runs of the same scene write the same checkpoint bytes (no uninitialised padding)") {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sfrcdem_test_padding.bin";
  std::string first;
  for (int run = 0; run < 2; ++run) {
    Sim sim = make_scene(8);
    for (int s = 0; s < 500; ++s) sim.step(1e-6);
    REQUIRE(sim.cracks().size() > 0);
    io::save_checkpoint(sim, file);
    if (run == 0) first = file_bytes(file);
    else CHECK(file_bytes(file) == first);
  }
  std::filesystem::remove(file);
}

TEST_CASE("timing the phases of a step changes no bit; the phases cover the step and add up") {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sfrcdem_test_phase_times.bin";
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    std::string untimed;
    for (bool timed : {false, true}) {
      Sim sim = make_block(6, 11);
      sim.options().threads = threads;
      sim.options().time_phases = timed;
      for (int s = 0; s < 50; ++s) sim.step(1e-6);
      sim.reset_phase_times();
      const auto start = std::chrono::steady_clock::now();
      for (int s = 0; s < 300; ++s) sim.step(1e-6);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double stepping = sim.phase_times().total();
      sim.run(20, 1e-6, [](const Sim& s) { (void)s.energy(); });
      io::save_checkpoint(sim, file);
      const observe::PhaseTimes& t = sim.phase_times();
      if (!timed) {
        untimed = file_bytes(file);
        CHECK(t.steps == 0);
        CHECK(t.total() == 0.0);
        continue;
      }
      CHECK(file_bytes(file) == untimed);
      CHECK(t.steps == 320);
      for (double s : t.seconds) CHECK(s >= 0.0);
      REQUIRE(t.law_names.size() == 2);
      CHECK(t.law_names[1] == "linear_parallel_bond");
      CHECK(t.law_seconds[0] + t.law_seconds[1] == sfrcdem::testing::rel(t.seconds[observe::PhaseTimes::forces]));
      CHECK(t.seconds[observe::PhaseTimes::forces] > 0.0);
      CHECK(t.seconds[observe::PhaseTimes::integrate] > 0.0);
      CHECK(t.seconds[observe::PhaseTimes::observers] > 0.0);
      // The laps tile each step: the 300 steps' phases lie within the wall time around them and
      // cover most of it (outside the laps: a branch and a thread-count read per step).
      CHECK(stepping > 0.8 * wall);
      CHECK(stepping <= wall);
    }
  }
  std::filesystem::remove(file);
}
