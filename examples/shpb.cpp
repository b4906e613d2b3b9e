// shpb — split-Hopkinson-pressure-bar test of a bonded DEM specimen (docs/shpb.md §8).
// The specimen builder for SFRC (aggregates + fibres + matrix) is not available yet, so the
// specimen is a cylinder of cement matrix (mortar): balls of radius 0.45–0.72 mm
// (SEED-SUMMARY §1) packed by radius expansion inside a rigid cylinder with two end walls,
// then bonded with the linear parallel bond and the matrix micro-parameters of SEED-SUMMARY
// §2, and put between FD bars (shpb/split_hopkinson_bar.hpp).
//
// Packing (radius expansion, as PFC's bonded-particle model does it): radii are drawn uniformly
// in [radius_min, radius_max] until the balls' volume is solid_fraction of the cylinder; the
// balls start at random positions with radii scaled down to a 0.3 solid fraction and grow in
// growth_stages equal steps, each followed by steps_per_stage steps of frictionless contacts
// with local damping (a soft packing modulus, so the step is large); a final relaxation uses the
// matrix contact modulus so the remaining overlaps are those of the real contacts. Bonds go on
// every pair whose gap is ≤ bond_gap_m. The confinement is removed for the test: the lateral
// surface is free, the platens replace the end walls.
//
//   shpb [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
// Writes DIR/results.json, DIR/gauges.csv (gauge strains), DIR/history.csv (stress, strain,
// strain rate, forces and R on the face clock), DIR/specimen.csv (platen forces, velocities,
// displacements, crack, bond and contact counts per DEM step).
// The DIF uses static_strength_pa; the default 40 MPa is a placeholder: the true static
// strength of the specimen must come from the quasi-static compression test of the same
// specimen.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sfrcdem/boundary/bar_interface.hpp>
#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/json_params.hpp>
#include <sfrcdem/sfrcdem.hpp>
#include <sfrcdem/shpb/split_hopkinson_bar.hpp>

using namespace sfrcdem;
using io::Json;

namespace {

// Default: a Ø20 × 10 mm mortar disc (about 2,200 balls) between Ø20 mm steel bars. With the
// study's matrix bonds (σ̄c 250 MPa, c̄ 350 MPa) the disc carries about 400 MPa (VALIDATION §6.2
// "red flag"), so the incident pulse is a slow ramp to 525 MPa (ε 2.5e-3): a ramp keeps the
// strain rate of a nearly linear specimen constant, ε̇ ≈ (E_bar/E_s)·dε_I/dt ≈ 100 1/s here,
// and R small. The 2.4 m incident bar keeps the 420 µs pulse clear of its reflection.
const char* kDefaultConfig = R"({
  "seed": 1,
  "specimen": {
    "diameter_m": 0.020,
    "length_m": 0.010,
    "radius_min_m": 0.00045,
    "radius_max_m": 0.00072,
    "density_kg_m3": 3000.0,
    "bond_gap_m": 2.0e-5
  },
  "packing": {
    "solid_fraction": 0.62,
    "growth_stages": 20,
    "steps_per_stage": 200,
    "final_steps": 1500,
    "effective_modulus": 1.0e9,
    "local_damping": 0.7,
    "target_stress_pa": 0.5e6
  },
  "matrix": {
    "effective_modulus": 10.0e9,
    "stiffness_ratio": 1.5,
    "friction": 0.5,
    "normal_damping_ratio": 0.2,
    "shear_damping_ratio": 0.2,
    "bond_effective_modulus": 24.0e9,
    "bond_stiffness_ratio": 1.5,
    "bond_tensile_strength": 250.0e6,
    "bond_cohesion": 350.0e6,
    "bond_friction_angle": 45.0,
    "bond_radius_multiplier": 1.0,
    "moment_contribution_factor": 1.0
  },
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
    "amplitude": 2.5e-3,
    "rise_time_s": 350.0e-6,
    "plateau_time_s": 50.0e-6,
    "fall_time_s": 20.0e-6
  },
  "time_step_safety": 0.5,
  "specimen_duration_s": 0.0,
  "static_strength_pa": 40.0e6,
  "record_stride": 1
})";

struct Options {
  std::string config_path, out_dir = "out/shpb";
  int threads = 1;
  bool quiet = false, print_default = false;
};

