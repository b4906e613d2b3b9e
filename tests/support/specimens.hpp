#pragma once
// Built specimens that several tests share (built once per test program).
#include <string>
#include <vector>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/lab/uniaxial_compression_params.hpp"
#include "sfrcdem/specimen/builder.hpp"

namespace sfrcdem::testing {

/// Cylinder Ø16 × 24 mm with 25 % of 3–5 mm aggregates and 2 % of 10-ball fibres (r 0.4 mm):
/// every phase and every interface of the SFRC model in a few thousand particles.
inline const specimen::Specimen& four_phase_specimen() {
  static const specimen::Specimen s = specimen::build_specimen(specimen::spec_from_json(io::Json::parse(R"({
    "seed": 11,
    "domain": {"shape": "cylinder", "diameter": 0.016, "height": 0.024},
    "aggregate": {"volume_fraction": 0.25, "sieve_curve": [[0.003, 0], [0.005, 100]]},
    "fiber": {"volume_fraction": 0.02, "balls_per_fiber": 10, "ball_radius": 0.0004, "placement": "after_aggregates"},
    "matrix": {"target_porosity": 0.49}
  })")));
  return s;
}

/// The contact groups of the SFRC model's three phases.
inline const std::vector<std::string> kSfrcGroupNames = {"matrix-matrix",   "matrix-aggregate", "fiber-matrix",
                                                         "fiber-fiber",     "fiber-aggregate",  "aggregate-aggregate"};

/// The calibrated table at 40 % of its strengths, so every interface cracks within a short run.
inline specimen::SpecimenGroups weak_calibrated_groups() {
  return lab::scale_group_strengths(io::calibrated_group_table(), kSfrcGroupNames, 0.4);
}

/// A short compression of the four-phase specimen to 70 % of its peak after it (at most 0.6 %).
inline lab::UniaxialCompressionParams short_compression_params() {
  lab::UniaxialCompressionParams p;
  p.platen_speed = 0.6;
  p.max_axial_strain = 0.006;
  p.post_peak_stress_fraction = 0.7;
  p.record_interval = 50;
  p.relax_steps = 500;
  return p;
}

}  // namespace sfrcdem::testing
