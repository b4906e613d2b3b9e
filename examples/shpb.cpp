// shpb — split-Hopkinson-pressure-bar test of an SFRC specimen (docs/shpb.md §8).
// The specimen is built by the specimen builder from config.specimen (a full SpecimenSpec,
// docs/specimen.md §2: aggregates, fibres, matrix, seed) or loaded from config.specimen_file
// (a specimen.json written by build_specimen or by an earlier run of this program), bonded with
// the contact groups of config.groups ("calibrated", "study" as printed, io/group_table_json.hpp;
// or a group table in that JSON form over the phases [matrix, aggregate, fiber]), and put between
// finite-difference bars (shpb/split_hopkinson_bar.hpp) along its axis (z). The lateral surface
// is free; the platens are the only walls.
//
//   shpb [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
//        [--checkpoint-every SECONDS] [--resume]
// A long run checkpoints to DIR/checkpoint.bin every SECONDS of wall time (default 600) and on
// SIGINT/SIGTERM (then exits with 128 + the signal); --resume continues it from there with the specimen the first run saved (DIR/specimen.json,
// or config.specimen_file) and the same config: the result is the uninterrupted one, bit for bit.
// Writes DIR/results.json, DIR/gauges.csv (gauge strains), DIR/history.csv (stress, strain,
// strain rate, forces and R on the face clock), DIR/specimen.csv (platen forces, velocities,
// displacements, crack, bond and contact counts per DEM step), DIR/specimen_history.csv (every
// history_stride DEM steps: contacts, bonds and cracks by group and mode, the energy ledger by
// kind, the absorbed energy by phase, core contacts, fragments, fibre stress; docs/measurements.md),
// DIR/fiber_bonds.csv, fragments.csv and damage_section.csv (the end state), DIR/vtk/ (VTK frames
// at the platen strains of config.vtk and at the end) and, for a built specimen,
// DIR/specimen.json + specimen.bin + specimen.vtu (the specimen as tested, reloadable with
// "specimen_file"). The DIF is against config.static_strength: by default the UCS of the
// quasi-static compression test of the same mix and groups (lab/static_strength.hpp), never a
// number nobody measured (docs/shpb.md §8.4).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <sfrcdem/boundary/bar_interface.hpp>
#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/vtk_series.hpp>
#include <sfrcdem/io/group_table_json.hpp>
#include <sfrcdem/io/json_params.hpp>
#include <sfrcdem/lab/specimen_outputs.hpp>
#include <sfrcdem/lab/static_strength.hpp>
#include <sfrcdem/sfrcdem.hpp>
#include <sfrcdem/shpb/split_hopkinson_bar.hpp>
#include <sfrcdem/specimen/builder.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

// Default: a Ø20 × 10 mm SFRC1 disc (1 % straight fibres) between Ø20 mm steel bars, about
// 4,700 particles: 25 % of 2.36–4.75 mm polyhedral aggregates (scaled to the disc: the study's
// 37 mm specimen takes 4.75–9.5 mm), fibres of 8 balls of r = 0.4 mm (6.4 mm, aspect 8: a
// 10 mm disc cannot hold the study's 30 mm fibres), matrix balls 0.45–0.72 mm at porosity
// 0.50 (the jamming porosity of this small mould, docs/specimen.md §2), with the calibrated
// groups (docs/calibration.md). The incident wave is a ramp to 1.0e-3 (210 MPa in the bar) over
// 100 µs, which for this specimen gives about 110 1/s. The 2.4 m incident bar keeps the pulse
// clear of its reflection at the gauge. f_cs: the compression test of a Ø20 × 40 mm cylinder of
// the same mix (kept in DIR/static_strength.json and reused).
const char* kDefaultConfig = R"({
  "description": "SHPB test of a small SFRC1 disc at about 100 1/s",
  "specimen": {
    "description": "SHPB disc: SFRC1, 20 mm x 10 mm",
    "seed": 7,
    "domain": {"shape": "cylinder", "diameter": 0.020, "height": 0.010},
    "aggregate": {
      "volume_fraction": 0.25,
      "sieve_curve": [[0.00236, 0.0], [0.00335, 40.0], [0.00475, 100.0]],
      "density": 2700.0,
      "min_gap": 0.0001
    },
    "fiber": {
      "volume_fraction": 0.01,
      "ball_radius": 0.0004,
      "balls_per_fiber": 8,
      "shape": "straight",
      "orientation": "isotropic",
      "placement": "after_aggregates",
      "density": 7800.0
    },
    "matrix": {
      "min_radius": 0.00045,
      "max_radius": 0.00072,
      "target_porosity": 0.50,
      "density": 3000.0
    }
  },
  "specimen_file": "",
  "groups": "calibrated",
  "platen_contact": {
    "effective_modulus": 10.0e9,
    "stiffness_ratio": 1.5,
    "friction": 0.1
  },
  "incident_bar": {
    "youngs_modulus_pa": 210.0e9,
    "density_kg_m3": 7850.0,
    "diameter_m": 0.020,
    "length_m": 2.4,
    "gauge_position_m": 1.2
  },
  "transmitted_bar": {
    "youngs_modulus_pa": 210.0e9,
    "density_kg_m3": 7850.0,
    "diameter_m": 0.020,
    "length_m": 0.6,
    "gauge_position_m": 0.3,
    "quiet_far_end": true
  },
  "source": {
    "kind": "trapezoid",
    "amplitude": 1.0e-3,
    "rise_time_s": 100.0e-6,
    "plateau_time_s": 150.0e-6,
    "fall_time_s": 20.0e-6
  },
  "time_step_safety": 0.5,
  "specimen_duration_s": 0.0,
  "static_strength": {
    "source": "compression",
    "results_file": "",
    "height_ratio": 2.0,
    "test": {"platen_speed": 0.5, "max_axial_strain": 0.01, "post_peak_stress_fraction": 0.7}
  },
  "record_stride": 1,
  "history_stride": 50,
  "vtk": {"strains": [0.002, 0.004], "end": true}
})";

