#pragma once
// The study's calibration chain (docs/study.md §5; docs/calibration.md), from a start table (e.g.
// the study's as printed) to a calibrated one, stage after stage:
//  1. fibre direct tension: E_fibre = Ē*·λ̄² exactly (docs/fiber_tests.md), so if the measured
//     E_fibre is off its target the fibre bond's Ē* is scaled by target/measured and measured again;
//  2. mortar, on a matrix-only cylinder: the moduli (E*, Ē*), bond strengths (σ̄c, c̄, ratio kept) and
//     κ = κ̄ of "matrix-matrix" fitted to E, UCS and ν (calibrate(), the BPM scaling laws). The ITZ
//     ("matrix-aggregate") gets the same factors and κ: its modulus stays equal to the matrix's (the
//     study's rule) and its strengths keep the printed ITZ/matrix ratio until stage 3;
//  3. concrete (SFRC0, with aggregates): the moduli of matrix and ITZ scaled together for E, the ITZ
//     strengths for the UCS (κ kept);
//  4. single-fibre pull-out: the fibre–matrix soft bond's strengths (σc, c, ratio kept) scaled until
//     the peak load is the target P_t = τ_t·π·d·L_e (an average interface shear strength τ_t over the
//     embedded length), which must lie below the fibre's rupture load: a pull-out, not a rupture;
//  5. check: the SFRC1 specimen in compression with the final table — reported, nothing fitted
//     (the study adjusts the interface here to the SFRC1 experiment; the fibre-content trend is a
//     result we must not tune, so this stage only measures it).
// Every measurement is a trial of an io::TrialLog (stage name + the factors tried), so a chain
// stopped anywhere resumes with the trials it has, and retraces the same path.
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/io/trial_log.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/lab/fiber_tension.hpp"
#include "sfrcdem/lab/pullout.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"

namespace sfrcdem::lab {

/// Group names of the SFRC table the chain edits.
inline const std::string kMatrixGroup = "matrix-matrix";
inline const std::string kItzGroup = "matrix-aggregate";
inline const std::string kInterfaceGroup = "fiber-matrix";
inline const std::string kFiberGroup = "fiber-fiber";

struct CalibrationChainParams {
  // Stage 1.
  FiberTensionParams fiber_tension;
  double fiber_modulus = 200e9;             ///< E_fibre target [Pa] (steel, docs/targets.md §8 V1)
  double fiber_modulus_tolerance = 0.03;    ///< |E/E_t − 1| allowed [-]
  // Stage 2 (targets: E, UCS, ν of a 1 : 0.5 : 1.8 mortar).
  CalibrationTargets mortar = [] {
    CalibrationTargets t;
    t.youngs_modulus = 24e9, t.ucs = 45e6, t.poisson_ratio = 0.20;
    t.modulus_tolerance = 0.03, t.ucs_tolerance = 0.03, t.poisson_tolerance = 0.015, t.max_iterations = 6;
    return t;
  }();
  MicroScaling mortar_start{1.0, 0.1, 1.5};
  // Stage 3 (targets: E, UCS of a C30–C40 concrete; ν not fitted).
  CalibrationTargets concrete = [] {
    CalibrationTargets t;
    t.youngs_modulus = 30e9, t.ucs = 40e6;
    t.modulus_tolerance = 0.03, t.ucs_tolerance = 0.03, t.max_iterations = 6;
    return t;
  }();
  // Stage 4.
  PullOutParams pullout;
  double pullout_shear_strength = 5e6;   ///< τ_t [Pa]: target peak load / (π d L_e)
  double pullout_tolerance = 0.05;       ///< |P/P_t − 1| allowed [-]
  int pullout_max_iterations = 5;
  double pullout_start_factor = 0.05;    ///< first factor on the printed interface strengths [-]
  // Stages 2, 3, 5.
  UniaxialCompressionParams test;
  bool progress = false;

