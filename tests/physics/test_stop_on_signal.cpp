// Stop requests (core/stop_request.hpp) and atomic checkpoints: a run sent SIGTERM writes its
// checkpoint at the next step boundary and stops with Interrupted; resumed from it, it ends bit
// for bit where the uninterrupted run ends (SHPB and uniaxial compression). A SIGKILL in the
// middle of a checkpoint write leaves the previous checkpoint whole.
#include <doctest/doctest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include <sfrcdem/core/stop_request.hpp>
#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/group_table_json.hpp>
#include <sfrcdem/io/sealed_file.hpp>
#include <sfrcdem/lab/calibration.hpp>
#include <sfrcdem/lab/uniaxial_compression.hpp>
#include <sfrcdem/specimen/builder.hpp>

#include "support/shpb_scenes.hpp"

using namespace sfrcdem;
using Sim = testing::BondedShpbSim;
using Bar = shpb::SplitHopkinsonBar<Sim>;

namespace {

std::filesystem::path fresh_dir(const char* name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

shpb::ShpbRunOptions quiet() {
  shpb::ShpbRunOptions o;
  o.print_warnings = false;
  return o;
}

}  // namespace

TEST_CASE("SHPB: SIGTERM writes a checkpoint at the next step and the resumed run ends as the uninterrupted one") {
  const std::filesystem::path dir = fresh_dir("sfrcdem_test_stop_shpb");
  const std::filesystem::path file = dir / "checkpoint.bin";
  Bar whole(testing::shpb_setup(), testing::breaking_lattice());
  const shpb::SplitHopkinsonResult a = whole.run(quiet());
  REQUIRE(whole.dem_steps() > 1000);

  core::clear_stop_request();
  const std::uint64_t at = whole.dem_steps() / 3;
  Bar first(testing::shpb_setup(), testing::breaking_lattice());
  shpb::ShpbRunOptions opt = quiet();
  opt.checkpoint_path = file;
  opt.checkpoint_interval_s = 1e9;  // only the stop request writes one
  std::string message;
  int signal_number = 0;
  struct sigaction before {};
  sigaction(SIGTERM, nullptr, &before);
  {
    const core::StopOnSignal handlers;
    try {
      first.run([&](const Bar& x) { if (x.dem_steps() == at) std::raise(SIGTERM); }, opt);
    } catch (const Interrupted& e) {
      message = e.what();
      signal_number = e.signal_number();
    }
  }
  core::clear_stop_request();
  MESSAGE(message);
  CHECK(signal_number == SIGTERM);
  CHECK(message.find("SIGTERM") != std::string::npos);
  CHECK(message.find(file.string()) != std::string::npos);
  REQUIRE(std::filesystem::exists(file));
  // The handler is gone: SIGTERM is back to what it was before (doctest's crash reporter).
  struct sigaction now {};
  sigaction(SIGTERM, nullptr, &now);
  const bool restored = now.sa_handler == before.sa_handler;
  CHECK(restored);

  Bar resumed(testing::shpb_setup(), testing::breaking_lattice());
  resumed.load_checkpoint(file);
  CHECK(resumed.dem_steps() == at);  // stopped at the step boundary right after the signal
  const shpb::SplitHopkinsonResult b = resumed.run(quiet());
  CHECK(resumed.bar_steps() == whole.bar_steps());
  CHECK(b.waves.three_wave.peak_stress == a.waves.three_wave.peak_stress);
  CHECK(b.strain_rate == a.strain_rate);
  CHECK(resumed.specimen().cracks().size() == whole.specimen().cracks().size());
  CHECK(resumed.transmitted_gauge().history().strain == whole.transmitted_gauge().history().strain);
  CHECK(resumed.energy().residual() == whole.energy().residual());
  std::filesystem::remove_all(dir);
}

TEST_CASE("SHPB: a stop request without a checkpoint file says that nothing was saved") {
  core::clear_stop_request();
  Bar test(testing::shpb_setup(), testing::breaking_lattice());
  const core::StopOnSignal handlers;
  CHECK_THROWS_WITH_AS(test.run([](const Bar& x) { if (x.dem_steps() == 10) std::raise(SIGINT); }, quiet()),
                       doctest::Contains("stopped by SIGINT"), Interrupted);
  core::clear_stop_request();
}

TEST_CASE("compression: SIGTERM from another thread mid-run, then --resume, gives the uninterrupted curve") {
  const specimen::Specimen s = specimen::build_specimen(specimen::spec_from_json(io::Json::parse(R"({
    "seed": 3,
    "domain": {"shape": "box", "size": [0.008, 0.008, 0.016]},
    "aggregate": {"volume_fraction": 0.0},
    "fiber": {"volume_fraction": 0.0},
    "matrix": {"target_porosity": 0.42}
  })")));
  const specimen::SpecimenGroups weak = lab::scale_group_strengths(io::study_group_table(), {"matrix-matrix"}, 0.1);
  lab::UniaxialCompressionParams p;
  p.platen_speed = 0.4;
  p.record_interval = 25;
  p.relax_steps = 500;
  const lab::UniaxialCompressionResult whole = lab::uniaxial_compression(s, weak, p);
  REQUIRE(whole.stop_reason == "post_peak");

  const std::filesystem::path dir = fresh_dir("sfrcdem_test_stop_compression");
  const std::filesystem::path file = dir / "checkpoint.bin";
  lab::CompressionRunOptions opt;
  opt.checkpoint_path = file;
  opt.checkpoint_interval_s = 1e9;
  core::clear_stop_request();
  lab::UniaxialCompression first(s, weak, p);
  std::string message;
  {
    const core::StopOnSignal handlers;
    // A real signal at an arbitrary step: a third of the uninterrupted run's wall time.
    std::thread sender([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(0.35 * whole.wall_seconds));
      ::kill(::getpid(), SIGTERM);
    });
    try {
      first.run(opt);
    } catch (const Interrupted& e) {
      message = e.what();
    }
    sender.join();
  }
  core::clear_stop_request();
  MESSAGE(message);
  REQUIRE(message.find("checkpoint written to") != std::string::npos);
  lab::UniaxialCompression resumed(s, weak, p);
  resumed.load_checkpoint(file);
  CHECK(resumed.steps_run() > 0);
  CHECK(resumed.steps_run() < whole.steps + whole.relax_steps);
  const lab::UniaxialCompressionResult b = resumed.run();
  CHECK(b.ucs == whole.ucs);
  CHECK(b.strain_at_peak == whole.strain_at_peak);
  CHECK(b.youngs_modulus == whole.youngs_modulus);
  CHECK(b.steps == whole.steps);
  REQUIRE(b.samples.size() == whole.samples.size());
  bool same = true;
  for (std::size_t k = 0; k < b.samples.size(); ++k)
    same = same && b.samples[k].axial_stress == whole.samples[k].axial_stress &&
           b.samples[k].lateral_strain == whole.samples[k].lateral_strain && b.samples[k].cracks == whole.samples[k].cracks;
  CHECK(same);
  CHECK(b.energy.residual() == whole.energy.residual());
  // The specimen history (energies, cracks by mode) rides in the checkpoint: the same file.
  CHECK(b.history.rows() == whole.history.rows());
  CHECK(b.history.csv() == whole.history.csv());
  // A checkpoint of another test set-up is refused by name.
  lab::UniaxialCompressionParams faster = p;
  faster.platen_speed = 0.5;
  lab::UniaxialCompression other(s, weak, faster);
  CHECK_THROWS_WITH(other.load_checkpoint(file), doctest::Contains("other parameters"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("a SIGKILL in the middle of a checkpoint write leaves the previous checkpoint whole") {
  const std::filesystem::path dir = fresh_dir("sfrcdem_test_stop_sigkill");
  const std::filesystem::path file = dir / "checkpoint.bin";
  // 8 MB payloads of one repeated byte, a different byte each write: a file that mixed two
  // writes, or a truncated one, fails the seal.
  io::write_file_atomically(file, io::seal(io::kSimulationCheckpoint, std::string(8 << 20, 'a')));
  std::mt19937 rng(7);
  int killed_mid_write = 0;
  for (int round = 0; round < 12; ++round) {
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      try {
        for (char c = 'b';; c = c == 'z' ? 'b' : static_cast<char>(c + 1))
          io::write_file_atomically(file, io::seal(io::kSimulationCheckpoint, std::string(8 << 20, c)));
      } catch (...) {
        ::_exit(3);
      }
    }
    // Kill once the child is writing (its temporary file exists), at a random point of that
    // write or a later one: on a loaded machine a fixed delay can end before the child has run.
    const std::string tmp = file.string() + ".tmp." + std::to_string(child);
    for (int wait = 0; wait < 20000 && !std::filesystem::exists(tmp); ++wait)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 40));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    CHECK(WIFSIGNALED(status));
    if (std::filesystem::exists(tmp)) ++killed_mid_write, std::filesystem::remove(tmp);
    const std::string payload = io::read_sealed_file(io::kSimulationCheckpoint, file);  // throws if torn
    CHECK(payload.size() == (8u << 20));
    CHECK(payload.find_first_not_of(payload[0]) == std::string::npos);
  }
  MESSAGE(killed_mid_write << " of 12 kills landed in the middle of a write");
  CHECK(killed_mid_write > 0);  // the test did exercise a torn write
  std::filesystem::remove_all(dir);
}