Options parse_arguments(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) throw InputError(arg + " needs a value");
      return argv[++a];
    };
    if (arg == "--out") o.out_dir = value();
    else if (arg == "--threads") {
      const std::string v = value();
      try {
        std::size_t used = 0;
        o.threads = std::stoi(v, &used);
        if (used != v.size()) throw std::invalid_argument(v);
      } catch (const std::exception&) {
        throw InputError("--threads must be a whole number, got '" + v + "'");
      }
    } else if (arg == "--quiet") o.quiet = true;
    else if (arg == "--print-default-config") o.print_default = true;
    else if (!arg.empty() && arg[0] == '-') throw InputError("unknown option " + arg);
    else if (!o.config_path.empty()) throw InputError("more than one config file given (" + arg + ")");
    else o.config_path = arg;
  }
  if (o.threads < 1) throw InputError("--threads must be >= 1");
  return o;
}

// ---- configuration ---------------------------------------------------------------------
Json read_config(const std::string& path) {
  Json config = Json::parse(kDefaultConfig);
  if (path.empty()) return config;
  std::ifstream in(path);
  if (!in) throw InputError("cannot open config " + path);
  Json user;
  try {
    user = Json::parse(in);
  } catch (const Json::parse_error& e) {
    throw InputError("config " + path + " is not valid JSON: " + e.what());
  }
  if (!user.is_object()) throw InputError("config " + path + " must be a JSON object");
  config.merge_patch(user);
  // A source of another kind has other keys: take the user's source whole, not merged.
  if (user.contains("source")) config["source"] = user["source"];
  return config;
}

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
const Json& object(const Json& j, const std::string& path, const std::string& key) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(path + "." + key + " is missing");
  if (!it->is_object()) throw InputError(path + "." + key + " must be a JSON object");
  return *it;
}

struct SpecimenConfig {
  double diameter, length, r_min, r_max, density, bond_gap;
  double solid_fraction, packing_modulus, packing_modulus_final = 0.0, local_damping, target_stress;
  int growth_stages, steps_per_stage, final_steps;
};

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

// ---- packing ---------------------------------------------------------------------------
using PackWall = boundary::PlaneWall<contact::Linear>;
using PackSide = boundary::CylinderWall<contact::Linear>;
using PackSim = Simulation<ContactLaws<contact::Linear>, integrator::CentralDifference, PackWall, PackWall, PackSide>;

double uniform01(std::mt19937_64& rng) { return std::ldexp(static_cast<double>(rng() >> 11), -53); }

struct Packing {
  std::vector<Vec3> position;
  std::vector<double> radius;
  double wall_pressure = 0.0;  ///< mean normal stress on the vessel after relaxation [Pa]
  double seconds = 0.0;
};

/// `steps` damped steps of frictionless contacts of modulus `modulus` inside the vessel, radii
/// `scale` × the drawn ones; returns the mean compressive stress on the two end walls [Pa].
double relax(Packing& pk, const SpecimenConfig& c, double scale, double modulus, int steps) {
  const double radius = 0.5 * c.diameter, height = c.length;
  core::ParticleStore store;
  store.reserve(pk.radius.size());
  for (std::size_t i = 0; i < pk.radius.size(); ++i) {
    core::BallSpec b;
    b.position = pk.position[i];
    b.radius = scale * pk.radius[i];
    b.density = c.density;
    store.add_ball(b);
  }
  contact::LinearParams lp;
  lp.effective_modulus = modulus;
  lp.stiffness_ratio = 1.5;
  core::GroupTable<contact::Linear> groups({"matrix"});
  groups.set_unbonded<contact::Linear>(0, 0, lp);
  PackSim sim(std::move(store), std::move(groups), integrator::CentralDifference{c.local_damping},
              PackWall(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, lp, "bottom"),
              PackWall(boundary::Plane{Vec3(0, 0, height), -Vec3::UnitZ()}, lp, "top"),
              PackSide(boundary::CylinderInside{Vec3::Zero(), Vec3::UnitZ(), radius}, lp, "side"));
  // The step below bounds the stiffest contact; overlaps of the random start are large, so the
  // engine's contact-based check (which would throw on them) is not the right guard here.
  sim.options().check_time_step = false;
  // Stiffest contact: the largest ball on a wall, k = π r E* (deformability, L = r), on the
  // smallest ball's mass; the safety 0.2 covers several contacts per ball.
  double r_lo = std::numeric_limits<double>::infinity(), r_hi = 0.0;
  for (double r : pk.radius) r_lo = std::min(r_lo, scale * r), r_hi = std::max(r_hi, scale * r);
  const double m_min = c.density * 4.0 / 3.0 * std::numbers::pi * std::pow(r_lo, 3);
  const double dt = 0.2 * std::sqrt(m_min / (std::numbers::pi * r_hi * modulus));
  for (int s = 0; s < steps; ++s) sim.step(dt);
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < pk.radius.size(); ++i) pk.position[i] = p.position(i);
  const double area = std::numbers::pi * radius * radius;
  return 0.5 * (sim.boundary<0>().normal_stress(area) + sim.boundary<1>().normal_stress(area));
}