double positive(const Json& j, const std::string& path, const std::string& key) {
  const double v = io::number(j, path, key);
  require_positive(path + "." + key, v);
  return v;
}
int whole(const Json& j, const std::string& path, const std::string& key, int min) {
  const double v = io::number(j, path, key);
  require(v >= min && v == std::floor(v) && v < 1e9, path + "." + key, "a whole number >= " + std::to_string(min), v);
  return static_cast<int>(v);
}
struct BarConfig {
  shpb::BarParams bar;
  double gauge = -1.0;
  bool quiet = true;
};

BarConfig read_bar(const Json& j, const std::string& path, bool transmitted) {
  if (transmitted)
    io::require_keys(j, path, {"youngs_modulus_pa", "density_kg_m3", "diameter_m", "length_m", "gauge_position_m",
                               "quiet_far_end"});
  else
    io::require_keys(j, path, {"youngs_modulus_pa", "density_kg_m3", "diameter_m", "length_m", "gauge_position_m"});
  BarConfig b;
  b.bar.youngs_modulus = positive(j, path, "youngs_modulus_pa");
  b.bar.density = positive(j, path, "density_kg_m3");
  b.bar.diameter = positive(j, path, "diameter_m");
  b.bar.length = positive(j, path, "length_m");
  b.bar.cell_size = b.bar.length;  // set from the time step by SplitHopkinsonBar
  if (j.contains("gauge_position_m")) {
    b.gauge = io::number(j, path, "gauge_position_m");
    require(b.gauge >= 0 && b.gauge <= b.bar.length, path + ".gauge_position_m", "in [0, length_m]", b.gauge);
  }
  if (transmitted && j.contains("quiet_far_end")) {
    if (!j.at("quiet_far_end").is_boolean()) throw InputError(path + ".quiet_far_end must be true or false");
    b.quiet = j.at("quiet_far_end").get<bool>();
  }
  return b;
}

