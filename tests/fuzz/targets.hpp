#pragma once
// The fuzz targets of every reader (docs/reliability.md, "Fuzzing"), defined once and shared by
// the libFuzzer programs (tests/fuzz/fuzz_<target>.cpp, built with -DSFRCDEM_FUZZ=ON and clang)
// and by the replay test of the default suite (tests/unit/test_fuzz_replay.cpp), which runs
// every file of tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/ through them.
//
// The contract every target checks: any input either is accepted or is refused with one of the
// documented exception types, sfrcdem::InputError (bad input) or sfrcdem::SimulationError (a
// state that cannot be run), with a non-empty message. Anything else is a finding: a crash, an
// abort, a sanitizer report, a hang, a huge allocation, or any other exception escaping the
// reader (nlohmann::json's own exceptions, std::out_of_range, std::bad_alloc, ...). A target
// also checks what it can about an accepted input (it round-trips, a loaded state can be used),
// and throws fuzz::Finding when that fails.
//
// Text targets take the bytes as JSON text; bytes that are not JSON are skipped (the JSON
// parser is nlohmann's, not ours; the config and file readers that parse text themselves are
// fuzzed on the file). Binary targets take the bytes *behind* the seal (io/sealed_file.hpp):
// they seal the fuzzer's bytes first, so the payload parsers are exercised, not the checksum;
// the `sealed_file` target fuzzes the seal itself.
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

#include <sfrcdem/shpb/bar_interface.hpp>
#include <sfrcdem/boundary/wall.hpp>
#include <sfrcdem/core/error.hpp>
#include <sfrcdem/io/checkpoint.hpp>
#include <sfrcdem/io/group_table_json.hpp>
#include <sfrcdem/io/json_params.hpp>
#include <sfrcdem/io/sealed_file.hpp>
#include <sfrcdem/io/shpb_config_json.hpp>
#include <sfrcdem/io/specimen_spec_json.hpp>
#include <sfrcdem/io/trial_log.hpp>
#include <sfrcdem/lab/fiber_tension.hpp>
#include <sfrcdem/lab/pullout.hpp>
#include <sfrcdem/io/static_strength_json.hpp>
#include <sfrcdem/lab/uniaxial_compression.hpp>
#include <sfrcdem/sfrcdem.hpp>
#include <sfrcdem/shpb/records.hpp>
#include <sfrcdem/shpb/specimen_test.hpp>
#include <sfrcdem/shpb/split_hopkinson_bar.hpp>
#include <sfrcdem/specimen/builder.hpp>
#include <sfrcdem/specimen/specimen.hpp>
#include <sfrcdem/specimen/specimen_source.hpp>
#include <sfrcdem/specimen/specimen_spec.hpp>
#include <sfrcdem/version.hpp>

namespace sfrcdem::fuzz {

using io::Json;

/// An accepted input that breaks what the reader promises (does not round-trip, or a loaded
/// state that cannot be used). Never caught by a target: it is a finding.
struct Finding : std::logic_error {
  using std::logic_error::logic_error;
};

/// What a target did with one input.
enum class Outcome { accepted, rejected, skipped };

/// Prints every refusal on stderr when SFRCDEM_FUZZ_VERBOSE is set (to see what an input does:
/// fuzz_<target> FILE with the variable set).
inline void report(const char* kind, const char* what) {
  static const bool verbose = std::getenv("SFRCDEM_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused (%s): %s\n", kind, what);
}

/// The documented exceptions of a reader: InputError and SimulationError, with a message.
/// Anything else thrown by `read` propagates (a finding).
template <class F>
Outcome guarded(F&& read) {
  try {
    read();
    return Outcome::accepted;
  } catch (const Finding&) {
    throw;
  } catch (const InputError& e) {
    report("InputError", e.what());
    if (std::string_view(e.what()).empty()) throw Finding("an InputError without a message");
    return Outcome::rejected;
  } catch (const SimulationError& e) {
    report("SimulationError", e.what());
    if (std::string_view(e.what()).empty()) throw Finding("a SimulationError without a message");
    return Outcome::rejected;
  }
}

// ---- helpers ------------------------------------------------------------------------------------

/// The bytes as JSON, or nothing if they are not JSON text.
inline std::optional<Json> parse(std::string_view bytes) {
  Json j = Json::parse(bytes.begin(), bytes.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

/// A scratch directory of this process (files the file readers read), removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("sfrcdem_fuzz_" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch(), ec);
    });
    return d;
  }();
  return dir;
}

