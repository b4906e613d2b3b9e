// SHPB checkpoint and resume: a test interrupted mid-way and resumed from its checkpoint (in a
// new SplitHopkinsonBar built the same way) ends exactly where the uninterrupted test ends.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <stdexcept>

#include <sfrcdem/io/checkpoint.hpp>
#include <sfrcdem/sfrcdem.hpp>
#include <sfrcdem/shpb/split_hopkinson_bar.hpp>

#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::shpb;
using Platen = boundary::BarInterface<contact::Linear>;
using Laws = ContactLaws<contact::Linear, contact::LinearParallelBond>;
using Sim = Simulation<Laws, integrator::VelocityVerlet, Platen, Platen>;

namespace {

/// A 6×4×4 bonded lattice (r = 1 mm) whose bonds break under the pulse, so the resumed part
/// has cracks, contacts that open and close, and platen contacts that change.
Sim breaking_lattice() {
  core::ParticleStore store;
  const double r = 1e-3, s = 2 * r;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        // Jittered by up to ±0.1 r, so contacts are oblique and bonds fail in tension and shear.
        const double h = std::sin(12.9898 * i + 78.233 * j + 37.719 * k) * 43758.5453;
        const double u = h - std::floor(h), v = 10 * h - std::floor(10 * h), w = 100 * h - std::floor(100 * h);
        store.add_ball(testing::ball({(i + 0.5) * s + 0.2 * r * (u - 0.5), (j - 1.5) * s + 0.2 * r * (v - 0.5),
                                      (k - 1.5) * s + 0.2 * r * (w - 0.5)},
                                     r, 3000.0));
      }
  contact::LinearParallelBondParams bond;
  bond.effective_modulus = 10e9;
  bond.stiffness_ratio = 1.5;
  bond.friction = 0.5;
  bond.normal_damping_ratio = 0.2;
  bond.bond_effective_modulus = 24e9;
  bond.bond_stiffness_ratio = 1.5;
  bond.bond_tensile_strength = 20e6;
  bond.bond_cohesion = 30e6;
  bond.bond_friction_angle = 30.0;
  core::GroupTable<contact::Linear, contact::LinearParallelBond> groups({"matrix"});
  groups.set_unbonded<contact::Linear>(0, 0, bond);
  groups.set_bonded<contact::LinearParallelBond>(0, 0, bond);
  contact::LinearParams platen;
  platen.effective_modulus = 10e9;
  platen.stiffness_ratio = 1.5;
  platen.friction = 0.1;
  Sim sim(std::move(store), std::move(groups), {}, Platen(platen, "incident_platen"), Platen(platen, "transmitted_platen"));
  sim.install_bonds(0.3 * r);
  return sim;
}

SplitHopkinsonBarParams setup() {
  SplitHopkinsonBarParams p;
  p.incident_bar = {210e9, 7850.0, 0.020, 1.0, 1.0};
  p.transmitted_bar = {210e9, 7850.0, 0.020, 0.6, 1.0};
  p.source.pulse = HalfSinePulse{1.5e-3, 100e-6, 0.0};
  p.specimen_area = 64e-6;
  p.static_strength = 40e6;
  return p;
}

struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

}  // namespace