shpb::IncidentSource read_source(const Json& j, const std::string& path, const shpb::BarParams& incident) {
  if (!j.is_object()) throw InputError(path + " must be a JSON object");
  if (!j.contains("kind") || !j.at("kind").is_string())
    throw InputError(path + ".kind must be one of \"trapezoid\", \"half_sine\", \"table\", \"flat_striker\", \"rigid_striker\"");
  const std::string kind = j.at("kind").get<std::string>();
  shpb::IncidentSource s;
  if (kind == "trapezoid") {
    io::require_keys(j, path, {"kind", "amplitude", "rise_time_s", "plateau_time_s", "fall_time_s"});
    shpb::TrapezoidPulse p;
    p.amplitude = positive(j, path, "amplitude");
    p.rise_time = io::number(j, path, "rise_time_s");
    p.plateau_time = io::number(j, path, "plateau_time_s");
    p.fall_time = io::number(j, path, "fall_time_s");
    p.validate(path + ".");
    s.kind = shpb::SourceKind::pulse;
    s.pulse = p;
  } else if (kind == "half_sine") {
    io::require_keys(j, path, {"kind", "amplitude", "duration_s"});
    s.kind = shpb::SourceKind::pulse;
    s.pulse = shpb::HalfSinePulse{positive(j, path, "amplitude"), positive(j, path, "duration_s"), 0.0};
  } else if (kind == "table") {
    // Any measured or designed incident wave: ε(t) by linear interpolation, 0 outside.
    io::require_keys(j, path, {"kind", "times_s", "strains"});
    shpb::TablePulse p;
    for (const char* key : {"times_s", "strains"}) {
      if (!j.contains(key) || !j.at(key).is_array()) throw InputError(path + "." + key + " must be an array of numbers");
      for (const Json& v : j.at(key)) {
        if (!v.is_number()) throw InputError(path + "." + key + " must be an array of numbers");
        (std::string(key) == "times_s" ? p.times : p.strains).push_back(v.get<double>());
      }
    }
    p.validate(path + ".");
    s.kind = shpb::SourceKind::pulse;
    s.pulse = p;
  } else if (kind == "flat_striker") {
    // A striker of the incident bar's steel; its diameter may differ (docs/shpb.md §4).
    io::require_keys(j, path, {"kind", "length_m", "diameter_m", "impact_velocity_m_s"});
    s.kind = shpb::SourceKind::elastic_striker;
    s.striker.bar = incident;
    s.striker.bar.length = positive(j, path, "length_m");
    s.striker.bar.diameter = j.contains("diameter_m") ? positive(j, path, "diameter_m") : incident.diameter;
    s.striker.bar.cell_size = s.striker.bar.length;
    s.striker.impact_velocity = positive(j, path, "impact_velocity_m_s");
  } else if (kind == "rigid_striker") {
    io::require_keys(j, path, {"kind", "mass_kg", "impact_velocity_m_s", "contact_stiffness_n_m"});
    s.kind = shpb::SourceKind::rigid_striker;
    s.rigid_striker.mass = positive(j, path, "mass_kg");
    s.rigid_striker.impact_velocity = positive(j, path, "impact_velocity_m_s");
    s.rigid_striker.contact_stiffness = positive(j, path, "contact_stiffness_n_m");
  } else {
    throw InputError(path + ".kind must be one of \"trapezoid\", \"half_sine\", \"table\", \"flat_striker\", \"rigid_striker\", got \"" +
                     kind + "\"");
  }
  return s;
}

// ---- the specimen ------------------------------------------------------------------------
/// The built or loaded specimen, and whether it was built here (then it is saved with the outputs).
/// config.static_strength → f_cs for the DIF (lab/static_strength.hpp): {"source": "compression"}
/// computes it with the compression test of the same mix (kept in `cache` and reused while the
/// mix, groups and test are the same) or reads it from "results_file"; {"source": "value",
/// "value_pa", "note"} takes a stated value; {"source": "none"} reports no DIF.
lab::StaticStrength static_strength(const Json& j, const specimen::SpecimenSpec& mix, const specimen::SpecimenGroups& groups,
                                    const std::filesystem::path& cache, bool progress) {
  const std::string path = "config.static_strength";
  if (!j.contains("source") || !j.at("source").is_string())
    throw InputError(path + ".source must be \"compression\", \"value\" or \"none\"");
  const std::string source = j.at("source").get<std::string>();
  if (source == "none") {
    io::require_keys(j, path, {"source"});
    return {};
  }
  if (source == "value") {
    io::require_keys(j, path, {"source", "value_pa", "note"});
    if (!j.contains("note") || !j.at("note").is_string()) throw InputError(path + ".note must be a string");
    return lab::given_static_strength(io::number(j, path, "value_pa"), j.at("note").get<std::string>(), path);
  }
  if (source != "compression") throw InputError(path + ".source must be \"compression\", \"value\" or \"none\", got \"" + source + "\"");
  io::require_keys(j, path, {"source", "results_file", "height_ratio", "test"});
  const std::string file = j.contains("results_file") && j.at("results_file").is_string() ? j.at("results_file").get<std::string>() : "";
  if (!file.empty()) return lab::static_strength_from_results(file, mix, groups, path + ".results_file");
  const double ratio = j.contains("height_ratio") ? positive(j, path, "height_ratio") : 2.0;
  lab::UniaxialCompressionParams defaults;
  defaults.progress = progress;
  const lab::UniaxialCompressionParams test =
      lab::uniaxial_params_from_json(j.contains("test") ? j.at("test") : Json::object(), path + ".test", defaults);
  lab::UniaxialCompressionParams quiet_test = test;
  quiet_test.progress = false;  // progress lines do not change the result
  const Json key = {{"mix", lab::mix_of(mix)}, {"groups", io::group_table_to_json(groups)}, {"height_ratio", ratio},
                    {"test", io::params_to_json(quiet_test)}};
  if (std::filesystem::exists(cache)) {  // the same mix, groups and test: the same f_cs (deterministic)
    std::ifstream in(cache);
    const Json old = Json::parse(in, nullptr, false);
    if (!old.is_discarded() && old.contains("key") && old.at("key") == key) {
      lab::StaticStrength f;
      f.value = old.at("value_pa").get<double>(), f.source = "computed", f.note = old.at("note").get<std::string>() + " (reused from " + cache.string() + ")";
      f.details = old.at("details");
      return f;
    }
  }
  if (progress) std::fprintf(stderr, "shpb: static strength: the compression test of the same mix\n");
  const lab::StaticStrength f = lab::computed_static_strength(mix, groups, ratio, test, progress);
  Json saved = lab::to_json(f);
  saved["key"] = key;
  io::write_file_atomically(cache, saved.dump(1) + "\n");
  return f;
}