inline void write_bytes(const std::filesystem::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + p.string());
}

// ---- small valid states (seeds and the objects the binary targets load into) -------------------

/// A hand-made specimen of the builder's layout: one aggregate clump of three pebbles between two
/// layers of four touching matrix balls, one straight fibre of four balls beside them (z from 0
/// to 4 mm), and bonds of every bonded group. Tiny (a few KB saved) and instant, so a target can
/// make it at start-up.
template <class = void>
specimen::Specimen tiny_specimen() {
  using namespace specimen;
  Specimen s;
  s.spec.description = "fuzz: tiny hand-made specimen";
  const double r = 0.5e-3;
  std::vector<core::Pebble> pebbles = {{Vec3(-0.6e-3, 0, 0), 0.8e-3}, {Vec3(0.6e-3, 0, 0), 0.8e-3},
                                       {Vec3(0, 0.6e-3, 0), 0.7e-3}};
  const core::ClumpTemplate t = core::make_clump_template(pebbles, 2700.0);
  s.particles.add_clump(t, Vec3(0, 0, 2.0e-3), Quat::Identity(), kAggregatePhase);
  AggregateRecord a;
  a.sieve_size = 2.4e-3;
  a.position[2] = 2.0e-3;
  s.aggregates.push_back(a);
  for (std::size_t k = 0; k < s.particles.size(); ++k) s.body.push_back(0), s.fiber.push_back(-1);
  FiberRecord f{static_cast<std::uint32_t>(s.particles.size()), 4};
  for (int k = 0; k < 4; ++k) {
    core::BallSpec b;
    b.position = Vec3(2.0e-3, 0, (1.0 + 2.0 * k) * r);
    b.radius = r;
    b.density = 7800.0;
    b.phase = kFiberPhase;
    s.particles.add_ball(b);
    s.body.push_back(1), s.fiber.push_back(0);
  }
  s.fibers.push_back(f);
  for (int k = 0; k < 8; ++k) {
    core::BallSpec b;
    b.position = Vec3((k % 2 ? 1.0 : -1.0) * 0.6e-3, (k / 2 % 2 ? 1.0 : -1.0) * 0.6e-3, (k < 4 ? 0.6e-3 : 3.4e-3));
    b.radius = 0.6e-3;
    b.density = 3000.0;
    b.phase = kMatrixPhase;
    s.particles.add_ball(b);
    s.body.push_back(static_cast<std::int32_t>(2 + k)), s.fiber.push_back(-1);
  }
  // Bonds: fibre links, then near pairs of matrix balls with each other, the fibre and the pebbles.
  const std::size_t n = s.particles.size();
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) {
      // The calibrated groups bond matrix-matrix, matrix-aggregate, fibre-matrix and fibre-fibre.
      const bool bondable = s.particles.phase[i] == kMatrixPhase || s.particles.phase[j] == kMatrixPhase ||
                            (s.particles.phase[i] == kFiberPhase && s.particles.phase[j] == kFiberPhase);
      const double gap = (s.particles.position(i) - s.particles.position(j)).norm() - s.particles.radius[i] -
                         s.particles.radius[j];
      if (bondable && gap < 0.6e-3) s.bonds.push_back({i, j});
    }
  s.report.description = s.spec.description;
  s.report.particle_count = n;
  s.report.bond_count = s.bonds.size();
  return s;
}

/// The simulation type a simulation checkpoint is fuzzed into: the uniaxial compression test's
/// (the study's three laws, centred differences, two plane-wall platens).
using CompressionSim = lab::UniaxialCompression::Sim;
using CompressionPlaten = lab::UniaxialCompression::Platen;

template <class = void>
CompressionSim tiny_compression_sim() {
  contact::LinearParams platen;
  platen.effective_modulus = 10e9;
  platen.stiffness_ratio = 1.5;
  platen.friction = 0.1;
  return specimen::make_simulation(tiny_specimen<>(), io::calibrated_group_table(), integrator::CentralDifference(0.7),
                                   CompressionPlaten(boundary::Plane{Vec3(0, 0, 0), Vec3::UnitZ()}, platen, "bottom"),
                                   CompressionPlaten(boundary::Plane{Vec3(0, 0, 4.0e-3), -Vec3::UnitZ()}, platen, "top"));
}

/// The SHPB test type of the shpb program (shpb/specimen_test.hpp), on the tiny specimen.
using ShpbPlaten = shpb::SpecimenPlaten;
using ShpbSpecimen = shpb::SpecimenTestSimulation;
using ShpbTest = shpb::SpecimenTest;

