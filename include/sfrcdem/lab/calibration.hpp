#pragma once
// Automatic calibration of bonded-particle micro-parameters to macro targets (docs/lab.md §3),
// built on the scaling laws of the bonded-particle model (Potyondy & Cundall 2004; docs/targets.md
// §6.2): at a fixed packing
//   * E_macro is linear in the moduli when the linear-part and bond moduli (E*, Ē*) are scaled
//     together, so E_target/E_measured is the factor to apply to both;
//   * the UCS is linear in the bond strengths when σ̄c and c̄ are scaled together (their ratio
//     kept), so UCS_target/UCS_measured is the factor to apply to both;
//   * ν is set mainly by the stiffness ratio κ = kn/ks = k̄n/k̄s and rises with it: a
//     one-dimensional root search (secant, kept inside the bracket found so far, bisection when
//     the secant leaves it; the first step uses the affine estimate ν ≈ (κ − 1)/(4κ + 1) of a
//     random isotropic packing, shifted to the measured value).
// E falls a little as κ rises and the UCS moves a little with κ, so the three updates are
// repeated until all fitted quantities are within tolerance (usually 2–4 measurements).
//
// `calibrate(measure, targets, start)` is generic: `measure(MicroScaling) → MacroProperties` is
// any callable (an analytic model in the unit tests, a DEM compression test otherwise). The
// group-table side: `scale_groups(table, selection, scaling)` returns a copy of a group table with
// the moduli, strengths and stiffness ratio of the chosen groups changed; `compression_measure`
// turns a specimen and test parameters into such a measure. The study's procedure
// (docs/study.md §5) calibrates the mortar first (group "matrix-matrix": ν with κ, UCS with the
// strengths, E with the moduli), then the concrete with the ITZ (moduli of "matrix-matrix" and
// "matrix-aggregate" scaled together — the ITZ modulus equal to the matrix's — and the strengths
// of "matrix-aggregate" only): a GroupScaling per stage.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"
#include "sfrcdem/specimen/specimen.hpp"

namespace sfrcdem::lab {

/// What a calibration measures.
struct MacroProperties {
  double youngs_modulus = std::numeric_limits<double>::quiet_NaN();  ///< E [Pa]
  double poisson_ratio = std::numeric_limits<double>::quiet_NaN();   ///< ν [-]
  double ucs = std::numeric_limits<double>::quiet_NaN();             ///< uniaxial compressive strength [Pa]
};

/// The calibration's unknowns, relative to a base group table.
struct MicroScaling {
  double modulus_factor = 1.0;   ///< multiplies E*, Ē* (and kn, ks, k̄n, k̄s where given directly) [-]
  double strength_factor = 1.0;  ///< multiplies σ̄c and c̄ [-]
  double stiffness_ratio = 1.5;  ///< κ = kn/ks = k̄n/k̄s set on the chosen groups [-]; 0: κ left as it is

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = MicroScaling;
    return std::tuple{field("modulus_factor", &P::modulus_factor, Bound::positive, "-"),
                      field("strength_factor", &P::strength_factor, Bound::positive, "-"),
                      field("stiffness_ratio", &P::stiffness_ratio, Bound::non_negative, "-")};
  }
  void validate(const std::string& c = "scaling.") const { detail::check_fields(*this, c); }
};

