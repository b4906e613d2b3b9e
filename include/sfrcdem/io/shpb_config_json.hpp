#pragma once
// The SHPB test of a DEM specimen read from its JSON config (the shpb program's, docs/shpb.md §8;
// the W4 bench's): the default config, the contact groups, the platens' law, the bar line and
// the incident source (the specimen: specimen/specimen_source.hpp). Every error names its
// config.* path.
//
// The default (data/shpb_default_config.json) is a Ø20 × 10 mm SFRC1 disc (1 % straight fibres)
// between Ø20 mm steel bars, about 4,700 particles: 25 % of 2.36–4.75 mm polyhedral aggregates
// (scaled to the disc: the study's 37 mm specimen takes 4.75–9.5 mm), fibres of 8 balls of
// r = 0.4 mm (6.4 mm, aspect 8: a 10 mm disc cannot hold the study's 30 mm fibres), matrix balls
// 0.45–0.72 mm at porosity 0.50 (the jamming porosity of this small mould, docs/specimen.md §2),
// with the calibrated groups (docs/calibration.md). The incident wave is a ramp to 1.0e-3
// (210 MPa in the bar) over 100 µs, which for this specimen gives about 110 1/s. The 2.4 m
// incident bar keeps the pulse clear of its reflection at the gauge. f_cs: the compression test
// of a Ø20 × 40 mm cylinder of the same mix (lab/static_strength.hpp).
#include <cmath>
#include <string>
#include <string_view>

#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/data/shpb_default_config.hpp"
#include "sfrcdem/io/config_file.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/shpb/shpb_params.hpp"
#include "sfrcdem/sfrc_laws.hpp"

