#pragma once
// What sets up an SHPB test (shpb/split_hopkinson_bar.hpp, docs/shpb.md): the bars, the gauges,
// the incident source (a prescribed pulse, an elastic striker or a rigid one), the specimen's
// window and strides, with their validation; and the options of a run (progress, checkpoints).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <variant>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/shpb/bar.hpp"
#include "sfrcdem/shpb/pulse.hpp"
#include "sfrcdem/shpb/striker.hpp"

namespace sfrcdem::shpb {

enum class SourceKind { pulse, elastic_striker, rigid_striker };

/// A flat (or, with an area profile, shaped) elastic striker bar hitting the incident bar.
struct ElasticStrikerParams {
  BarParams bar;                 ///< the striker; its cell_size is set from the time step
  double impact_velocity = 0.0;  ///< V [m/s] along +x
  double gap = 0.0;              ///< initial gap to the incident bar [m]
  Bar::AreaProfile area = {};    ///< A(x) from the striker's rear [m²]; empty = uniform
};

/// What launches the incident wave (docs/shpb.md §4).
struct IncidentSource {
  SourceKind kind = SourceKind::pulse;
  StrainPulse pulse = HalfSinePulse{};  ///< kind = pulse: ε(t) prescribed at the impact end
  ElasticStrikerParams striker;         ///< kind = elastic_striker
  RigidStrikerParams rigid_striker;     ///< kind = rigid_striker
};

struct SplitHopkinsonBarParams {
  BarParams incident_bar;                   ///< E, ρ, diameter, length; cell_size is set from the time step
  BarParams transmitted_bar;                ///< likewise
  double incident_gauge_position = -1.0;    ///< a [m] from the impact end; < 0 = mid-bar (the study's)
  double transmitted_gauge_position = -1.0; ///< x_T [m] from the specimen face; < 0 = mid-bar
  bool quiet_transmitted_end = true;        ///< non-reflecting far end (the study's); false = free
  IncidentSource source;
  Vec3 axis = Vec3::UnitX();                ///< bar line (+x) in particle coordinates
  double specimen_area = 0.0;               ///< A_s [m²] for stresses (nominal section)
  double specimen_length = 0.0;             ///< L_s [m] for strains; 0 = distance between the platens
  double time_step = 0.0;                   ///< common Δt [s]; 0 = time_step_safety × specimen critical step
  double time_step_safety = 0.5;            ///< [-], used when time_step is 0
  double specimen_duration = 0.0;           ///< DEM window from the front's arrival [s]; 0 = auto (header)
  double static_strength = 0.0;             ///< f_cs [Pa] for the DIF; 0 = no DIF
  double platen_stiffness_margin = 2.0;     ///< bar end cells sized for this × the face-contact estimate [-]
  int record_stride = 1;                    ///< platen/crack record every this many DEM steps
  int history_stride = 50;                  ///< specimen history row (observe/specimen_history.hpp) every this many DEM steps

  void validate(std::string_view context = "") const {
    const std::string c(context);
    auto bar_ok = [&](BarParams b, const std::string& name) {
      b.cell_size = b.length;  // set from the time step later; keep validate() about the rest
      b.validate(c + name + ".");
      require_positive(c + name + ".diameter", b.diameter);
    };
    bar_ok(incident_bar, "incident_bar");
    bar_ok(transmitted_bar, "transmitted_bar");
    require(std::isfinite(incident_gauge_position) && incident_gauge_position <= incident_bar.length,
            c + "incident_gauge_position", "<= incident_bar.length (or < 0 for mid-bar)", incident_gauge_position);
    require(std::isfinite(transmitted_gauge_position) && transmitted_gauge_position <= transmitted_bar.length,
            c + "transmitted_gauge_position", "<= transmitted_bar.length (or < 0 for mid-bar)",
            transmitted_gauge_position);
    for (int k = 0; k < 3; ++k) require_finite(c + "axis", axis[k]);
    require(axis.norm() > 0, c + "axis", "a non-zero vector", axis.norm());
    require_positive(c + "specimen_area", specimen_area);
    require_non_negative(c + "specimen_length", specimen_length);
    require_non_negative(c + "time_step", time_step);
    require(time_step_safety > 0 && time_step_safety <= 1, c + "time_step_safety", "in (0, 1]", time_step_safety);
    require_non_negative(c + "specimen_duration", specimen_duration);
    require_non_negative(c + "static_strength", static_strength);
    require(platen_stiffness_margin >= 1 && std::isfinite(platen_stiffness_margin), c + "platen_stiffness_margin",
            ">= 1", platen_stiffness_margin);
    require(record_stride >= 1, c + "record_stride", ">= 1", record_stride);
    require(history_stride >= 1, c + "history_stride", ">= 1", history_stride);
    switch (source.kind) {
      case SourceKind::pulse: validate_pulse(source.pulse, c + "source.pulse."); break;
      case SourceKind::elastic_striker: {
        BarParams s = source.striker.bar;
        s.cell_size = s.length;
        s.validate(c + "source.striker.");
        if (!source.striker.area) require_positive(c + "source.striker.diameter", s.diameter);
        require_finite(c + "source.striker.impact_velocity", source.striker.impact_velocity);
        require_non_negative(c + "source.striker.gap", source.striker.gap);
        break;
      }
      case SourceKind::rigid_striker: source.rigid_striker.validate(c + "source.rigid_striker."); break;
    }
  }
};

struct ShpbRunOptions {
  bool progress = false;          ///< progress lines on stderr
  double progress_interval_s = 2.0;
  bool print_warnings = true;     ///< pulse-overlap and set-up warnings on stderr before the run
  /// Checkpoints (save_checkpoint) to this file while running, written atomically; empty = none.
  std::filesystem::path checkpoint_path;
  double checkpoint_interval_s = 600.0;   ///< wall seconds between checkpoints (> 0)
  std::uint64_t checkpoint_every_dem_steps = 0;  ///< also every this many DEM steps (0 = not by steps)
};

}  // namespace sfrcdem::shpb