struct CalibrationTargets {
  double youngs_modulus = 0.0;       ///< E_target [Pa]; 0: E not fitted (moduli left alone)
  double ucs = 0.0;                  ///< UCS_target [Pa]; 0: not fitted (strengths left alone)
  double poisson_ratio = -1.0;       ///< ν_target [-]; < 0: not fitted (κ left alone)
  double modulus_tolerance = 0.02;   ///< |E/E_t − 1| allowed [-]
  double ucs_tolerance = 0.03;       ///< |UCS/UCS_t − 1| allowed [-]
  double poisson_tolerance = 0.01;   ///< |ν − ν_t| allowed [-]
  int max_iterations = 8;            ///< measurements at most [-]
  double stiffness_ratio_min = 1.0;  ///< κ search range [-]
  double stiffness_ratio_max = 10.0;

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = CalibrationTargets;
    return std::tuple{field("youngs_modulus", &P::youngs_modulus, Bound::any, "Pa"),
                      field("ucs", &P::ucs, Bound::any, "Pa"),
                      field("poisson_ratio", &P::poisson_ratio, Bound::any, "-"),
                      field("modulus_tolerance", &P::modulus_tolerance, Bound::any, "-"),
                      field("ucs_tolerance", &P::ucs_tolerance, Bound::any, "-"),
                      field("poisson_tolerance", &P::poisson_tolerance, Bound::any, "-"),
                      field("max_iterations", &P::max_iterations, Bound::any, "-"),
                      field("stiffness_ratio_min", &P::stiffness_ratio_min, Bound::any, "-"),
                      field("stiffness_ratio_max", &P::stiffness_ratio_max, Bound::any, "-")};
  }
  bool fits_modulus() const { return youngs_modulus > 0; }
  bool fits_ucs() const { return ucs > 0; }
  bool fits_poisson() const { return poisson_ratio >= 0; }

  void validate(const std::string& c = "calibration.") const {
    require_non_negative(c + "youngs_modulus", youngs_modulus);
    require_non_negative(c + "ucs", ucs);
    require(std::isfinite(poisson_ratio) && poisson_ratio < 0.5, c + "poisson_ratio", "< 0.5 (or < 0: not fitted)",
            poisson_ratio);
    require_positive(c + "modulus_tolerance", modulus_tolerance);
    require_positive(c + "ucs_tolerance", ucs_tolerance);
    require_positive(c + "poisson_tolerance", poisson_tolerance);
    require(max_iterations >= 1, c + "max_iterations", ">= 1", max_iterations);
    require_positive(c + "stiffness_ratio_min", stiffness_ratio_min);
    require(stiffness_ratio_max > stiffness_ratio_min, c + "stiffness_ratio_max", "> stiffness_ratio_min",
            stiffness_ratio_max);
    require(fits_modulus() || fits_ucs() || fits_poisson(), c + "youngs_modulus",
            "> 0 (or set ucs > 0 or poisson_ratio >= 0: nothing to fit)", youngs_modulus);
  }
};

struct CalibrationStep {
  MicroScaling params;
  MacroProperties measured;
  bool within_tolerance = false;
};

struct CalibrationResult {
  std::vector<CalibrationStep> history;  ///< one entry per measurement, in order
  bool converged = false;
  MicroScaling params;                   ///< the last measured (converged: the fitted) scaling
  MacroProperties measured;              ///< and its macro values
};

namespace calibration_detail {
inline bool within(const CalibrationTargets& t, const MacroProperties& m) {
  bool ok = true;
  if (t.fits_modulus()) ok = ok && std::abs(m.youngs_modulus / t.youngs_modulus - 1.0) <= t.modulus_tolerance;
  if (t.fits_ucs()) ok = ok && std::abs(m.ucs / t.ucs - 1.0) <= t.ucs_tolerance;
  if (t.fits_poisson()) ok = ok && std::abs(m.poisson_ratio - t.poisson_ratio) <= t.poisson_tolerance;
  return ok;  // NaN comparisons are false: a missing value is never within tolerance
}
/// ν of a random isotropic packing under affine deformation, ν = (κ − 1)/(4κ + 1), and its inverse.
inline double affine_poisson(double kappa) { return (kappa - 1.0) / (4.0 * kappa + 1.0); }
inline double affine_kappa(double nu) { return (1.0 + nu) / std::max(1.0 - 4.0 * nu, 1e-3); }
inline void require_measured(double v, const char* what, std::size_t iteration) {
  if (!std::isfinite(v) || !(v > 0))
    throw SimulationError("calibration: measurement " + std::to_string(iteration) + " gave " + what + " = " +
                          detail::format_value(v) + " (must be finite and > 0 to be scaled)");
}
}  // namespace calibration_detail