  void validate() const {
    fiber_tension.validate();
    require_positive("calibration_chain.fiber_modulus", fiber_modulus);
    require_positive("calibration_chain.fiber_modulus_tolerance", fiber_modulus_tolerance);
    mortar.validate("calibration_chain.mortar.");
    concrete.validate("calibration_chain.concrete.");
    pullout.validate();
    require_positive("calibration_chain.pullout_shear_strength", pullout_shear_strength);
    require_positive("calibration_chain.pullout_tolerance", pullout_tolerance);
    require(pullout_max_iterations >= 1, "calibration_chain.pullout_max_iterations", ">= 1", pullout_max_iterations);
    require_positive("calibration_chain.pullout_start_factor", pullout_start_factor);
    test.validate("calibration_chain.test.");
  }
};

/// The specimens of stages 2, 3 and 5 (built by the caller, e.g. from specs; see the example).
struct CalibrationChainSpecimens {
  const specimen::Specimen& mortar;    ///< matrix only
  const specimen::Specimen& concrete;  ///< SFRC0: matrix + aggregates
  const specimen::Specimen& check;     ///< SFRC1: the concrete's mix with 1 % fibres
};

struct CalibrationChainResult {
  specimen::SpecimenGroups table;  ///< the calibrated table
  io::Json report;                 ///< per stage: targets, trials, outcome
  bool converged = false;          ///< every fitted stage reached its targets
};

namespace chain_detail {
inline double number_or_nan(const io::Json& j, const char* key) {
  return j.contains(key) && j.at(key).is_number() ? j.at(key).get<double>() : std::numeric_limits<double>::quiet_NaN();
}
inline io::Json scaling_key(const MicroScaling& s) {
  return {{"modulus_factor", s.modulus_factor}, {"strength_factor", s.strength_factor},
          {"stiffness_ratio", s.stiffness_ratio}};
}
/// What the log keeps of a compression test: everything but the curves.
inline io::Json compression_summary(const UniaxialCompressionResult& r) { return to_json(r, false); }
inline MacroProperties macro_of(const io::Json& summary) {
  return {number_or_nan(summary, "youngs_modulus_pa"), number_or_nan(summary, "poisson_ratio"),
          number_or_nan(summary, "ucs_pa")};
}
/// Ē* of the fibre's own bond ("fiber-fiber", bonded).
inline double fiber_bond_modulus(const specimen::SpecimenGroups& t) {
  return group_bond_params(t).bond_effective_modulus;
}
}  // namespace chain_detail

/// Runs the chain from `start`. `on_compression(stage, trial, result)` sees every compression
/// test actually run (not those found in the log): curves, progress.
template <class OnCompression>
CalibrationChainResult calibration_chain(const specimen::SpecimenGroups& start, const CalibrationChainSpecimens& sp,
                                         const CalibrationChainParams& p, io::TrialLog& log,
                                         OnCompression&& on_compression) {
  using io::Json;
  using namespace chain_detail;
  p.validate();
  require_groups(start, {kMatrixGroup, kItzGroup, kInterfaceGroup, kFiberGroup}, "calibration_chain.start");
  CalibrationChainResult out;
  out.report = Json::object();
  specimen::SpecimenGroups table = start;
  bool all_ok = true;
  auto compression_trial = [&](const std::string& stage, const Json& key, const specimen::Specimen& s,
                               const specimen::SpecimenGroups& groups) {
    return log.trial(stage, key, [&] {
      const UniaxialCompressionResult r = uniaxial_compression(s, groups, p.test);
      on_compression(stage, key, r);
      return compression_summary(r);
    });
  };

  // 1. Fibre direct tension.
  {
    Json trials = Json::array();
    auto measure = [&](const specimen::SpecimenGroups& t) {
      const Json key = {{"bond_effective_modulus", fiber_bond_modulus(t)}};
      const Json r = log.trial("fiber_tension", key, [&] {
        const FiberTensionResult f = run_fiber_tension(p.fiber_tension, t, p.progress);
        return Json{{"youngs_modulus_pa", f.youngs_modulus}, {"tensile_strength_pa", f.tensile_strength},
                    {"broke", f.broke}, {"fit_r_squared", f.fit_r_squared}};
      });
      trials.push_back({{"key", key}, {"result", r}});
      return r.at("youngs_modulus_pa").get<double>();
    };
    double e = measure(table);
    bool ok = std::abs(e / p.fiber_modulus - 1.0) <= p.fiber_modulus_tolerance;
    if (!ok) {
      const double factor = p.fiber_modulus / e;
      table = transform_groups(table, [&](auto& prm, const std::string& name) {
        const detail::Part bond = detail::Part::bond;
        if (name == kFiberGroup)
          calibration_detail::for_each_role(prm, detail::Role::effective_modulus, [&](double& v) { v *= factor; }, &bond);
      });
      e = measure(table);
      ok = std::abs(e / p.fiber_modulus - 1.0) <= p.fiber_modulus_tolerance;
    }
    all_ok = all_ok && ok;
    out.report["fiber_tension"] = {{"target_youngs_modulus_pa", p.fiber_modulus},
                                   {"tolerance", p.fiber_modulus_tolerance},
                                   {"trials", trials},
                                   {"youngs_modulus_pa", e},
                                   {"within_tolerance", ok},
                                   {"fiber_bond_effective_modulus_pa", fiber_bond_modulus(table)}};
  }

  // 2. Mortar, then 3. concrete: calibrate() over the compression test.
  auto fit_stage = [&](const std::string& stage, const specimen::Specimen& s, const GroupScaling& sel,
                       const CalibrationTargets& targets, const MicroScaling& first) {
    Json trials = Json::array();
    auto measure = [&](const MicroScaling& m) {
      const Json key = scaling_key(m);
      const Json r = compression_trial(stage, key, s, scale_groups(table, sel, m));
      trials.push_back({{"key", key}, {"result", r}});
      return macro_of(r);
    };
    const CalibrationResult cr = calibrate(measure, targets, first);
    table = scale_groups(table, sel, cr.params);
    all_ok = all_ok && cr.converged;
    Json j = to_json(cr);
    j["targets"] = {{"youngs_modulus_pa", targets.youngs_modulus}, {"ucs_pa", targets.ucs},
                    {"poisson_ratio", targets.fits_poisson() ? Json(targets.poisson_ratio) : Json(nullptr)},
                    {"modulus_tolerance", targets.modulus_tolerance}, {"ucs_tolerance", targets.ucs_tolerance},
                    {"poisson_tolerance", targets.poisson_tolerance}};
    j["trials"] = trials;  // the full test summary of each measurement
    j["fitted"] = scaling_key(cr.params);
    j["groups_scaled"] = {{"moduli", sel.modulus_groups}, {"strengths", sel.strength_groups},
                          {"stiffness_ratio", sel.set_stiffness_ratio ? sel.stiffness_ratio_groups
                                                                      : std::vector<std::string>{}}};
    out.report[stage] = std::move(j);
  };
  {
    GroupScaling sel;
    sel.modulus_groups = sel.strength_groups = sel.stiffness_ratio_groups = {kMatrixGroup, kItzGroup};
    sel.set_stiffness_ratio = true;
    fit_stage("mortar", sp.mortar, sel, p.mortar, p.mortar_start);
  }
  {
    GroupScaling sel;
    sel.modulus_groups = {kMatrixGroup, kItzGroup};
    sel.strength_groups = {kItzGroup};
    sel.stiffness_ratio_groups = {};
    sel.set_stiffness_ratio = false;
    MicroScaling first{1.0, 1.0, group_stiffness_ratio(table, kMatrixGroup)};
    CalibrationTargets t = p.concrete;
    t.poisson_ratio = -1.0;  // κ stays the mortar's
    t.stiffness_ratio_min = std::min(t.stiffness_ratio_min, first.stiffness_ratio);
    t.stiffness_ratio_max = std::max(t.stiffness_ratio_max, first.stiffness_ratio);
    fit_stage("concrete", sp.concrete, sel, t, first);
  }

  // 4. Pull-out: one factor on the interface strengths, secant on P_peak ∝ strength.
  {
    const PullOutSpecimen ps = make_pullout_specimen(p.pullout, p.progress);
    const double d = 2.0 * p.pullout.fiber_ball_radius;
    Json trials = Json::array();
    double factor = p.pullout_start_factor, target = 0.0, rupture = 0.0, peak = 0.0;
    bool ok = false, ruptured = false;
    for (int k = 0; k < p.pullout_max_iterations; ++k) {
      const Json key = {{"strength_factor", factor}};
      const specimen::SpecimenGroups t = scale_group_strengths(table, {kInterfaceGroup}, factor);
      const Json r = log.trial("pullout", key, [&] {
        const PullOutResult res = run_pullout(ps, p.pullout, t, p.progress);
        return Json{{"peak_load_n", res.peak_load},
                    {"slip_at_peak_m", res.slip_at_peak},
                    {"initial_slope_n_per_m", res.initial_slope},
                    {"fiber_rupture_load_n", res.fiber_rupture_load},
                    {"fiber_ruptured", res.fiber_ruptured},
                    {"embedded_length_m", res.embedded_length},
                    {"interface_bonds", res.interface_bonds},
                    {"interface_capacity_n", res.interface_capacity},
                    {"pullout_work_j", res.pullout_work}};
      });
      trials.push_back({{"key", key}, {"result", r}});
      peak = r.at("peak_load_n").get<double>();
      rupture = r.at("fiber_rupture_load_n").get<double>();
      ruptured = r.at("fiber_ruptured").get<bool>();
      target = p.pullout_shear_strength * std::numbers::pi * d * r.at("embedded_length_m").get<double>();
      if (target >= rupture)
        throw InputError("calibration_chain.pullout_shear_strength: the target peak load " +
                         detail::format_value(target) + " N is not below the fibre's rupture load " +
                         detail::format_value(rupture) + " N: the fibre would break, not pull out");
      ok = !ruptured && std::abs(peak / target - 1.0) <= p.pullout_tolerance;
      if (ok) break;
      if (!(peak > 0)) throw SimulationError("calibration_chain: pull-out trial " + std::to_string(k) + " carried no load");
      // A ruptured fibre caps the peak at the rupture load: halve at least, so the next trial pulls out.
      factor *= ruptured ? std::min(0.5, target / peak) : target / peak;
    }
    if (ok) table = scale_group_strengths(table, {kInterfaceGroup}, factor);
    all_ok = all_ok && ok;
    out.report["pullout"] = {{"target_peak_load_n", target},
                             {"target_shear_strength_pa", p.pullout_shear_strength},
                             {"tolerance", p.pullout_tolerance},
                             {"trials", trials},
                             {"fitted_strength_factor", factor},
                             {"peak_load_n", peak},
                             {"fiber_rupture_load_n", rupture},
                             {"pulled_out", !ruptured},
                             {"within_tolerance", ok}};
  }

  // 5. The SFRC1 check: measured, nothing fitted.
  {
    const Json concrete_last = out.report.at("concrete").at("trials").back().at("result");
    const Json r = compression_trial("check", io::group_table_to_json(table), sp.check, table);
    const double ucs0 = number_or_nan(concrete_last, "ucs_pa"), ucs1 = number_or_nan(r, "ucs_pa");
    out.report["check"] = {{"result", r},
                           {"ucs_pa", ucs1},
                           {"sfrc0_ucs_pa", ucs0},
                           {"ucs_gain_over_sfrc0", ucs1 / ucs0 - 1.0},
                           {"note", "measured with the final table, nothing fitted (docs/calibration.md)"}};
  }
  out.table = std::move(table);
  out.converged = all_ok;
  out.report["converged"] = all_ok;
  return out;
}

inline CalibrationChainResult calibration_chain(const specimen::SpecimenGroups& start,
                                                const CalibrationChainSpecimens& sp, const CalibrationChainParams& p,
                                                io::TrialLog& log) {
  return calibration_chain(start, sp, p, log, [](const std::string&, const io::Json&, const UniaxialCompressionResult&) {});
}

}  // namespace sfrcdem::lab