inline shpb::SplitHopkinsonBarParams tiny_shpb_params() {
  shpb::SplitHopkinsonBarParams p;
  // Short bars (a few hundred cells), so a checkpoint is a few tens of KB.
  p.incident_bar = {210e9, 7850.0, 0.008, 0.06, 0.06};
  p.transmitted_bar = {210e9, 7850.0, 0.008, 0.04, 0.04};
  p.source.pulse = shpb::HalfSinePulse{1.0e-3, 5e-6, 0.0};
  p.axis = Vec3::UnitZ();
  p.specimen_area = 16e-6;
  p.static_strength = 40e6;
  return p;
}

template <class = void>
ShpbSpecimen tiny_shpb_specimen(specimen::SpecimenGroups groups, const contact::LinearParams& platen) {
  return specimen::make_simulation(tiny_specimen<>(), std::move(groups), integrator::VelocityVerlet{},
                                   ShpbPlaten(platen, "incident_platen"), ShpbPlaten(platen, "transmitted_platen"));
}

inline contact::LinearParams tiny_platen_law() {
  contact::LinearParams platen;
  platen.effective_modulus = 10e9;
  platen.stiffness_ratio = 1.5;
  platen.friction = 0.1;
  return platen;
}

template <class = void>
ShpbTest tiny_shpb_test() {
  return ShpbTest(tiny_shpb_params(), tiny_shpb_specimen<>(io::calibrated_group_table(), tiny_platen_law()));
}

/// The identity the trial_log target resumes with (the seeds carry it).
inline Json trial_log_identity() { return Json{{"config", {{"stage", "fuzz"}, {"factor", 1.5}}}}; }

// ---- the targets --------------------------------------------------------------------------------

/// specimen::spec_from_json (a specimen config); an accepted spec round-trips through to_json.
template <class = void>
Outcome specimen_spec(std::string_view bytes) {
  const auto j = parse(bytes);
  if (!j) return Outcome::skipped;
  return guarded([&] {
    const specimen::SpecimenSpec s = specimen::spec_from_json(*j);
    const Json back = specimen::to_json(s);
    if (specimen::to_json(specimen::spec_from_json(back)) != back) throw Finding("an accepted spec does not round-trip");
  });
}

/// A config's contact group table (io::study_or_group_table: "calibrated", "study" or a table
/// object); an accepted table round-trips through group_table_to_json.
template <class = void>
Outcome group_table(std::string_view bytes) {
  const auto j = parse(bytes);
  if (!j) return Outcome::skipped;
  return guarded([&] {
    const SfrcGroups t = io::study_or_group_table(*j, "config.groups");
    const Json back = io::group_table_to_json(t);
    if (io::group_table_to_json(io::group_table_from_json_as<SfrcGroups>(back)) != back)
      throw Finding("an accepted group table does not round-trip");
  });
}

/// The compression test's parameters (io::uniaxial_params_from_json, config.test).
template <class = void>
Outcome uniaxial_test(std::string_view bytes) {
  const auto j = parse(bytes);
  if (!j) return Outcome::skipped;
  return guarded([&] { (void)io::uniaxial_params_from_json(*j, "config.test"); });
}

/// The fibre direct-tension test's parameters (config.fiber_tension of fiber_tests, calibrate_chain).
template <class = void>
Outcome fiber_tension_params(std::string_view bytes) {
  const auto j = parse(bytes);
  if (!j) return Outcome::skipped;
  return guarded([&] { (void)io::params_from_json<lab::FiberTensionParams>(*j, "config.fiber_tension"); });
}

/// The pull-out test's parameters (config.pullout of fiber_tests, calibrate_chain).
template <class = void>
Outcome pullout_params(std::string_view bytes) {
  const auto j = parse(bytes);
  if (!j) return Outcome::skipped;
  return guarded([&] { (void)io::params_from_json<lab::PullOutParams>(*j, "config.pullout"); });
}