/// Iterates measure → update until every fitted quantity is within tolerance or
/// max_iterations measurements were made. `measure(const MicroScaling&) → MacroProperties`.
template <class Measure>
CalibrationResult calibrate(Measure&& measure, const CalibrationTargets& targets, MicroScaling start = {}) {
  using namespace calibration_detail;
  targets.validate();
  require_positive("calibration.start.modulus_factor", start.modulus_factor);
  require_positive("calibration.start.strength_factor", start.strength_factor);
  require(start.stiffness_ratio >= targets.stiffness_ratio_min && start.stiffness_ratio <= targets.stiffness_ratio_max,
          "calibration.start.stiffness_ratio", "inside [stiffness_ratio_min, stiffness_ratio_max]",
          start.stiffness_ratio);
  CalibrationResult r;
  MicroScaling p = start;
  // ν(κ) points seen so far, for the secant and the bracket.
  double lo_k = targets.stiffness_ratio_min, hi_k = targets.stiffness_ratio_max;
  bool have_lo = false, have_hi = false;
  for (int it = 0; it < targets.max_iterations; ++it) {
    const MacroProperties m = measure(static_cast<const MicroScaling&>(p));
    const bool ok = within(targets, m);
    r.history.push_back({p, m, ok});
    r.params = p, r.measured = m;
    if (ok) {
      r.converged = true;
      return r;
    }
    if (it + 1 == targets.max_iterations) break;
    MicroScaling next = p;
    if (targets.fits_poisson() && std::abs(m.poisson_ratio - targets.poisson_ratio) > targets.poisson_tolerance) {
      if (!std::isfinite(m.poisson_ratio))
        throw SimulationError("calibration: measurement " + std::to_string(r.history.size()) +
                              " gave no Poisson's ratio");
      // ν rises with κ: a point below the target bounds κ from below, above it from above.
      if (m.poisson_ratio < targets.poisson_ratio) {
        if (!have_lo || p.stiffness_ratio > lo_k) lo_k = p.stiffness_ratio, have_lo = true;
      } else if (!have_hi || p.stiffness_ratio < hi_k) {
        hi_k = p.stiffness_ratio, have_hi = true;
      }
      // Secant in x = ν_affine(κ), through this point and the latest earlier one at another κ:
      // ν(κ) saturates like the affine form, so it is nearly linear in x.
      const double x = affine_poisson(p.stiffness_ratio);
      double x_new = std::numeric_limits<double>::quiet_NaN();
      for (std::size_t h = r.history.size() - 1; h-- > 0;) {
        const CalibrationStep& q = r.history[h];
        if (q.params.stiffness_ratio == p.stiffness_ratio || !std::isfinite(q.measured.poisson_ratio)) continue;
        const double slope = (m.poisson_ratio - q.measured.poisson_ratio) / (x - affine_poisson(q.params.stiffness_ratio));
        if (slope > 0) x_new = x + (targets.poisson_ratio - m.poisson_ratio) / slope;
        break;
      }
      if (!std::isfinite(x_new)) x_new = x + targets.poisson_ratio - m.poisson_ratio;  // first step: the affine shape
      double k = x_new < 0.2499 ? affine_kappa(x_new) : targets.stiffness_ratio_max;
      const double a = have_lo ? lo_k : targets.stiffness_ratio_min, b = have_hi ? hi_k : targets.stiffness_ratio_max;
      if (!(k > a && k < b)) k = (have_lo && have_hi) ? 0.5 * (a + b) : std::clamp(k, a, b);
      next.stiffness_ratio = k;
    }
    // By the scaling laws E = modulus_factor·e(κ) and UCS = strength_factor·u(κ): e and u are
    // known at the κ measured so far and interpolated linearly at the next κ between the latest
    // point and the earlier one (at another κ) nearest the next κ.
    auto intrinsic = [&](auto value_of) {
      double k1 = 0, v1 = 0, k2 = 0, v2 = 0;
      bool one = false, two = false;
      for (std::size_t h = r.history.size(); h-- > 0;) {
        const CalibrationStep& q = r.history[h];
        const double v = value_of(q);
        if (!std::isfinite(v) || !(v > 0)) continue;
        const double kq = q.params.stiffness_ratio;
        if (!one) { k1 = kq, v1 = v, one = true; continue; }
        if (kq == k1) continue;
        const double dq = std::abs(kq - next.stiffness_ratio);
        if (!two || dq < std::abs(k2 - next.stiffness_ratio)) k2 = kq, v2 = v, two = true;
      }
      if (!two || next.stiffness_ratio == k1) return v1;
      const double pred = v1 + (v2 - v1) * (next.stiffness_ratio - k1) / (k2 - k1);
      return pred > 0 && std::isfinite(pred) ? pred : v1;
    };
    if (targets.fits_modulus()) {
      require_measured(m.youngs_modulus, "youngs_modulus", r.history.size());
      const double e = intrinsic([](const CalibrationStep& q) { return q.measured.youngs_modulus / q.params.modulus_factor; });
      next.modulus_factor = targets.youngs_modulus / e;
    }
    if (targets.fits_ucs()) {
      require_measured(m.ucs, "ucs", r.history.size());
      const double u = intrinsic([](const CalibrationStep& q) { return q.measured.ucs / q.params.strength_factor; });
      next.strength_factor = targets.ucs / u;
    }
    p = next;
  }
  return r;
}