struct SpecimenSource {
  specimen::Specimen specimen;
  bool built = false;
  double seconds = 0.0;
};

/// config.specimen_file: the saved specimen to load, or "" to build config.specimen.
std::string specimen_file_of(const Json& config) {
  const auto file = config.find("specimen_file");
  if (file == config.end() || !file->is_string())
    throw InputError("config.specimen_file must be a path (a string; \"\" to build the specimen)");
  return file->get<std::string>();
}

/// The spec of the specimen to build: config.specimen (errors name config.specimen.*).
specimen::SpecimenSpec specimen_spec_of(const Json& config) {
  return specimen::spec_from_json(examples::object(config, "config", "specimen"), "config.specimen");
}

SpecimenSource make_specimen(const Json& config, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  SpecimenSource out;
  const std::string file = specimen_file_of(config);
  if (!file.empty()) {
    out.specimen = specimen::load_specimen(file);
  } else {
    const specimen::SpecimenSpec spec = specimen_spec_of(config);
    specimen::BuildOptions build;
    build.progress = progress;
    out.specimen = specimen::build_specimen(spec, build);
    out.built = true;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

/// The nominal section of the specimen across its axis (z) [m²].
double specimen_area(const specimen::SpecimenSpec& spec) {
  const specimen::DomainSpec& d = spec.domain;
  return d.shape == specimen::DomainShape::cylinder ? 0.25 * std::numbers::pi * d.diameter * d.diameter
                                                    : d.size.x() * d.size.y();
}

// ---- the test ----------------------------------------------------------------------------
using Platen = boundary::BarInterface<contact::Linear>;
using Specimen = specimen::SpecimenSimulation<integrator::VelocityVerlet, Platen, Platen>;
using Shpb = shpb::SplitHopkinsonBar<Specimen>;

/// Counts per contact group as a JSON object keyed by the group names.
Json by_group(const Specimen& sim, const std::vector<std::size_t>& counts) {
  Json j = Json::object();
  for (std::size_t g = 0; g < counts.size(); ++g) j[sim.groups().groups()[g].name] = counts[g];
  return j;
}

Json summary_json(const shpb::SpecimenSummary& s) {
  return {{"peak_stress_pa", s.peak_stress},           {"time_at_peak_s", s.time_at_peak},
          {"strain_at_peak", s.strain_at_peak},         {"strain_rate_at_peak_per_s", s.strain_rate_at_peak},
          {"plateau_strain_rate_per_s", s.plateau_strain_rate}, {"plateau_start_time_s", s.plateau_start_time},
          {"max_equilibrium_r_before_peak", s.max_equilibrium_factor}, {"equilibrium_time_s", s.equilibrium_time},
          {"dif", s.dif}};
}

double interpolate(const std::vector<shpb::SpecimenSample>& s, double t, double shpb::SpecimenSample::*field) {
  if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (t <= s.front().time) return s.front().*field;
  if (t >= s.back().time) return s.back().*field;
  std::size_t lo = 0, hi = s.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (s[mid].time <= t ? lo : hi) = mid;
  }
  const double w = (t - s[lo].time) / (s[hi].time - s[lo].time);
  return s[lo].*field + w * (s[hi].*field - s[lo].*field);
}

/// The config: the default with the file at `path` merged over it. A specimen spec, a pulse and a
/// group table are replaced whole (their keys depend on a choice inside them); absent spec keys
/// take the builder's defaults.
Json merged_config(const std::string& path) {
  return examples::read_config(kDefaultConfig, path, {"specimen", "source", "groups", "static_strength"});
}

/// The test's set-up from the merged config: the contact groups, the platens' law and the bar
/// line (not the specimen, which is built or loaded, nor the static strength, which may need a
/// compression test). Every error names its config.* path (tests/fuzz fuzzes this function).
struct TestConfig {
  specimen::SpecimenGroups groups;
  contact::LinearParams platen_law;
  shpb::SplitHopkinsonBarParams sp;
};
TestConfig read_test_config(const Json& config) {
  io::require_keys(config, "config",
                   {"description", "specimen", "specimen_file", "groups", "platen_contact", "incident_bar", "transmitted_bar",
                    "source", "time_step_safety", "specimen_duration_s", "static_strength", "record_stride",
                    "history_stride", "vtk"});
  TestConfig c{io::study_or_group_table(config.at("groups"), "config.groups"),
               io::params_from_json<contact::LinearParams>(examples::object(config, "config", "platen_contact"),
                                                           "config.platen_contact"),
               {}};
  shpb::SplitHopkinsonBarParams& sp = c.sp;
  const BarConfig ib = read_bar(examples::object(config, "config", "incident_bar"), "config.incident_bar", false);
  const BarConfig tb = read_bar(examples::object(config, "config", "transmitted_bar"), "config.transmitted_bar", true);
  sp.incident_bar = ib.bar;
  sp.transmitted_bar = tb.bar;
  sp.incident_gauge_position = ib.gauge;
  sp.transmitted_gauge_position = tb.gauge;
  sp.quiet_transmitted_end = tb.quiet;
  sp.source = read_source(examples::object(config, "config", "source"), "config.source", ib.bar);
  sp.axis = Vec3::UnitZ();  // the mould's axis
  sp.time_step_safety = io::number(config, "config", "time_step_safety");
  sp.specimen_duration = io::number(config, "config", "specimen_duration_s");
  require_non_negative("config.specimen_duration_s", sp.specimen_duration);
  sp.record_stride = whole(config, "config", "record_stride", 1);
  if (config.contains("history_stride")) sp.history_stride = whole(config, "config", "history_stride", 1);
  return c;
}

int run(const examples::Options& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Json config = merged_config(opt.config_path);
  TestConfig test_config = read_test_config(config);
  specimen::SpecimenGroups groups = std::move(test_config.groups);
  const contact::LinearParams platen_law = test_config.platen_law;
  shpb::SplitHopkinsonBarParams sp = test_config.sp;

  // 1. The specimen: built (the seven steps of docs/specimen.md §1) or loaded; a resumed run
  // takes the one its first run saved.
  const std::filesystem::path out(opt.out_dir);
  const std::filesystem::path checkpoint = out / "checkpoint.bin";
  Json specimen_config = config;
  if (opt.resume) {
    if (!std::filesystem::exists(checkpoint))
      throw InputError("--resume: no checkpoint " + checkpoint.string() + " (run without --resume first)");
    if (specimen_file_of(config).empty())
      specimen_config["specimen_file"] = (out / "specimen.json").string();
  }
  const SpecimenSource source = make_specimen(specimen_config, !opt.quiet);
  const specimen::Specimen& s = source.specimen;
  sp.specimen_area = specimen_area(s.spec);
  const lab::StaticStrength fcs = static_strength(examples::object(config, "config", "static_strength"), s.spec, groups,
                                                  out / "static_strength.json", !opt.quiet);
  sp.static_strength = fcs.known() ? fcs.value : 0.0;  // 0: no DIF
  sp.validate("config.");
  if (source.built) {
    specimen::save_specimen(s, out / "specimen.json");
    specimen::write_vtu(s, out / "specimen.vtu");
  }

  // 2. Bonds and contact laws by group (Table 1), the platens as the only walls.
  Specimen sim = specimen::make_simulation(s, std::move(groups), integrator::VelocityVerlet{},
                                           Platen(platen_law, "incident_platen"),
                                           Platen(platen_law, "transmitted_platen"));
  const std::size_t bonds = sim.bond_count();
  const std::vector<std::size_t> bonds_before = sim.bond_count_by_group();
  if (!opt.quiet)
    std::fprintf(stderr, "shpb: specimen of %zu particles (%zu aggregates, %zu fibres) %s in %.1f s; %zu bonds\n",
                 s.particles.size(), s.aggregates.size(), s.fibers.size(), source.built ? "built" : "loaded",
                 source.seconds, bonds);

  // 3. The bars around it, and the test. The DEM's own phase clock costs ten clock reads per
  // coupled step (of milliseconds): on, so results.json can say where the time went.
  sim.options().time_phases = true;
  Shpb test(sp, std::move(sim));
  test.set_specimen_probe(specimen::specimen_probe(s, sp.axis));  // core contacts, fragments, fibre stress
  if (!opt.quiet)
    std::fprintf(stderr, "shpb: dt %.4g s (Courant %.5f), bars %d + %d cells, pulse %.4g s, specimen window %.4g s\n",
                 test.time_step(), test.courant_number(), test.incident_bar().cell_count(),
                 test.transmitted_bar().cell_count(), test.pulse_duration(), test.specimen_duration());
  if (opt.resume) {
    test.load_checkpoint(checkpoint);
    if (!opt.quiet)
      std::fprintf(stderr, "shpb: resumed from %s at DEM step %llu\n", checkpoint.string().c_str(),
                   static_cast<unsigned long long>(test.dem_steps()));
  }
  // VTK frames (docs/measurements.md §4) at the platen strains of config.vtk, into DIR/vtk.
  io::FrameSchedule vtk = config.contains("vtk") ? io::frame_schedule_from_json(config.at("vtk"), "config.vtk")
                                                 : io::FrameSchedule{};
  std::optional<io::VtkSeries> series;
  const observe::SpecimenAxes axes = observe::specimen_axes(s.particles, sp.axis);
  auto platen_strain = [&] {
    return (test.incident_platen().axial_displacement() - test.transmitted_platen().axial_displacement()) /
           test.specimen_length();
  };
  auto write_frame = [&] {
    const auto& sim = test.specimen();
    if (series->frames() > 0 && !(sim.time() > series->frame_times().back())) return;  // this instant is written
    const io::VtkDisc bar_ends[] = {
        {axes.centre + (test.incident_platen().axial_displacement() - axes.half_length) * axes.axis, axes.axis,
         axes.radius, "incident_bar_end"},
        {axes.centre + (test.transmitted_platen().axial_displacement() + axes.half_length) * axes.axis, -axes.axis,
         axes.radius, "transmitted_bar_end"}};
    series->write_frame(sim, sim.time(), s.fiber, bar_ends);
  };
  if (!vtk.empty()) {
    series.emplace(out / "vtk", "shpb");
    if (opt.resume) {  // keep the frames up to the checkpoint's instant, and their strains
      series->resume(std::nextafter(test.specimen().time(), std::numeric_limits<double>::infinity()));
      vtk.skip_to(platen_strain());
    }
  }
  shpb::ShpbRunOptions ro;
  ro.progress = !opt.quiet;
  ro.print_warnings = true;
  ro.checkpoint_path = checkpoint;
  ro.checkpoint_interval_s = opt.checkpoint_interval_s;
  const core::StopOnSignal stop_on_signal;  // SIGINT/SIGTERM: checkpoint at the next step, then exit
  const shpb::SplitHopkinsonResult r = test.run(
      [&](const Shpb&) {
        if (series && vtk.due(platen_strain())) write_frame();
      },
      ro);
  if (series && vtk.at_end()) write_frame();
  const shpb::ShpbEnergy energy = test.energy();
  const auto& samples = test.samples();
  const shpb::WaveAnalysis& w = r.waves;

  // 4. Outputs.
  std::ostringstream gauges;
  gauges.precision(10);
  gauges << "time_s,incident_gauge_strain,transmitted_gauge_strain\n";
  {
    const auto& gi = test.incident_gauge().history();
    const auto& gt = test.transmitted_gauge().history();
    for (std::size_t k = 0; k < gi.size() && k < gt.size(); ++k)
      gauges << gi.time[k] << ',' << gi.strain[k] + 0.0 << ',' << gt.strain[k] + 0.0 << '\n';  // + 0.0: no "-0"
  }
  std::ostringstream history;
  history.precision(10);
  history << "time_s,face_time_s,stress_three_wave_pa,stress_two_wave_pa,strain_three_wave,strain_two_wave,"
             "strain_rate_three_wave_per_s,strain_rate_two_wave_per_s,force_incident_face_n,"
             "force_transmitted_face_n,equilibrium_r,platen_force_incident_n,platen_force_transmitted_n,"
             "platen_stress_pa,incident_strain,reflected_strain,transmitted_strain\n";
  for (std::size_t k = 0; k < w.time.size(); ++k) {
    const double t = w.face_arrival_time + w.time[k];
    const double f1 = interpolate(samples, t, &shpb::SpecimenSample::force_incident);
    const double f2 = interpolate(samples, t, &shpb::SpecimenSample::force_transmitted);
    history << t << ',' << w.time[k] << ',' << w.stress_three_wave[k] << ',' << w.stress_two_wave[k] << ','
            << w.strain_three_wave[k] << ',' << w.strain_two_wave[k] << ',' << w.strain_rate_three_wave[k] << ','
            << w.strain_rate_two_wave[k] << ',' << w.force_incident_face[k] << ',' << w.force_transmitted_face[k]
            << ',';
    if (std::isnan(w.equilibrium[k])) history << "nan";
    else history << w.equilibrium[k];
    history << ',' << f1 << ',' << f2 << ',' << 0.5 * (f1 + f2) / sp.specimen_area << ',' << w.incident[k] + 0.0 << ','
            << w.reflected[k] + 0.0 << ',' << w.transmitted[k] + 0.0 << '\n';  // the three waves at the bar ends
  }
  std::ostringstream specimen;
  specimen.precision(10);
  specimen << "time_s,platen_force_incident_n,platen_force_transmitted_n,platen_velocity_incident_m_s,"
              "platen_velocity_transmitted_m_s,platen_displacement_incident_m,platen_displacement_transmitted_m,"
              "cracks,bonds,contacts\n";
  for (const auto& s : samples)
    specimen << s.time << ',' << s.force_incident << ',' << s.force_transmitted << ',' << s.velocity_incident << ','
             << s.velocity_transmitted << ',' << s.displacement_incident << ',' << s.displacement_transmitted << ','
             << s.cracks << ',' << s.bonds << ',' << s.contacts << '\n';

  std::size_t tension = 0, shear = 0, softened = 0;
  for (const auto& e : test.specimen().cracks().events())
    (e.mode == contact::BreakMode::tension ? tension : e.mode == contact::BreakMode::shear ? shear : softened) += 1;
  std::vector<std::size_t> cracks_by_group(test.specimen().groups().groups().size(), 0);
  for (std::uint32_t g = 0; g < cracks_by_group.size(); ++g) cracks_by_group[g] = test.specimen().cracks().count(g);
  // Residual-contact ratio (docs/study.md §7): contacts at the end over those at the first DEM
  // step (bonds plus the touching unbonded pairs the first step detects).
  const std::vector<std::size_t> contacts_after = test.specimen().contact_count_by_group();
  const double residual_contact_ratio =
      samples.empty() || samples.front().contacts == 0
          ? 0.0
          : static_cast<double>(samples.back().contacts) / static_cast<double>(samples.front().contacts);
  const double wall_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const shpb::SpecimenSummary& s3 = w.three_wave;
  Json results = {
      {"sfrcdem_version", version_string},
      {"config", config},
      {"stress_measure", "three-wave (gauges); platen and two-wave values under their own keys"},
      {"peak_stress_pa", s3.peak_stress},
      {"strain_at_peak", s3.strain_at_peak},
      {"strain_rate_per_s", r.strain_rate},
      {"strain_rate_definition", "plateau: mean rate from 10 % of the peak stress to the peak (docs/shpb.md §5)"},
      {"strain_rate_at_peak_per_s", s3.strain_rate_at_peak},
      {"max_equilibrium_r_before_peak", s3.max_equilibrium_factor},
      {"equilibrium_time_s", s3.equilibrium_time},
      {"static_strength_pa", fcs.known() ? Json(fcs.value) : Json(nullptr)},
      {"static_strength_source", fcs.source},
      {"dif_reported", fcs.known()},
      {"static_strength_note", fcs.note},
      {"static_strength", lab::to_json(fcs)},
      {"dif", r.dif},
      {"dif_ceb_fip_1990", r.dif_ceb_fip_1990},
      {"dif_fib_mc2010", r.dif_fib_mc2010},
      {"dif_tedesco_ross_1998", r.dif_tedesco_ross_1998},
      {"three_wave", summary_json(s3)},
      {"two_wave", summary_json(w.two_wave)},
      {"platens", summary_json(r.platens.summary)},
      {"specimen",
       {{"source", source.built ? "built" : "loaded"},
        {"specimen_file", config.at("specimen_file")},
        {"particles", s.particles.size()},
        {"aggregates", s.aggregates.size()},
        {"fibers", s.fibers.size()},
        {"aggregate_volume_fraction", s.report.aggregate_volume_fraction.achieved},
        {"fiber_volume_fraction", s.report.fiber_volume_fraction.achieved},
        {"matrix_porosity", s.report.matrix_porosity.achieved},
        {"length_m", test.specimen_length()},
        {"area_m2", test.specimen_area()},
        {"bonds_installed", bonds},
        {"bonds_intact_at_end", test.specimen().bond_count()},
        {"cracks", test.specimen().cracks().size()},
        {"cracks_tension", tension},
        {"cracks_shear", shear},
        {"cracks_softening_exhausted", softened},
        {"cracks_by_group", by_group(test.specimen(), cracks_by_group)},
        {"bonds_by_group_before", by_group(test.specimen(), bonds_before)},
        {"bonds_by_group_after", by_group(test.specimen(), test.specimen().bond_count_by_group())},
        {"contacts_by_group_at_end", by_group(test.specimen(), contacts_after)},
        {"residual_contact_ratio", residual_contact_ratio}}},
      {"numerics",
       {{"time_step_s", test.time_step()},
        {"courant_number", test.courant_number()},
        {"incident_bar_cells", test.incident_bar().cell_count()},
        {"transmitted_bar_cells", test.transmitted_bar().cell_count()},
        {"bar_steps", test.bar_steps()},
        {"dem_steps", test.dem_steps()},
        {"dem_start_time_s", test.dem_start_time()},
        {"dem_end_time_s", test.dem_end_time()},
        {"pulse_duration_s", test.pulse_duration()},
        {"analysis_window_s", w.duration},
        {"platen_stiffness_usage", test.platen_stiffness_usage()},
        {"threads_requested", opt.threads},
        {"threads_used", core::threads_used(opt.threads)},
        // The DEM steps' wall time by phase (this process's steps); the rest of wall_time_s.shpb
        // is the bars, the records and the checkpoints.
        {"dem_phase_times_s", examples::phase_times_json(test.specimen().phase_times())}}},
      {"energy_j",
       {{"pulse", energy.input},
        {"bars", energy.bars},
        {"quiet_end", energy.quiet_end},
        {"specimen", energy.specimen},
        {"specimen_dissipated", test.specimen().energy().dissipated()},
        {"specimen_broken_bonds", test.specimen().energy().broken},
        {"residual", energy.residual()}}},
      {"specimen_end", lab::write_specimen_outputs(test.specimen(), test.history(), out)},
      {"resumed", opt.resume},
      {"wall_time_s", {{"specimen", source.seconds}, {"shpb", test.wall_seconds()}, {"total", wall_total}}},
      {"warnings", r.warnings},
  };
  io::write_file_atomically(out / "gauges.csv", gauges.str());
  io::write_file_atomically(out / "history.csv", history.str());
  io::write_file_atomically(out / "specimen.csv", specimen.str());
  io::write_file_atomically(out / "specimen_history.csv", test.history().csv());
  io::write_file_atomically(out / "results.json", results.dump(2) + "\n");
  std::filesystem::remove(checkpoint);  // the outputs are complete: nothing left to resume
  if (!opt.quiet) {
    std::printf("shpb: %zu particles, peak %.4g MPa at strain %.4g, plateau rate %.4g 1/s, max R before peak %.3f, "
                "DIF %.3f (f_cs %.4g MPa; CEB %.3f, MC2010 %.3f, T&R %.3f), %zu cracks, %.1f s; wrote %s\n",
                s.particles.size(), s3.peak_stress / 1e6, s3.strain_at_peak, r.strain_rate, s3.max_equilibrium_factor,
                r.dif, r.static_strength / 1e6, r.dif_ceb_fip_1990, r.dif_fib_mc2010, r.dif_tedesco_ross_1998,
                test.specimen().cracks().size(), wall_total, opt.out_dir.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::run_example("shpb", kDefaultConfig, "out/shpb", argc, argv, run, /*checkpointing=*/true);
}
