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
#include <sfrcdem/engine.hpp>
#include <sfrcdem/shpb/split_hopkinson_bar.hpp>

#include "support/shpb_scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::shpb;
using Sim = testing::BondedShpbSim;
using testing::breaking_lattice;
using testing::shpb_setup;

namespace {

struct Crash : std::runtime_error {
  Crash() : std::runtime_error("crash") {}
};

}  // namespace

TEST_CASE("an SHPB test resumed from its checkpoint ends bit for bit as the uninterrupted one") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sfrcdem_test_shpb_checkpoint";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "checkpoint.bin";
  std::filesystem::remove(file);
  ShpbRunOptions quiet;
  quiet.print_warnings = false;

  SplitHopkinsonBar<Sim> whole(shpb_setup(), breaking_lattice());
  const SplitHopkinsonResult a = whole.run(quiet);
  REQUIRE(whole.dem_steps() > 1000);
  REQUIRE(whole.specimen().cracks().size() > 10);  // the resumed part breaks bonds too
  MESSAGE("uninterrupted: " << whole.dem_steps() << " DEM steps, " << whole.specimen().cracks().size() << " cracks, peak "
                            << a.waves.three_wave.peak_stress << " Pa");

  for (std::uint64_t stop : {std::uint64_t{400}, whole.dem_steps() / 2}) {
    CAPTURE(stop);
    SplitHopkinsonBar<Sim> first(shpb_setup(), breaking_lattice());
    ShpbRunOptions opt = quiet;
    opt.checkpoint_path = file;
    opt.checkpoint_every_dem_steps = stop;
    opt.checkpoint_interval_s = 1e9;
    CHECK_THROWS_AS(first.run(
                        [&](const SplitHopkinsonBar<Sim>& x) {
                          if (x.dem_steps() == stop + 7) throw Crash();  // a crash after the checkpoint
                        },
                        opt),
                    Crash);
    SplitHopkinsonBar<Sim> resumed(shpb_setup(), breaking_lattice());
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
    CHECK(resumed.history().csv() == whole.history().csv());  // the specimen history rides in the checkpoint
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("an SHPB specimen alone cannot be checkpointed, and a checkpoint of another set-up is refused") {
  SplitHopkinsonBar<Sim> test(shpb_setup(), breaking_lattice());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sfrcdem_test_shpb_checkpoint2";
  std::filesystem::create_directories(dir);
  // The Simulation's own checkpoint would lose the bars: its platens refuse.
  CHECK_THROWS_WITH_AS(io::save_checkpoint(test.specimen(), dir / "sim.bin"),
                       doctest::Contains("cannot be checkpointed alone"), SimulationError);
  test.save_checkpoint(dir / "shpb.bin");
  SplitHopkinsonBarParams other = shpb_setup();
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
    SplitHopkinsonBar<Sim> fresh(shpb_setup(), breaking_lattice());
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

TEST_CASE("an SHPB test on 1, 2 and 4 threads gives the same bits") {
  REQUIRE(core::threads_available());
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sfrcdem_test_shpb_threads.bin";
  ShpbRunOptions quiet;
  quiet.print_warnings = false;
  SplitHopkinsonBarParams setup = shpb_setup();
  setup.specimen_area = 16e-3 * 16e-3;  // 8 × 8 balls of 2 mm, inside the 20 mm bars (16 long)
  std::string reference;
  double reference_peak = 0;
  for (int threads : {1, 2, 4}) {
    CAPTURE(threads);
    SplitHopkinsonBar<Sim> test(setup, breaking_lattice(16, 8));
    test.specimen().options().threads = threads;
    CHECK(test.specimen().bond_count() > 2 * core::kChunkSize);  // several chunks: the parallel path runs
    const SplitHopkinsonResult r = test.run(quiet);
    CHECK(test.specimen().cracks().size() > 10);
    test.save_checkpoint(file);  // bars, gauges, samples and the specimen's whole state
    std::ifstream in(file, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (threads == 1) {
      reference = bytes, reference_peak = r.waves.three_wave.peak_stress;
    } else {
      CHECK(bytes == reference);
      CHECK(r.waves.three_wave.peak_stress == reference_peak);
    }
  }
  std::filesystem::remove(file);
}