// ---- group tables -----------------------------------------------------------------------------

/// Which groups each unknown acts on (group names as in the table, e.g. "matrix-matrix").
struct GroupScaling {
  std::vector<std::string> modulus_groups = {"matrix-matrix"};
  std::vector<std::string> strength_groups = {"matrix-matrix"};
  std::vector<std::string> stiffness_ratio_groups = {"matrix-matrix"};
  bool set_stiffness_ratio = true;  ///< false: κ is left as the table has it

  /// The JSON form's one scalar (the group lists are read beside it: io/calibration_json.hpp).
  static constexpr auto fields() {
    return std::tuple{detail::field("fit_stiffness_ratio", &GroupScaling::set_stiffness_ratio, detail::Bound::any, "-")};
  }
};

namespace calibration_detail {
using detail::Part;
using detail::Role;
/// Calls f(value) for every floating-point field of `p` tagged `role` (in `part`, if given).
template <class P, class F>
void for_each_role(P& p, Role role, F&& f, const Part* part = nullptr) {
  detail::for_each_field(p, [&](const auto& fd, auto& v) {
    if constexpr (std::is_floating_point_v<std::remove_cvref_t<decltype(v)>>)
      if (fd.role == role && (part == nullptr || fd.part == *part)) f(v);
  });
}
/// E*, kn, ks of every stiffness set × f.
template <class P>
void scale_moduli(P& p, double f) {
  for (const Role r : {Role::effective_modulus, Role::normal_stiffness, Role::shear_stiffness})
    for_each_role(p, r, [&](double& v) { v *= f; });
}
/// Every strength × f.
template <class P>
void scale_strengths(P& p, double f) {
  for_each_role(p, Role::strength, [&](double& v) { v *= f; });
}
/// κ of every stiffness set = kappa; where the set gives kn and ks directly (E* = 0), ks = kn/κ.
template <class P>
void set_kappa(P& p, double kappa) {
  for (const Part part : {Part::contact, Part::bond}) {
    bool has_ratio = false;
    double modulus = -1.0, kn = 0.0;
    double* ks = nullptr;
    for_each_role(p, Role::stiffness_ratio, [&](double& v) { v = kappa, has_ratio = true; }, &part);
    for_each_role(p, Role::effective_modulus, [&](double& v) { modulus = v; }, &part);
    for_each_role(p, Role::normal_stiffness, [&](double& v) { kn = v; }, &part);
    for_each_role(p, Role::shear_stiffness, [&](double& v) { ks = &v; }, &part);
    if (has_ratio && modulus == 0.0 && ks != nullptr) *ks = kn / kappa;
  }
}
/// The first field of `p` tagged `role` in `part`, or NaN.
template <class P>
double role_value(const P& p, Role role, Part part) {
  double out = std::numeric_limits<double>::quiet_NaN();
  bool found = false;
  for_each_role(p, role, [&](const double& v) {
    if (!found) out = v, found = true;
  }, &part);
  return out;
}
inline bool named(const std::vector<std::string>& names, const std::string& n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}
}  // namespace calibration_detail

