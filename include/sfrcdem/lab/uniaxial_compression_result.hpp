#pragma once
// What the quasi-static compression test (lab/uniaxial_compression.hpp) measures: its samples,
// its figures, and their JSON and CSV forms (results.json, stress_strain.csv).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/io/energy_report_json.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/lab/lab_common.hpp"
#include "sfrcdem/observe/energy_ledger.hpp"
#include "sfrcdem/observe/specimen_history.hpp"

namespace sfrcdem::lab {

/// One sample of the curves.
struct CompressionSample {
  std::uint64_t step = 0;        ///< engine step count (seating stage included)
  double time = 0.0;             ///< [s] since the loading started
  double axial_strain = 0.0;     ///< ε_a [-], compression positive
  double axial_stress = 0.0;     ///< σ_a [Pa], compression positive
  double stress_bottom = 0.0;    ///< F_bottom/A0 [Pa]
  double stress_top = 0.0;       ///< F_top/A0 [Pa]
  double lateral_strain = 0.0;   ///< ε_l [-], extension positive
  std::vector<std::size_t> cracks;  ///< cumulative cracks, [group·kCrackModes + mode]: tension, shear, softening_exhausted
  std::vector<std::size_t> bonds;   ///< intact bonds per group
};

struct UniaxialCompressionResult {
  std::vector<std::string> group_names;
  std::vector<CompressionSample> samples;
  std::vector<std::size_t> bonds_initial;  ///< intact bonds per group before loading
  double youngs_modulus = std::numeric_limits<double>::quiet_NaN();  ///< E [Pa]
  double poisson_ratio = std::numeric_limits<double>::quiet_NaN();   ///< ν [-]
  double modulus_fit_r2 = std::numeric_limits<double>::quiet_NaN();  ///< R² of the E fit [-]
  std::size_t window_samples = 0;     ///< samples in the E, ν window
  double ucs = 0.0;                   ///< peak σ_a [Pa]
  double strain_at_peak = 0.0;        ///< [-]
  double time_at_peak = 0.0;          ///< [s]
  std::size_t peak_index = 0;         ///< sample index of the peak
  double itz_broken_fraction = std::numeric_limits<double>::quiet_NaN();  ///< [-] at itz_strain
  double itz_strain = 0.0;            ///< [-]
  /// max over pre-peak samples with σ ≥ window_low·UCS of |σ_top − σ_bottom|/σ_a (quasi-static equilibrium) [-]
  double max_platen_imbalance_before_peak = std::numeric_limits<double>::quiet_NaN();
  double mean_platen_imbalance_before_peak = std::numeric_limits<double>::quiet_NaN();  ///< the mean of the same [-]
  std::vector<std::size_t> cracks_at_peak;  ///< [group·kCrackModes + mode]
  std::vector<std::size_t> cracks_at_end;
  observe::EnergyReport energy;       ///< the ledger at the end
  /// The specimen per sample (observe/specimen_history.hpp): row k is samples[k]'s instant.
  observe::SpecimenHistory history;
  std::string stop_reason;            ///< "max_axial_strain", "post_peak" or "max_steps"
  std::vector<std::string> warnings;  ///< what makes the result doubtful (bonds broken while seating, no E window, ...)
  double initial_gap = 0.0;           ///< H0 [m]
  double area = 0.0;                  ///< A0 [m²]
  double platen_speed = 0.0;          ///< v [m/s] (gap closing speed)
  double time_step = 0.0;             ///< last dt [s]
  std::uint64_t steps = 0;            ///< loading steps
  std::uint64_t relax_steps = 0;      ///< seating-stage steps before them
  /// Mean (Love–Weber) pressure of the bonded specimen after its first step, before any load:
  /// the stress its bonding left locked in (observe::mean_pressure over A0·H0) [Pa]
  double locked_in_stress = std::numeric_limits<double>::quiet_NaN();
  /// Bonds broken (all groups) by the first sample with σ_a ≥ 10 % of the UCS, seating included [-]
  std::size_t bonds_broken_before_10_percent_of_peak = 0;
  double seating_stress_bottom = 0.0; ///< platen stresses at the end of the seating stage [Pa]
  double seating_stress_top = 0.0;
  std::size_t particles = 0;
  std::size_t lateral_gauge_particles = 0;
  double wall_seconds = 0.0;

