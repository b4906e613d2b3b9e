#pragma once
// The parameters of the quasi-static compression test (lab/uniaxial_compression.hpp, docs/lab.md
// §1) with their field table and validation; read from JSON by
// io/uniaxial_compression_json.hpp.
#include <cmath>
#include <cstdint>
#include <string>

#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/detail/fields.hpp"

namespace sfrcdem::lab {

struct UniaxialCompressionParams {
  double platen_speed = 0.05;             ///< v [m/s], closing speed of the platen gap (used when axial_strain_rate is 0)
  double axial_strain_rate = 0.0;         ///< ε̇ [1/s]; > 0 sets v = ε̇·H0
  bool top_platen_only = false;           ///< false: both platens at v/2; true: the top one at v, the bottom fixed
  /// ε_r [-]: the platens accelerate uniformly from rest to v while the axial strain reaches ε_r
  /// (over t_r = 2ε_r·H0/v), so the start sends no velocity jump into the specimen; 0: full speed at once.
  double ramp_strain = 0.0;
  double local_damping = 0.7;             ///< α [-] of the central-difference scheme (PFC quasi-static default)
  double max_axial_strain = 0.01;         ///< ε_max [-], stop at this axial strain
  double post_peak_stress_fraction = 0.7; ///< f [-]: stop after the peak once σ ≤ f·UCS (0: never)
  double stop_min_axial_strain = 5e-4;    ///< [-] the post-peak stop is not checked below this strain
  int relax_steps = 2000;                 ///< steps of the seating stage before loading [-] (0: none)
  double seating_stress = 0.0;            ///< σ_seat [Pa] the servo platens hold during the seating stage
  int record_interval = 50;               ///< steps between samples [-]
  double time_step_safety = 0.5;          ///< f in dt = f·dt_crit [-]
  int time_step_check_interval = 1000;    ///< steps between re-estimates of dt_crit [-]
  double window_low = 0.1;                ///< lower end of the E, ν window, fraction of UCS [-]
  double window_high = 0.5;               ///< upper end of the E, ν window, fraction of UCS [-]
  double itz_strain = 0.0025;             ///< ε_a at which the ITZ broken fraction is read [-]
  double lateral_shell_thickness = 0.0;   ///< [m] of the lateral-strain shell; 0 = 2 × mean particle radius
  double lateral_gauge_fraction = 0.5;    ///< middle fraction of the height used for ε_l [-]
  double max_steps = 2e8;                 ///< hard step limit [-]
  bool progress = false;                  ///< progress lines (step, time, rate, ETA) on stderr
  /// The platens' contact law (linear). Default: stiff (E* = 100 GPa), frictionless (PC2004's UCS
  /// walls), no dashpots (the local damping does the quieting).
  contact::LinearParams platen_contact = default_platen_contact();
  std::string itz_group = "matrix-aggregate";  ///< group whose broken fraction is reported

  static contact::LinearParams default_platen_contact() {
    contact::LinearParams p;
    p.effective_modulus = 100e9;
    p.stiffness_ratio = 1.5;
    p.friction = 0.0;
    return p;
  }

  /// The numeric fields (JSON keys = names); platen_contact and itz_group are read separately.
  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = UniaxialCompressionParams;
    return std::tuple{field("platen_speed", &P::platen_speed, Bound::non_negative, "m/s"),
                      field("axial_strain_rate", &P::axial_strain_rate, Bound::non_negative, "1/s"),
                      field("top_platen_only", &P::top_platen_only, Bound::any, "-"),
                      field("ramp_strain", &P::ramp_strain, Bound::non_negative, "-"),
                      field("local_damping", &P::local_damping, Bound::unit_interval, "-"),
                      field("max_axial_strain", &P::max_axial_strain, Bound::positive, "-"),
                      field("post_peak_stress_fraction", &P::post_peak_stress_fraction, Bound::unit_interval, "-"),
                      field("stop_min_axial_strain", &P::stop_min_axial_strain, Bound::non_negative, "-"),
                      field("relax_steps", &P::relax_steps, Bound::non_negative, "-"),
                      field("seating_stress", &P::seating_stress, Bound::non_negative, "Pa"),
                      field("record_interval", &P::record_interval, Bound::positive, "-"),
                      field("time_step_safety", &P::time_step_safety, Bound::positive, "-"),
                      field("time_step_check_interval", &P::time_step_check_interval, Bound::positive, "-"),
                      field("window_low", &P::window_low, Bound::unit_interval, "-"),
                      field("window_high", &P::window_high, Bound::unit_interval, "-"),
                      field("itz_strain", &P::itz_strain, Bound::non_negative, "-"),
                      field("lateral_shell_thickness", &P::lateral_shell_thickness, Bound::non_negative, "m"),
                      field("lateral_gauge_fraction", &P::lateral_gauge_fraction, Bound::unit_interval, "-"),
                      field("max_steps", &P::max_steps, Bound::positive, "-"),
                      field("progress", &P::progress, Bound::any, "-")};
  }

  void validate(std::string_view context = "") const {
    const std::string c(context);
    std::apply([&](const auto&... f) {
      ([&] {
        using T = std::remove_cvref_t<decltype(this->*(f.member))>;
        if constexpr (!std::is_same_v<T, bool>)
          detail::check_bound(context, f.name, f.bound, static_cast<double>(this->*(f.member)));
      }(), ...);
    }, fields());
    require(platen_speed > 0 || axial_strain_rate > 0, c + "platen_speed", "> 0 (or set axial_strain_rate > 0)",
            platen_speed);
    require(local_damping < 1, c + "local_damping", "< 1", local_damping);
    require(post_peak_stress_fraction < 1, c + "post_peak_stress_fraction", "< 1", post_peak_stress_fraction);
    require(time_step_safety <= 1, c + "time_step_safety", "<= 1 (a fraction of the critical step)", time_step_safety);
    require(window_high > window_low, c + "window_high", "> window_low (" + detail::format_value(window_low) + ")",
            window_high);
    require(lateral_gauge_fraction > 0, c + "lateral_gauge_fraction", "> 0", lateral_gauge_fraction);
    require(max_steps >= 1 && max_steps == std::floor(max_steps), c + "max_steps", "a whole number >= 1", max_steps);
    platen_contact.validate(c + "platen_contact.");
    if (itz_group.empty()) throw InputError(c + "itz_group must name a contact group");
  }
};

}  // namespace sfrcdem::lab