Packing pack(const SpecimenConfig& c, std::uint64_t seed, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  std::mt19937_64 rng(seed);
  const double radius = 0.5 * c.diameter, height = c.length;
  const double target = c.solid_fraction * std::numbers::pi * radius * radius * height;
  Packing pk;
  double volume = 0.0;
  while (volume < target) {
    const double r = c.r_min + (c.r_max - c.r_min) * uniform01(rng);
    pk.radius.push_back(r);
    volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  // Random start at a 0.3 solid fraction (radii scaled by f0), then growth to 1.
  const double f0 = std::cbrt(0.3 / c.solid_fraction);
  for (double r : pk.radius) {
    const double rs = f0 * r;
    require(radius > 2 * rs && height > 2 * rs, "config.specimen.diameter_m", "> 2 radius_max_m (and length_m too)",
            c.diameter);
    const double rho = (radius - rs) * std::sqrt(uniform01(rng)), phi = 2.0 * std::numbers::pi * uniform01(rng);
    pk.position.emplace_back(rho * std::cos(phi), rho * std::sin(phi), rs + (height - 2 * rs) * uniform01(rng));
  }
  for (int s = 0; s <= c.growth_stages; ++s) {
    const double scale = f0 + (1.0 - f0) * s / c.growth_stages;
    relax(pk, c, scale, c.packing_modulus, c.steps_per_stage);
    if (progress && (s % 5 == 0 || s == c.growth_stages))
      std::fprintf(stderr, "shpb: packing %zu balls, stage %d/%d (radius scale %.3f)\n", pk.radius.size(), s,
                   c.growth_stages, scale);
  }
  pk.wall_pressure = relax(pk, c, 1.0, c.packing_modulus_final, c.final_steps);
  // Locked-in stress (PC2004's "install isotropic stress" step, here a reduction): shrink all
  // radii by α and relax, until the end walls carry at most target_stress. For a fixed contact
  // network σ ≈ Z φ E* δ/(8 r) ≈ 0.9 E* α (Z ≈ 6, φ ≈ 0.6), so α = (p − p_target/2)/E*; contacts
  // open as the radii shrink, so each pass removes less than that and the stress falls
  // geometrically onto the target from above instead of overshooting into a looser packing
  // (a pass of twice that α ended at a tenth of the target and 8 % fewer bonds). Bonds
  // installed on a stressed packing keep that stress, and releasing the vessel would crack them
  // before any loading.
  double scale = 1.0;
  for (int k = 0; k < 20 && pk.wall_pressure > c.target_stress; ++k) {
    scale *= 1.0 - (pk.wall_pressure - 0.5 * c.target_stress) / c.packing_modulus_final;
    pk.wall_pressure = relax(pk, c, scale, c.packing_modulus_final, std::max(1, c.final_steps / 3));
    if (progress)
      std::fprintf(stderr, "shpb: locked-in stress reduction %d: radius scale %.5f, end-wall stress %.3g Pa\n", k + 1,
                   scale, pk.wall_pressure);
  }
  for (double& r : pk.radius) r *= scale;
  pk.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return pk;
}

// ---- the test ----------------------------------------------------------------------------
using Platen = boundary::BarInterface<contact::Linear>;
using Laws = ContactLaws<contact::Linear, contact::LinearParallelBond>;
using Specimen = Simulation<Laws, integrator::VelocityVerlet, Platen, Platen>;
using Shpb = shpb::SplitHopkinsonBar<Specimen>;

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

int run(const Options& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Json config = read_config(opt.config_path);
  io::require_keys(config, "config",
                   {"seed", "specimen", "packing", "matrix", "platen_contact", "incident_bar", "transmitted_bar",
                    "source", "time_step_safety", "specimen_duration_s", "static_strength_pa", "record_stride"});
  if (!config.at("seed").is_number_unsigned()) throw InputError("config.seed must be a whole number >= 0");
  const auto seed = config.at("seed").get<std::uint64_t>();

  const Json& js = object(config, "config", "specimen");
  io::require_keys(js, "config.specimen", {"diameter_m", "length_m", "radius_min_m", "radius_max_m", "density_kg_m3",
                                           "bond_gap_m"});
  const Json& jp = object(config, "config", "packing");
  io::require_keys(jp, "config.packing", {"solid_fraction", "growth_stages", "steps_per_stage", "final_steps",
                                          "effective_modulus", "local_damping", "target_stress_pa"});
  SpecimenConfig sc;
  sc.diameter = positive(js, "config.specimen", "diameter_m");
  sc.length = positive(js, "config.specimen", "length_m");
  sc.r_min = positive(js, "config.specimen", "radius_min_m");
  sc.r_max = positive(js, "config.specimen", "radius_max_m");
  require(sc.r_max >= sc.r_min, "config.specimen.radius_max_m", ">= radius_min_m", sc.r_max);
  sc.density = positive(js, "config.specimen", "density_kg_m3");
  sc.bond_gap = io::number(js, "config.specimen", "bond_gap_m");
  require_non_negative("config.specimen.bond_gap_m", sc.bond_gap);
  sc.solid_fraction = positive(jp, "config.packing", "solid_fraction");
  require(sc.solid_fraction > 0.3 && sc.solid_fraction < 0.7, "config.packing.solid_fraction", "in (0.3, 0.7)",
          sc.solid_fraction);
  sc.growth_stages = whole(jp, "config.packing", "growth_stages", 1);
  sc.steps_per_stage = whole(jp, "config.packing", "steps_per_stage", 1);
  sc.final_steps = whole(jp, "config.packing", "final_steps", 0);
  sc.packing_modulus = positive(jp, "config.packing", "effective_modulus");
  sc.local_damping = io::number(jp, "config.packing", "local_damping");
  sc.target_stress = positive(jp, "config.packing", "target_stress_pa");
  require(sc.local_damping >= 0 && sc.local_damping < 1, "config.packing.local_damping", "in [0, 1)", sc.local_damping);

  const auto matrix = io::params_from_json<contact::LinearParallelBondParams>(object(config, "config", "matrix"),
                                                                               "config.matrix");
  sc.packing_modulus_final = matrix.effective_modulus > 0 ? matrix.effective_modulus : sc.packing_modulus;
  const auto platen_law = io::params_from_json<contact::LinearParams>(object(config, "config", "platen_contact"),
                                                                      "config.platen_contact");
  const BarConfig ib = read_bar(object(config, "config", "incident_bar"), "config.incident_bar", false);
  const BarConfig tb = read_bar(object(config, "config", "transmitted_bar"), "config.transmitted_bar", true);
  shpb::SplitHopkinsonBarParams sp;
  sp.incident_bar = ib.bar;
  sp.transmitted_bar = tb.bar;
  sp.incident_gauge_position = ib.gauge;
  sp.transmitted_gauge_position = tb.gauge;
  sp.quiet_transmitted_end = tb.quiet;
  sp.source = read_source(object(config, "config", "source"), "config.source", ib.bar);
  sp.axis = Vec3::UnitZ();  // the packing vessel's axis
  sp.specimen_area = std::numbers::pi * 0.25 * sc.diameter * sc.diameter;
  sp.time_step_safety = io::number(config, "config", "time_step_safety");
  sp.specimen_duration = io::number(config, "config", "specimen_duration_s");
  require_non_negative("config.specimen_duration_s", sp.specimen_duration);
  sp.static_strength = positive(config, "config", "static_strength_pa");
  sp.record_stride = whole(config, "config", "record_stride", 1);
  sp.validate("config.");

  // 1. Pack the matrix balls.
  const Packing pk = pack(sc, seed, !opt.quiet);

  // 2. Bond them: matrix–matrix contacts are linear parallel bonds (SEED-SUMMARY §1).
  core::ParticleStore store;
  store.reserve(pk.radius.size());
  for (std::size_t i = 0; i < pk.radius.size(); ++i) {
    core::BallSpec b;
    b.position = pk.position[i];
    b.radius = pk.radius[i];
    b.density = sc.density;
    store.add_ball(b);
  }
  core::GroupTable<contact::Linear, contact::LinearParallelBond> groups({"matrix"});
  groups.set_unbonded<contact::Linear>(0, 0, matrix);
  groups.set_bonded<contact::LinearParallelBond>(0, 0, matrix);
  Specimen sim(std::move(store), std::move(groups), {}, Platen(platen_law, "incident_platen"),
               Platen(platen_law, "transmitted_platen"));
  const std::size_t bonds = sim.install_bonds(sc.bond_gap);
  std::vector<int> bonds_of(pk.radius.size(), 0);
  {
    const auto& cl = sim.contacts<contact::LinearParallelBond>();
    for (std::size_t k = 0; k < cl.size(); ++k)
      if (contact::LinearParallelBond::is_bonded(cl.state[k])) ++bonds_of[cl.i[k]], ++bonds_of[cl.j[k]];
  }
  const std::size_t unbonded = static_cast<std::size_t>(std::count(bonds_of.begin(), bonds_of.end(), 0));
  const double coordination = 2.0 * static_cast<double>(bonds) / static_cast<double>(pk.radius.size());
  if (!opt.quiet)
    std::fprintf(stderr, "shpb: packed %zu balls in %.1f s (end-wall stress %.3g Pa); %zu bonds, coordination %.2f, "
                 "%zu balls without a bond\n",
                 pk.radius.size(), pk.seconds, pk.wall_pressure, bonds, coordination, unbonded);

  // 3. The bars around it, and the test.
  Shpb test(sp, std::move(sim));
  if (!opt.quiet)
    std::fprintf(stderr, "shpb: dt %.4g s (Courant %.5f), bars %d + %d cells, pulse %.4g s, specimen window %.4g s\n",
                 test.time_step(), test.courant_number(), test.incident_bar().cell_count(),
                 test.transmitted_bar().cell_count(), test.pulse_duration(), test.specimen_duration());
  shpb::ShpbRunOptions ro;
  ro.progress = !opt.quiet;
  ro.print_warnings = true;
  const shpb::SplitHopkinsonResult r = test.run(ro);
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
             "platen_stress_pa\n";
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
    history << ',' << f1 << ',' << f2 << ',' << 0.5 * (f1 + f2) / sp.specimen_area << '\n';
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

  std::size_t tension = 0, shear = 0;
  for (const auto& e : test.specimen().cracks().events())
    (e.mode == contact::BreakMode::tension ? tension : shear) += 1;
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
      {"static_strength_pa", r.static_strength},
      {"static_strength_note", "placeholder unless set from the quasi-static test of the same specimen"},
      {"dif", r.dif},
      {"dif_ceb_fip_1990", r.dif_ceb_fip_1990},
      {"dif_fib_mc2010", r.dif_fib_mc2010},
      {"dif_tedesco_ross_1998", r.dif_tedesco_ross_1998},
      {"three_wave", summary_json(s3)},
      {"two_wave", summary_json(w.two_wave)},
      {"platens", summary_json(r.platens.summary)},
      {"specimen",
       {{"balls", pk.radius.size()},
        {"bonds_installed", bonds},
        {"bond_coordination_number", coordination},
        {"balls_without_bond", unbonded},
        {"packing_end_wall_stress_pa", pk.wall_pressure},
        {"length_m", test.specimen_length()},
        {"area_m2", test.specimen_area()},
        {"cracks", test.specimen().cracks().size()},
        {"cracks_tension", tension},
        {"cracks_shear", shear},
        {"bonds_intact_at_end", test.specimen().bond_count()}}},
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
        {"threads_used", 1}}},
      {"energy_j",
       {{"pulse", energy.input},
        {"bars", energy.bars},
        {"quiet_end", energy.quiet_end},
        {"specimen", energy.specimen},
        {"specimen_dissipated", test.specimen().energy().dissipated()},
        {"specimen_broken_bonds", test.specimen().energy().broken},
        {"residual", energy.residual()}}},
      {"wall_time_s", {{"packing", pk.seconds}, {"shpb", test.wall_seconds()}, {"total", wall_total}}},
      {"warnings", r.warnings},
  };
  const std::filesystem::path out(opt.out_dir);
  io::write_file_atomically(out / "gauges.csv", gauges.str());
  io::write_file_atomically(out / "history.csv", history.str());
  io::write_file_atomically(out / "specimen.csv", specimen.str());
  io::write_file_atomically(out / "results.json", results.dump(2) + "\n");
  if (!opt.quiet) {
    std::printf("shpb: %zu balls, peak %.4g MPa at strain %.4g, plateau rate %.4g 1/s, max R before peak %.3f, "
                "DIF %.3f (f_cs %.4g MPa; CEB %.3f, MC2010 %.3f, T&R %.3f), %zu cracks, %.1f s; wrote %s\n",
                pk.radius.size(), s3.peak_stress / 1e6, s3.strain_at_peak, r.strain_rate, s3.max_equilibrium_factor,
                r.dif, r.static_strength / 1e6, r.dif_ceb_fip_1990, r.dif_fib_mc2010, r.dif_tedesco_ross_1998,
                test.specimen().cracks().size(), wall_total, opt.out_dir.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options opt = parse_arguments(argc, argv);
    if (opt.print_default) {
      std::cout << Json::parse(kDefaultConfig).dump(2) << "\n";
      return 0;
    }
    return run(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shpb: %s\n", e.what());
    return 1;
  }
}