  /// Intact bonds of all groups before loading.
  std::size_t bonds_total() const {
    std::size_t n = 0;
    for (std::size_t b : bonds_initial) n += b;
    return n;
  }
  std::size_t group_index(const std::string& name) const {
    for (std::size_t g = 0; g < group_names.size(); ++g)
      if (group_names[g] == name) return g;
    throw InputError("no contact group named '" + name + "'");
  }
  /// Cracks of one group (all modes) in a crack vector of this result.
  std::size_t cracks_of(const std::vector<std::size_t>& v, const std::string& group) const {
    const std::size_t g = group_index(group);
    std::size_t n = 0;
    for (std::size_t m = 0; m < kCrackModes; ++m) n += v.at(g * kCrackModes + m);
    return n;
  }
};

/// The scalar results, the curves (as columns) and the end-of-test energy ledger by group.
inline io::Json to_json(const UniaxialCompressionResult& r, bool with_curves = true) {
  using io::Json;
  auto num = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  auto by_group = [&](const std::vector<std::size_t>& v) {
    Json j = Json::object();
    for (std::size_t g = 0; g < r.group_names.size() && g < v.size(); ++g) j[r.group_names[g]] = v[g];
    return j;
  };
  auto cracks = [&](const std::vector<std::size_t>& v) {
    Json j = Json::object();
    for (std::size_t g = 0; g < r.group_names.size(); ++g) {
      if (v.size() < (g + 1) * kCrackModes) break;
      const std::size_t t = v[g * kCrackModes], s = v[g * kCrackModes + 1], f = v[g * kCrackModes + 2];
      j[r.group_names[g]] = {{"total", t + s + f}, {"tension", t}, {"shear", s}, {"softening_exhausted", f}};
    }
    return j;
  };
  const Json energy = io::energy_report_json(r.energy);
  Json j = {{"youngs_modulus_pa", num(r.youngs_modulus)},
            {"youngs_modulus_definition", "least-squares slope of stress on axial strain, pre-peak samples with stress in "
                                          "[window_low, window_high] x UCS"},
            {"poisson_ratio", num(r.poisson_ratio)},
            {"locked_in_stress_pa", num(r.locked_in_stress)},
            {"locked_in_stress_definition", "mean Love-Weber pressure of the bonded specimen after its first step, before "
                                            "any load (contacts' elastic forces, volume A0 H0)"},
            {"bonds_broken_before_10_percent_of_peak", r.bonds_broken_before_10_percent_of_peak},
            {"bonds_initial_total", r.bonds_total()},
            {"bonds_broken_before_10_percent_of_peak_fraction",
             r.bonds_total() ? static_cast<double>(r.bonds_broken_before_10_percent_of_peak) / static_cast<double>(r.bonds_total())
                             : 0.0},
            {"poisson_ratio_definition", "least-squares slope of lateral strain (mid-height outer shell, extension "
                                         "positive) on axial strain (compression positive), same window"},
            {"modulus_fit_r2", num(r.modulus_fit_r2)},
            {"window_samples", r.window_samples},
            {"ucs_pa", r.ucs},
            {"strain_at_peak", r.strain_at_peak},
            {"time_at_peak_s", r.time_at_peak},
            {"itz_strain", r.itz_strain},
            {"itz_broken_fraction", num(r.itz_broken_fraction)},
            {"max_platen_imbalance_before_peak", num(r.max_platen_imbalance_before_peak)},
            {"mean_platen_imbalance_before_peak", num(r.mean_platen_imbalance_before_peak)},
            {"cracks_at_peak", cracks(r.cracks_at_peak)},
            {"cracks_at_end", cracks(r.cracks_at_end)},
            {"bonds_initial", by_group(r.bonds_initial)},
            {"bonds_at_end", by_group(r.samples.empty() ? std::vector<std::size_t>{} : r.samples.back().bonds)},
            {"energy_at_end_j", energy},
            {"cracks_before_loading", r.samples.empty() ? std::size_t{0} : [&] {
               std::size_t n = 0;
               for (std::size_t c : r.samples.front().cracks) n += c;
               return n;
             }()},
            {"stop_reason", r.stop_reason},
            {"warnings", r.warnings},
            {"initial_gap_m", r.initial_gap},
            {"area_m2", r.area},
            {"platen_speed_m_s", r.platen_speed},
            {"axial_strain_rate_per_s", r.initial_gap > 0 ? r.platen_speed / r.initial_gap : 0.0},
            {"time_step_s", r.time_step},
            {"steps", r.steps},
            {"relax_steps", r.relax_steps},
            {"seating_stress_pa", {{"bottom", r.seating_stress_bottom}, {"top", r.seating_stress_top}}},
            {"particles", r.particles},
            {"lateral_gauge_particles", r.lateral_gauge_particles},
            {"wall_seconds", r.wall_seconds}};
  if (with_curves) {
    Json c = {{"time_s", Json::array()}, {"axial_strain", Json::array()}, {"axial_stress_pa", Json::array()},
              {"lateral_strain", Json::array()}};
    for (const CompressionSample& s : r.samples) {
      c["time_s"].push_back(s.time), c["axial_strain"].push_back(s.axial_strain);
      c["axial_stress_pa"].push_back(s.axial_stress), c["lateral_strain"].push_back(s.lateral_strain);
    }
    j["curves"] = c;
  }
  return j;
}

/// The curves as CSV (header with names and units): one row per sample, with the cracks and
/// intact bonds per group.
inline std::string curves_csv(const UniaxialCompressionResult& r) {
  std::string out = "step,time_s,axial_strain,axial_stress_pa,stress_bottom_pa,stress_top_pa,lateral_strain";
  for (const std::string& g : r.group_names) out += ",cracks_" + g + ",bonds_" + g;
  out += "\n";
  char buf[64];
  auto add = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.10g", v);
    out += buf;
  };
  for (const CompressionSample& s : r.samples) {
    out += std::to_string(s.step);
    add(s.time), add(s.axial_strain), add(s.axial_stress), add(s.stress_bottom), add(s.stress_top);
    add(s.lateral_strain);
    for (std::size_t g = 0; g < r.group_names.size(); ++g) {
      std::size_t n = 0;
      for (std::size_t m = 0; m < kCrackModes; ++m) n += s.cracks.at(g * kCrackModes + m);
      out += "," + std::to_string(n) + "," + std::to_string(s.bonds.at(g));
    }
    out += "\n";
  }
  return out;
}

}  // namespace sfrcdem::lab