/// The shpb program's config file read as the program reads it (io/shpb_config_json.hpp):
/// merged over the default, the set-up, the specimen spec (config.specimen, unless a
/// specimen_file is named), the static strength unless it needs a compression test (source
/// "compression" without a results_file: reading its keys is then not fuzzed), the parameters'
/// validate(), and the test set up (bars sized) around the tiny specimen instead of the
/// configured one.
template <class = void>
void read_shpb_config(const std::filesystem::path& file) {
  const Json config = io::read_shpb_config(file.string());
  io::ShpbSetup tc = io::shpb_setup_from_json(config);
  const specimen::SpecimenSpec spec = specimen::specimen_file_of(config).empty() ? specimen::specimen_spec_of(config) : specimen::SpecimenSpec{};
  tc.sp.specimen_area = spec.domain.section_area();
  const Json& strength = io::required_object(config, "config", "static_strength");
  const Json source = strength.value("source", Json()), results = strength.value("results_file", Json());
  const bool computes = source == "compression" && (!results.is_string() || results.get<std::string>().empty());
  if (!computes) {
    const lab::StaticStrength fcs = io::static_strength_from_json(strength, "config.static_strength", spec, tc.groups,
                                                                   scratch() / "static_strength.json", false);
    tc.sp.static_strength = fcs.known() ? fcs.value : 0.0;
  }
  tc.sp.validate("config.");
  ShpbTest test(tc.sp, tiny_shpb_specimen<>(std::move(tc.groups), tc.platen_law));
  (void)test.time_step();
}

template <class = void>
Outcome shpb_config(std::string_view bytes) {
  const std::filesystem::path file = scratch() / "shpb_config.json";
  write_bytes(file, bytes);
  return guarded([&] { read_shpb_config(file); });
}

/// A saved specimen's metadata (specimen.json: spec, report, counts; specimen::load_specimen),
/// next to a valid state file of the tiny specimen.
template <class = void>
Outcome specimen_file(std::string_view bytes) {
  static const bool ready = [] {
    specimen::save_specimen(tiny_specimen<>(), scratch() / "specimen_file_valid.json");
    return true;
  }();
  (void)ready;
  const std::filesystem::path file = scratch() / "specimen_file.json";
  write_bytes(file, bytes);
  return guarded([&] { (void)specimen::load_specimen(file); });
}

/// A saved specimen's state behind the seal (specimen.bin payload; specimen::load_specimen),
/// with the tiny specimen's metadata; an accepted state must make a simulation that steps.
template <class = void>
Outcome specimen_state(std::string_view bytes) {
  static const std::filesystem::path json = [] {
    const std::filesystem::path p = scratch() / "specimen_state.json";
    io::write_file_atomically(p, specimen::specimen_metadata(tiny_specimen<>(), "specimen_state.bin").dump(1));
    return p;
  }();
  write_bytes(scratch() / "specimen_state.bin", io::seal(io::kSpecimenState, bytes));
  return guarded([&] {
    const specimen::Specimen s = specimen::load_specimen(json);
    CompressionSim sim = specimen::make_simulation(
        s, io::calibrated_group_table(), integrator::CentralDifference(0.7),
        CompressionPlaten(boundary::Plane{Vec3(0, 0, -1.0), Vec3::UnitZ()}, tiny_platen_law(), "bottom"),
        CompressionPlaten(boundary::Plane{Vec3(0, 0, 1.0), -Vec3::UnitZ()}, tiny_platen_law(), "top"));
    sim.step(1e-9);
  });
}

/// A simulation checkpoint behind the seal (Simulation::load through io::load_checkpoint) into
/// the compression test's simulation type; an accepted checkpoint must step.
template <class = void>
Outcome simulation_checkpoint(std::string_view bytes) {
  static const CompressionSim prototype = tiny_compression_sim<>();
  const std::filesystem::path file = scratch() / "simulation_checkpoint.bin";
  write_bytes(file, io::seal(io::kSimulationCheckpoint, bytes));
  CompressionSim sim = prototype;
  return guarded([&] {
    io::load_checkpoint(sim, file);
    sim.step(1e-9);
  });
}

/// An SHPB checkpoint behind the seal (SplitHopkinsonBar::load_checkpoint) into a fresh test of
/// the shpb program's type on the tiny specimen.
template <class = void>
Outcome shpb_checkpoint(std::string_view bytes) {
  const std::filesystem::path file = scratch() / "shpb_checkpoint.bin";
  write_bytes(file, io::seal(io::kShpbCheckpoint, bytes));
  ShpbTest test = tiny_shpb_test<>();
  return guarded([&] { test.load_checkpoint(file); });
}

/// The compression test's parameters for its checkpoints: a short test of the tiny specimen.
inline lab::UniaxialCompressionParams tiny_compression_params() {
  lab::UniaxialCompressionParams p;
  p.relax_steps = 20;
  p.record_interval = 400;  // a few samples: a checkpoint of a few tens of KB
  p.max_axial_strain = 0.002;
  return p;
}