/// A copy of `table` in which `edit(params, group_name)` has been applied to the unbonded and
/// bonded parameters of every group (same groups, order, names and laws).
template <ContactLaw... Laws, class Edit>
core::GroupTable<Laws...> transform_groups(const core::GroupTable<Laws...>& table, Edit&& edit) {
  core::GroupTable<Laws...> out(table.phase_names());
  using Tuple = std::tuple<Laws...>;
  auto copy = [&]<std::size_t I>(const core::GroupEntry& g, const core::LawChoice& c, bool bonded) {
    using L = std::tuple_element_t<I, Tuple>;
    typename L::Params p = table.template params<I>()[c.params];
    edit(p, g.name);
    if (bonded) out.template set_bonded<L>(g.phase_a, g.phase_b, p);
    else out.template set_unbonded<L>(g.phase_a, g.phase_b, p);
  };
  for (const core::GroupEntry& g : table.groups())
    for (const bool bonded : {false, true}) {
      const core::LawChoice& c = bonded ? g.bonded : g.unbonded;
      if (!c.valid()) continue;
      core::GroupTable<Laws...>::visit_law(c.law, [&]<std::size_t I>() { copy.template operator()<I>(g, c, bonded); });
    }
  return out;
}

/// Throws InputError naming `field` if a name is not a group of the table.
template <ContactLaw... Laws>
void require_groups(const core::GroupTable<Laws...>& table, const std::vector<std::string>& names,
                    const std::string& field) {
  for (const std::string& n : names) {
    bool found = false;
    std::string all;
    for (const core::GroupEntry& g : table.groups()) found = found || g.name == n, all += (all.empty() ? "" : ", ") + g.name;
    if (!found) throw InputError(field + ": no contact group named '" + n + "' (the table has: " + all + ")");
  }
}

/// E*, Ē* (and directly given kn, ks, k̄n, k̄s) of the named groups × factor.
template <ContactLaw... Laws>
core::GroupTable<Laws...> scale_group_moduli(const core::GroupTable<Laws...>& table,
                                             const std::vector<std::string>& groups, double factor) {
  require_positive("scale_group_moduli.factor", factor);
  require_groups(table, groups, "scale_group_moduli.groups");
  return transform_groups(table, [&](auto& p, const std::string& name) {
    if (calibration_detail::named(groups, name)) calibration_detail::scale_moduli(p, factor);
  });
}
/// σ̄c and c̄ of the named groups × factor (their ratio kept).
template <ContactLaw... Laws>
core::GroupTable<Laws...> scale_group_strengths(const core::GroupTable<Laws...>& table,
                                                const std::vector<std::string>& groups, double factor) {
  require_positive("scale_group_strengths.factor", factor);
  require_groups(table, groups, "scale_group_strengths.groups");
  return transform_groups(table, [&](auto& p, const std::string& name) {
    if (calibration_detail::named(groups, name)) calibration_detail::scale_strengths(p, factor);
  });
}
/// κ* = kn/ks and κ̄* = k̄n/k̄s of the named groups set to `kappa` (moduli kept).
template <ContactLaw... Laws>
core::GroupTable<Laws...> set_group_stiffness_ratio(const core::GroupTable<Laws...>& table,
                                                    const std::vector<std::string>& groups, double kappa) {
  require_positive("set_group_stiffness_ratio.kappa", kappa);
  require_groups(table, groups, "set_group_stiffness_ratio.groups");
  return transform_groups(table, [&](auto& p, const std::string& name) {
    if (calibration_detail::named(groups, name)) calibration_detail::set_kappa(p, kappa);
  });
}