TEST_CASE("an SHPB test resumed from its checkpoint ends bit for bit as the uninterrupted one") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sfrcdem_test_shpb_checkpoint";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "checkpoint.bin";
  std::filesystem::remove(file);
  ShpbRunOptions quiet;
  quiet.print_warnings = false;

  SplitHopkinsonBar<Sim> whole(setup(), breaking_lattice());
  const SplitHopkinsonResult a = whole.run(quiet);
  REQUIRE(whole.dem_steps() > 1000);
  REQUIRE(whole.specimen().cracks().size() > 10);  // the resumed part breaks bonds too
  MESSAGE("uninterrupted: " << whole.dem_steps() << " DEM steps, " << whole.specimen().cracks().size() << " cracks, peak "
                            << a.waves.three_wave.peak_stress << " Pa");

  for (std::uint64_t stop : {std::uint64_t{400}, whole.dem_steps() / 2}) {
    CAPTURE(stop);
    SplitHopkinsonBar<Sim> first(setup(), breaking_lattice());
    ShpbRunOptions opt = quiet;
    opt.checkpoint_path = file;
    opt.checkpoint_every_dem_steps = stop;
    opt.checkpoint_interval_s = 1e9;
    CHECK_THROWS_AS(first.run(
                        [&](const SplitHopkinsonBar<Sim>& x) {
                          if (x.dem_steps() == stop + 7) throw Interrupted();  // a crash after the checkpoint
                        },
                        opt),
                    Interrupted);
    SplitHopkinsonBar<Sim> resumed(setup(), breaking_lattice());
    resumed.load_checkpoint(file);
    CHECK(resumed.dem_steps() == stop);
    const SplitHopkinsonResult b = resumed.run(quiet);
    CHECK(resumed.dem_steps() == whole.dem_steps());
    CHECK(resumed.bar_steps() == whole.bar_steps());
    CHECK(b.waves.three_wave.peak_stress == a.waves.three_wave.peak_stress);
    CHECK(b.strain_rate == a.strain_rate);
    CHECK(resumed.specimen().cracks().size() == whole.specimen().cracks().size());
    CHECK(resumed.incident_gauge().history().strain == whole.incident_gauge().history().strain);
    CHECK(resumed.transmitted_gauge().history().strain == whole.transmitted_gauge().history().strain);
    REQUIRE(resumed.samples().size() == whole.samples().size());
    bool same = true;
    for (std::size_t k = 0; k < whole.samples().size(); ++k)
      same = same && resumed.samples()[k].force_incident == whole.samples()[k].force_incident &&
             resumed.samples()[k].force_transmitted == whole.samples()[k].force_transmitted;
    CHECK(same);
    CHECK(resumed.energy().residual() == whole.energy().residual());
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("an SHPB specimen alone cannot be checkpointed, and a checkpoint of another set-up is refused") {
  SplitHopkinsonBar<Sim> test(setup(), breaking_lattice());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sfrcdem_test_shpb_checkpoint2";
  std::filesystem::create_directories(dir);
  // The Simulation's own checkpoint would lose the bars: its platens refuse.
  CHECK_THROWS_WITH_AS(io::save_checkpoint(test.specimen(), dir / "sim.bin"),
                       doctest::Contains("cannot be checkpointed alone"), SimulationError);
  test.save_checkpoint(dir / "shpb.bin");
  SplitHopkinsonBarParams other = setup();
  other.time_step_safety = 0.4;  // another time step: another set-up
  SplitHopkinsonBar<Sim> different(other, breaking_lattice());
  CHECK_THROWS_WITH(different.load_checkpoint(dir / "shpb.bin"), doctest::Contains("another time step"));
  CHECK_THROWS_AS(test.load_checkpoint(dir / "missing.bin"), InputError);
  // Sealed (io/sealed_file.hpp): one flipped byte anywhere, a truncation, or a simulation
  // checkpoint in its place is refused, naming the file.
  const std::string good = [&] {
    std::ifstream in(dir / "shpb.bin", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }();
  auto refused = [&](const std::string& bytes, const std::string& why) {
    {
      std::ofstream out(dir / "bad.bin", std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    SplitHopkinsonBar<Sim> fresh(setup(), breaking_lattice());
    try {
      fresh.load_checkpoint(dir / "bad.bin");
    } catch (const InputError& e) {
      const std::string what = e.what();
      return what.find((dir / "bad.bin").string()) != std::string::npos && what.find(why) != std::string::npos;
    }
    return false;
  };
  for (const std::size_t at : {std::size_t{3}, std::size_t{40}, good.size() / 3, good.size() / 2, good.size() - 1}) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    CHECK(refused(bad, at < 8 ? "not an sfrcdem file" : "checksum mismatch"));
  }
  CHECK(refused(good.substr(0, good.size() - 100), "truncated"));
  CHECK(refused(io::seal(io::kSimulationCheckpoint, "x"), "is a simulation checkpoint file, not a shpb checkpoint file"));
  std::filesystem::remove_all(dir);
}
