// Writes the generated part of the fuzz seed corpus (tests/fuzz/corpus/<target>/gen_*): the small
// valid binary payloads (simulation and SHPB checkpoints, a specimen state, and their sealed
// files) and the JSON seeds derived from code (a specimen's metadata, a trial log, a compression
// results file, default parameter tables). The shipped example configs are copied in as they are.
//
//   fuzz_make_seeds <source dir> <corpus dir>     (scripts/fuzz.sh --seeds runs it)
//
// The binary seeds carry the build's type signature (io/binary.hpp): regenerate them when a
// saved type changes, else they only exercise the signature check.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "targets.hpp"

using namespace sfrcdem;
using sfrcdem::fuzz::Json;

namespace {

std::filesystem::path corpus;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  const std::filesystem::path dir = corpus / target;
  std::filesystem::create_directories(dir);
  fuzz::write_bytes(dir / name, bytes);
  std::printf("%-26s %-34s %6zu bytes\n", target.c_str(), name.c_str(), bytes.size());
}
void put_json(const std::string& target, const std::string& name, const Json& j) { put(target, name, j.dump(1) + "\n"); }
std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void copy(const std::string& target, const std::filesystem::path& file, const std::string& name) {
  put(target, name, read_bytes(file));
}
std::string payload_of(const io::SealedKind& kind, const std::filesystem::path& file) {
  return io::read_sealed_file(kind, file);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <source dir> <corpus dir>\n", argv[0]);
    return 2;
  }
  const std::filesystem::path src = argv[1];
  corpus = argv[2];
  const std::filesystem::path tmp = fuzz::scratch();

  // ---- specimen configs -------------------------------------------------------------------
  for (const char* f : {"specimen_study_37x75.json", "specimen_study_37x75_sfrc1.json"})
    copy("specimen_spec", src / "examples/configs" / f, std::string("example_") + f);
  specimen::SpecimenSpec box;
  box.domain.shape = specimen::DomainShape::box;
  box.fiber.shape = specimen::FiberShape::hooked;
  box.fiber.orientation = specimen::FiberOrientation::aligned;
  box.fiber.balls_per_fiber = 20;
  box.domain.size = Vec3(0.04, 0.04, 0.05);
  put_json("specimen_spec", "gen_box_hooked_aligned.json", specimen::to_json(box));
  put_json("specimen_spec", "gen_aspect_ratio.json",
           Json::parse(R"({"fiber": {"aspect_ratio": 8, "ball_radius": 0.0004, "volume_basis": "cylinder",
                                     "placement": "before_aggregates"},
                           "aggregate": {"sieve_curve": [{"size": 0.00236, "percent_passing": 0},
                                                         {"size": 0.00475, "percent_passing": 100}]}})"));

  // ---- group tables -------------------------------------------------------------------------
  copy("group_table", src / "data/study_groups.json", "data_study_groups.json");
  copy("group_table", src / "data/calibrated_groups.json", "data_calibrated_groups.json");
  put("group_table", "gen_named_study.json", "\"study\"\n");
  put("group_table", "gen_named_calibrated.json", "\"calibrated\"\n");

  // ---- lab test parameters ------------------------------------------------------------------
  {
    const Json compression = Json::parse(read_bytes(src / "examples/configs/compression_study_37x75.json"));
    put_json("uniaxial_test", "example_compression_study_37x75_test.json", compression.at("test"));
    lab::UniaxialCompressionParams p;
    Json all = io::params_to_json(p);
    all["platen_contact"] = io::params_to_json(p.platen_contact);
    all["itz_group"] = p.itz_group;
    put_json("uniaxial_test", "gen_defaults.json", all);
    put_json("fiber_tension_params", "gen_defaults.json", io::params_to_json(lab::FiberTensionParams{}));
    put("fiber_tension_params", "gen_empty.json", "{}\n");
    put_json("pullout_params", "gen_defaults.json", io::params_to_json(lab::PullOutParams{}));
    put("pullout_params", "gen_empty.json", "{}\n");
  }

  // ---- SHPB configs ---------------------------------------------------------------------------
  copy("shpb_config", src / "examples/configs/shpb_study_37x75.json", "example_shpb_study_37x75.json");
  copy("shpb_config", src / "tests/examples/shpb_small.json", "example_shpb_small.json");
  put("shpb_config", "gen_default.json", std::string(io::shpb_default_config()));
  put_json("shpb_config", "gen_half_sine_value.json", Json::parse(R"({
    "source": {"kind": "half_sine", "amplitude": 0.001, "duration_s": 5e-5},
    "static_strength": {"source": "value", "value_pa": 4e7, "note": "lab"}, "groups": "study"})"));
  put_json("shpb_config", "gen_table_none.json", Json::parse(R"({
    "source": {"kind": "table", "times_s": [0, 1e-5, 3e-5], "strains": [0, 0.001, 0]},
    "static_strength": {"source": "none"}, "specimen_file": "missing.json"})"));
  put_json("shpb_config", "gen_flat_striker.json", Json::parse(R"({
    "source": {"kind": "flat_striker", "length_m": 0.2, "impact_velocity_m_s": 8.0},
    "static_strength": {"source": "none"}})"));
  put_json("shpb_config", "gen_rigid_striker.json", Json::parse(R"({
    "source": {"kind": "rigid_striker", "mass_kg": 0.5, "impact_velocity_m_s": 5.0, "contact_stiffness_n_m": 1e8},
    "static_strength": {"source": "none"}, "record_stride": 2, "time_step_safety": 0.4})"));

  // ---- saved specimen -----------------------------------------------------------------------
  const specimen::Specimen tiny = fuzz::tiny_specimen<>();
  put("specimen_file", "gen_tiny_specimen.json",
      specimen::specimen_metadata(tiny, "specimen_file_valid.bin").dump(1) + "\n");
  put("specimen_state", "gen_tiny_specimen.bin", specimen::specimen_state_bytes(tiny));

  // ---- checkpoints --------------------------------------------------------------------------
  {
    fuzz::CompressionSim sim = fuzz::tiny_compression_sim<>();
    io::save_checkpoint(sim, tmp / "sim0.bin");
    put("simulation_checkpoint", "gen_tiny_start.bin", payload_of(io::kSimulationCheckpoint, tmp / "sim0.bin"));
    for (int s = 0; s < 20; ++s) sim.step(1e-8);
    io::save_checkpoint(sim, tmp / "sim1.bin");
    put("simulation_checkpoint", "gen_tiny_20_steps.bin", payload_of(io::kSimulationCheckpoint, tmp / "sim1.bin"));
    put("sealed_file", "gen_simulation_checkpoint.bin", read_bytes(tmp / "sim0.bin"));
  }
  {
    fuzz::ShpbTest test = fuzz::tiny_shpb_test<>();
    std::printf("tiny SHPB test: dt %.3g s, bars %d + %d cells\n", test.time_step(), test.incident_bar().cell_count(),
                test.transmitted_bar().cell_count());
    test.save_checkpoint(tmp / "shpb0.bin");
    put("shpb_checkpoint", "gen_tiny_start.bin", payload_of(io::kShpbCheckpoint, tmp / "shpb0.bin"));
    struct Stop {};
    shpb::ShpbRunOptions opt;
    opt.print_warnings = false;
    opt.checkpoint_path = tmp / "shpb1.bin";
    opt.checkpoint_every_dem_steps = 5;
    opt.checkpoint_interval_s = 1e9;
    try {
      test.run([](const fuzz::ShpbTest& t) { if (t.dem_steps() == 6) throw Stop{}; }, opt);
    } catch (const Stop&) {
    }
    put("shpb_checkpoint", "gen_tiny_5_dem_steps.bin", payload_of(io::kShpbCheckpoint, tmp / "shpb1.bin"));
  }
  {
    lab::UniaxialCompression test(tiny, io::calibrated_group_table(), fuzz::tiny_compression_params());
    test.save_checkpoint(tmp / "comp0.bin");
    put("compression_checkpoint", "gen_tiny_start.bin", payload_of(io::kCompressionCheckpoint, tmp / "comp0.bin"));
    lab::CompressionRunOptions opt;
    opt.checkpoint_path = tmp / "comp1.bin";
    opt.checkpoint_every_steps = 40;
    opt.checkpoint_interval_s = 1e9;
    const lab::UniaxialCompressionResult r = test.run(opt);
    std::printf("tiny compression test: %zu samples, %llu steps\n", r.samples.size(), static_cast<unsigned long long>(r.steps));
    put("compression_checkpoint", "gen_tiny_loading.bin", payload_of(io::kCompressionCheckpoint, tmp / "comp1.bin"));
  }
  {
    specimen::save_specimen(tiny, tmp / "tiny.json");
    put("sealed_file", "gen_specimen_state.bin", read_bytes(tmp / "tiny.bin"));
  }

  // ---- trial log, results file ---------------------------------------------------------------
  {
    io::TrialLog log(tmp / "trials.json", false, fuzz::trial_log_identity());
    log.record("mortar", Json{{"modulus_factor", 1.0}}, Json{{"ucs_pa", 3.1e7}, {"youngs_modulus_pa", 2.2e10}});
    log.record("pullout", Json{{"strength_factor", 0.05}}, Json{{"peak_load_n", 120.0}});
    copy("trial_log", tmp / "trials.json", "gen_two_trials.json");
  }
  put_json("static_strength_results", "gen_results.json",
           Json{{"ucs_pa", 3.8e7},
                {"strain_at_peak", 0.0015},
                {"config", {{"specimen", specimen::to_json(tiny.spec)}, {"specimen_file", ""}, {"groups", "calibrated"}}}});

  // ---- SHPB lab records (CSV) ----------------------------------------------------------------
  put("shpb_record_table", "gen_header_comma.csv",
      "# time in us\ntime_us,incident_V,transmitted_V\n0,0.001,0\n0.8,0.002,-0.001\n1.6,0.004,-0.002\n");
  put("shpb_record_table", "gen_no_header_space.csv", "0 1.5e-3\n1 2.5e-3\n2 2.0e-3\n");
  put("shpb_record_table", "gen_semicolon.csv", "t;a;b\r\n0;1;2\r\n1;3;4\r\n");
  {  // the first 40 lines of the shipped lab-style record (the whole is 100 KB)
    const std::string record = read_bytes(src / "examples/records/shpb_titanium_noisy.csv");
    std::size_t end = 0;
    for (int k = 0; k < 40 && end != std::string::npos; ++k) end = record.find('\n', end + 1);
    put("shpb_record_table", "example_shpb_titanium_noisy_head.csv", record.substr(0, end == std::string::npos ? end : end + 1));
  }
  return 0;
}