/// A compression test's checkpoint behind the seal (lab::UniaxialCompression::load_checkpoint)
/// into a fresh test of the tiny specimen.
template <class = void>
Outcome compression_checkpoint(std::string_view bytes) {
  static const specimen::Specimen s = tiny_specimen<>();
  static const SfrcGroups groups = io::calibrated_group_table();
  const std::filesystem::path file = scratch() / "compression_checkpoint.bin";
  write_bytes(file, io::seal(io::kCompressionCheckpoint, bytes));
  lab::UniaxialCompression test(s, groups, tiny_compression_params());
  return guarded([&] { test.load_checkpoint(file); });
}

/// The seal itself (io::unseal) for each kind of sealed file.
template <class = void>
Outcome sealed_file(std::string_view bytes) {
  Outcome out = Outcome::rejected;
  for (const io::SealedKind& kind :
       {io::kSimulationCheckpoint, io::kShpbCheckpoint, io::kSpecimenState, io::kCompressionCheckpoint}) {
    const Outcome o = guarded([&] {
      const std::string payload = io::unseal(kind, bytes, "fuzz.bin");
      if (io::seal(kind, payload) != bytes) throw Finding("an accepted sealed file is not what seal() writes");
    });
    if (o == Outcome::accepted) out = o;
  }
  return out;
}

/// A trial log resumed from a file (io::TrialLog with resume), then looked up (not extended:
/// writing is not reading, and the atomic rewrite would slow the fuzzer tenfold).
template <class = void>
Outcome trial_log(std::string_view bytes) {
  const std::filesystem::path file = scratch() / "trial_log.json";
  write_bytes(file, bytes);
  return guarded([&] {
    io::TrialLog log(file, true, trial_log_identity());
    (void)log.find("mortar", Json{{"modulus_factor", 1.0}});
    (void)log.find("pullout", Json{{"strength_factor", 0.05}});
    (void)log.size();
  });
}

/// A compression results.json named as the SHPB's static_strength.results_file
/// (io::static_strength_from_results), checked against the tiny specimen's mix and the
/// calibrated groups.
template <class = void>
Outcome static_strength_results(std::string_view bytes) {
  static const SfrcGroups groups = io::calibrated_group_table();
  static const specimen::SpecimenSpec mix = tiny_specimen<>().spec;
  const std::filesystem::path file = scratch() / "results.json";
  write_bytes(file, bytes);
  return guarded([&] { (void)io::static_strength_from_results(file, mix, groups, "config.static_strength.results_file"); });
}

/// A lab SHPB record file (CSV, semicolon or space separated, with or without a header:
/// shpb::parse_record_table), then its first column as the time in µs (shpb::record_time).
template <class = void>
Outcome shpb_record_table(std::string_view bytes) {
  return guarded([&] {
    std::istringstream in{std::string(bytes)};
    const shpb::RecordTable t = shpb::parse_record_table(in, "record.csv");
    if (t.names.empty() || t.columns.size() != t.names.size()) throw Finding("a record table without columns");
    for (const auto& c : t.columns)
      if (c.size() != t.rows()) throw Finding("a record table with columns of different lengths");
    (void)shpb::record_time(t, t.names.front(), 1e-6, "fuzz.time_column");
  });
}

struct Target {
  std::string_view name;
  Outcome (*run)(std::string_view);
};

/// Every target. A template, so that a program
/// that runs one target does not compile the others.
template <class = void>
const std::vector<Target>& all_targets() {
  static const std::vector<Target> targets = {
    {"specimen_spec", specimen_spec<>},
    {"group_table", group_table<>},
    {"uniaxial_test", uniaxial_test<>},
    {"fiber_tension_params", fiber_tension_params<>},
    {"pullout_params", pullout_params<>},
    {"shpb_config", shpb_config<>},
    {"specimen_file", specimen_file<>},
    {"specimen_state", specimen_state<>},
    {"simulation_checkpoint", simulation_checkpoint<>},
    {"shpb_checkpoint", shpb_checkpoint<>},
    {"compression_checkpoint", compression_checkpoint<>},
    {"sealed_file", sealed_file<>},
    {"trial_log", trial_log<>},
    {"static_strength_results", static_strength_results<>},
    {"shpb_record_table", shpb_record_table<>},
  };
  return targets;
}

}  // namespace sfrcdem::fuzz

/// The body of a fuzz program: LLVMFuzzerTestOneInput running target `name`.
#define SFRCDEM_FUZZ_TARGET(name)                                                       \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    (void)sfrcdem::fuzz::name<>(std::string_view(reinterpret_cast<const char*>(data), size)); \
    return 0;                                                                           \
  }