/// All three at once: the table a MicroScaling stands for.
template <ContactLaw... Laws>
core::GroupTable<Laws...> scale_groups(const core::GroupTable<Laws...>& table, const GroupScaling& sel,
                                       const MicroScaling& s) {
  require_positive("scale_groups.modulus_factor", s.modulus_factor);
  require_positive("scale_groups.strength_factor", s.strength_factor);
  if (sel.set_stiffness_ratio) require_positive("scale_groups.stiffness_ratio", s.stiffness_ratio);
  require_groups(table, sel.modulus_groups, "calibration.modulus_groups");
  require_groups(table, sel.strength_groups, "calibration.strength_groups");
  require_groups(table, sel.stiffness_ratio_groups, "calibration.stiffness_ratio_groups");
  using namespace calibration_detail;
  return transform_groups(table, [&](auto& p, const std::string& name) {
    if (named(sel.modulus_groups, name)) scale_moduli(p, s.modulus_factor);
    if (named(sel.strength_groups, name)) scale_strengths(p, s.strength_factor);
    if (sel.set_stiffness_ratio && named(sel.stiffness_ratio_groups, name)) set_kappa(p, s.stiffness_ratio);
  });
}

/// κ of the first bonded (else unbonded) parameter set of group `name` (a natural start value).
template <ContactLaw... Laws>
double group_stiffness_ratio(const core::GroupTable<Laws...>& table, const std::string& name) {
  require_groups(table, {name}, "group_stiffness_ratio.group");
  double kappa = std::numeric_limits<double>::quiet_NaN();
  for (const core::GroupEntry& g : table.groups()) {
    if (g.name != name) continue;
    for (const core::LawChoice* c : {&g.unbonded, &g.bonded}) {
      if (!c->valid()) continue;
      core::GroupTable<Laws...>::visit_law(c->law, [&]<std::size_t I>() {
        const auto& p = table.template params<I>()[c->params];
        const double k = calibration_detail::role_value(p, detail::Role::stiffness_ratio, detail::Part::contact);
        if (!std::isnan(k)) kappa = k;
      });
    }
  }
  return kappa;
}

/// A DEM measure for calibrate(): each call scales `base` by the MicroScaling (scale_groups with
/// `sel`) and runs the uniaxial compression test of `specimen` with `test`.
/// `on_result(scaling, result)` (optional) sees every run (logs, curves).
template <class OnResult>
auto compression_measure(const specimen::Specimen& specimen, specimen::SpecimenGroups base, GroupScaling sel,
                         UniaxialCompressionParams test, OnResult on_result) {
  test.validate("calibration.test.");
  require_groups(base, sel.modulus_groups, "calibration.modulus_groups");
  require_groups(base, sel.strength_groups, "calibration.strength_groups");
  require_groups(base, sel.stiffness_ratio_groups, "calibration.stiffness_ratio_groups");
  return [&specimen, base = std::move(base), sel = std::move(sel), test = std::move(test),
          on_result = std::move(on_result)](const MicroScaling& s) {
    const UniaxialCompressionResult r = uniaxial_compression(specimen, scale_groups(base, sel, s), test);
    on_result(s, r);
    return MacroProperties{r.youngs_modulus, r.poisson_ratio, r.ucs};
  };
}
inline auto compression_measure(const specimen::Specimen& specimen, specimen::SpecimenGroups base, GroupScaling sel,
                                UniaxialCompressionParams test) {
  return compression_measure(specimen, std::move(base), std::move(sel), std::move(test),
                             [](const MicroScaling&, const UniaxialCompressionResult&) {});
}

/// The history as JSON (one object per measurement).
inline io::Json to_json(const CalibrationResult& r) {
  using io::Json;
  auto num = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  Json h = Json::array();
  for (const CalibrationStep& s : r.history)
    h.push_back({{"modulus_factor", s.params.modulus_factor},
                 {"strength_factor", s.params.strength_factor},
                 {"stiffness_ratio", s.params.stiffness_ratio},
                 {"youngs_modulus_pa", num(s.measured.youngs_modulus)},
                 {"poisson_ratio", num(s.measured.poisson_ratio)},
                 {"ucs_pa", num(s.measured.ucs)},
                 {"within_tolerance", s.within_tolerance}});
  return {{"converged", r.converged}, {"iterations", r.history.size()}, {"history", h}};
}

}  // namespace sfrcdem::lab