namespace sfrcdem::io {

/// The shpb program's default config (data/shpb_default_config.json).
inline std::string_view shpb_default_config() { return data::shpb_default_config_json; }

/// The config of an SHPB run: the default with the file at `path` merged over it. A specimen
/// spec, a pulse, a group table and a static-strength source are replaced whole (their keys
/// depend on a choice inside them); absent spec keys take the builder's defaults.
inline Json read_shpb_config(const std::string& path) {
  return read_config(shpb_default_config(), path, {"specimen", "source", "groups", "static_strength"});
}

namespace detail_shpb {
inline double positive(const Json& j, const std::string& path, const std::string& key) {
  const double v = number(j, path, key);
  require_positive(path + "." + key, v);
  return v;
}
inline int whole(const Json& j, const std::string& path, const std::string& key, int min) {
  const double v = number(j, path, key);
  require(v >= min && v == std::floor(v) && v < 1e9, path + "." + key, "a whole number >= " + std::to_string(min), v);
  return static_cast<int>(v);
}
}  // namespace detail_shpb

/// One bar of the line: steel, size, gauge position and (transmitted bar) its far end.
struct BarConfig {
  shpb::BarParams bar;
  double gauge = -1.0;  ///< gauge position from the specimen end [m]; < 0: none
  bool quiet = true;    ///< non-reflecting far end (transmitted bar)
};

inline BarConfig bar_from_json(const Json& j, const std::string& path, bool transmitted) {
  using detail_shpb::positive;
  if (transmitted)
    require_keys(j, path, {"youngs_modulus_pa", "density_kg_m3", "diameter_m", "length_m", "gauge_position_m",
                           "quiet_far_end"});
  else
    require_keys(j, path, {"youngs_modulus_pa", "density_kg_m3", "diameter_m", "length_m", "gauge_position_m"});
  BarConfig b;
  b.bar.youngs_modulus = positive(j, path, "youngs_modulus_pa");
  b.bar.density = positive(j, path, "density_kg_m3");
  b.bar.diameter = positive(j, path, "diameter_m");
  b.bar.length = positive(j, path, "length_m");
  b.bar.cell_size = b.bar.length;  // set from the time step by SplitHopkinsonBar
  if (j.contains("gauge_position_m")) {
    b.gauge = number(j, path, "gauge_position_m");
    require(b.gauge >= 0 && b.gauge <= b.bar.length, path + ".gauge_position_m", "in [0, length_m]", b.gauge);
  }
  if (transmitted && j.contains("quiet_far_end")) {
    if (!j.at("quiet_far_end").is_boolean()) throw InputError(path + ".quiet_far_end must be true or false");
    b.quiet = j.at("quiet_far_end").get<bool>();
  }
  return b;
}

/// The incident wave: a pulse (trapezoid, half sine, table) or a striker (elastic flat striker
/// of the incident bar's steel, rigid striker).
inline shpb::IncidentSource incident_source_from_json(const Json& j, const std::string& path, const shpb::BarParams& incident) {
  using detail_shpb::positive;
  if (!j.is_object()) throw InputError(path + " must be a JSON object");
  if (!j.contains("kind") || !j.at("kind").is_string())
    throw InputError(path + ".kind must be one of \"trapezoid\", \"half_sine\", \"table\", \"flat_striker\", \"rigid_striker\"");
  const std::string kind = j.at("kind").get<std::string>();
  shpb::IncidentSource s;
  if (kind == "trapezoid") {
    require_keys(j, path, {"kind", "amplitude", "rise_time_s", "plateau_time_s", "fall_time_s"});
    shpb::TrapezoidPulse p;
    p.amplitude = positive(j, path, "amplitude");
    p.rise_time = number(j, path, "rise_time_s");
    p.plateau_time = number(j, path, "plateau_time_s");
    p.fall_time = number(j, path, "fall_time_s");
    p.validate(path + ".");
    s.kind = shpb::SourceKind::pulse;
    s.pulse = p;
  } else if (kind == "half_sine") {
    require_keys(j, path, {"kind", "amplitude", "duration_s"});
    s.kind = shpb::SourceKind::pulse;
    s.pulse = shpb::HalfSinePulse{positive(j, path, "amplitude"), positive(j, path, "duration_s"), 0.0};
  } else if (kind == "table") {
    // Any measured or designed incident wave: ε(t) by linear interpolation, 0 outside.
    require_keys(j, path, {"kind", "times_s", "strains"});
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
    require_keys(j, path, {"kind", "length_m", "diameter_m", "impact_velocity_m_s"});
    s.kind = shpb::SourceKind::elastic_striker;
    s.striker.bar = incident;
    s.striker.bar.length = positive(j, path, "length_m");
    s.striker.bar.diameter = j.contains("diameter_m") ? positive(j, path, "diameter_m") : incident.diameter;
    s.striker.bar.cell_size = s.striker.bar.length;
    s.striker.impact_velocity = positive(j, path, "impact_velocity_m_s");
  } else if (kind == "rigid_striker") {
    require_keys(j, path, {"kind", "mass_kg", "impact_velocity_m_s", "contact_stiffness_n_m"});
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

/// The test's set-up from the merged config: the contact groups, the platens' law and the bar
/// line (not the specimen, which is built or loaded, nor the static strength, which may need a
/// compression test, nor the specimen area, which comes with the specimen).
struct ShpbSetup {
  SfrcGroups groups;  ///< = specimen::SpecimenGroups
  contact::LinearParams platen_law;
  shpb::SplitHopkinsonBarParams sp;
};
inline ShpbSetup shpb_setup_from_json(const Json& config) {
  using detail_shpb::whole;
  require_keys(config, "config",
               {"description", "specimen", "specimen_file", "groups", "platen_contact", "incident_bar", "transmitted_bar",
                "source", "time_step_safety", "specimen_duration_s", "static_strength", "record_stride", "history_stride",
                "vtk"});
  ShpbSetup c{study_or_group_table(config.at("groups"), "config.groups"),
              params_from_json<contact::LinearParams>(required_object(config, "config", "platen_contact"),
                                                      "config.platen_contact"),
              {}};
  shpb::SplitHopkinsonBarParams& sp = c.sp;
  const BarConfig ib = bar_from_json(required_object(config, "config", "incident_bar"), "config.incident_bar", false);
  const BarConfig tb = bar_from_json(required_object(config, "config", "transmitted_bar"), "config.transmitted_bar", true);
  sp.incident_bar = ib.bar;
  sp.transmitted_bar = tb.bar;
  sp.incident_gauge_position = ib.gauge;
  sp.transmitted_gauge_position = tb.gauge;
  sp.quiet_transmitted_end = tb.quiet;
  sp.source = incident_source_from_json(required_object(config, "config", "source"), "config.source", ib.bar);
  sp.axis = Vec3::UnitZ();  // the mould's axis
  sp.time_step_safety = number(config, "config", "time_step_safety");
  sp.specimen_duration = number(config, "config", "specimen_duration_s");
  require_non_negative("config.specimen_duration_s", sp.specimen_duration);
  sp.record_stride = whole(config, "config", "record_stride", 1);
  if (config.contains("history_stride")) sp.history_stride = whole(config, "config", "history_stride", 1);
  return c;
}

}  // namespace sfrcdem::io
