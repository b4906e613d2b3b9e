// lab/calibration.hpp without a DEM run: the iteration on synthetic measure functions (how many
// measurements, the values reached, the bracket on κ), and the group-table helpers (which
// parameters of which groups change, everything else untouched, names checked).
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "support/approx.hpp"
#include "support/group_params.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;
using sfrcdem::testing::bonded_lpb;
using sfrcdem::testing::unbonded_lpb;

namespace {
// A bonded-particle-like model: E linear in the moduli and falling with κ, UCS linear in the
// strengths and a little dependent on κ, ν rising with κ but not of the affine form the first
// step assumes.
struct Synthetic {
  int calls = 0;
  lab::MacroProperties operator()(const lab::MicroScaling& s) {
    ++calls;
    const double k = s.stiffness_ratio;
    return {.youngs_modulus = 18e9 * s.modulus_factor * (1.0 - 0.04 * (k - 1.0)),
            .poisson_ratio = 0.32 * (k - 1.0) / (k + 1.2),
            .ucs = 320e6 * s.strength_factor * (1.0 + 0.03 * k)};
  }
};
}  // namespace


TEST_CASE("calibration: E, UCS and nu of a synthetic model in a few measurements") {
  Synthetic model;
  lab::CalibrationTargets t;
  t.youngs_modulus = 25e9, t.ucs = 45e6, t.poisson_ratio = 0.2;
  t.modulus_tolerance = 0.01, t.ucs_tolerance = 0.01, t.poisson_tolerance = 0.005;
  const lab::CalibrationResult r = lab::calibrate(model, t, {1.0, 1.0, 1.5});
  MESSAGE("measurements " << r.history.size() << ", kappa " << r.params.stiffness_ratio << ", nu "
                          << r.measured.poisson_ratio);
  CHECK(r.converged);
  CHECK(r.history.size() <= 6);
  CHECK(r.history.size() == static_cast<std::size_t>(model.calls));
  CHECK(r.history.back().within_tolerance);
  CHECK(r.measured.youngs_modulus == approx(25e9).epsilon(0.01));
  CHECK(r.measured.ucs == approx(45e6).epsilon(0.01));
  CHECK(std::abs(r.measured.poisson_ratio - 0.2) <= 0.005);
  // The exact root of 0.32(κ−1)/(κ+1.2) = 0.2 is κ = 4.6667.
  CHECK(r.params.stiffness_ratio == approx(4.6667).epsilon(0.05));
  for (std::size_t k = 0; k + 1 < r.history.size(); ++k) CHECK_FALSE(r.history[k].within_tolerance);
}

TEST_CASE("calibration: a model exactly linear in the factors converges on the second measurement") {
  auto linear = [](const lab::MicroScaling& s) { return lab::MacroProperties{.youngs_modulus = 20e9 * s.modulus_factor, .poisson_ratio = 0.15, .ucs = 300e6 * s.strength_factor}; };
  lab::CalibrationTargets t;
  t.youngs_modulus = 30e9, t.ucs = 40e6;
  const lab::CalibrationResult r = lab::calibrate(linear, t);
  CHECK(r.converged);
  REQUIRE(r.history.size() == 2);
  CHECK(r.params.modulus_factor == approx(1.5).epsilon(1e-12));
  CHECK(r.params.strength_factor == approx(40.0 / 300.0).epsilon(1e-12));
  CHECK(r.params.stiffness_ratio == 1.5);  // ν not fitted: κ untouched
}

TEST_CASE("calibration: the kappa search stays inside its bracket and reports non-convergence") {
  // ν jumps (a step function of κ): the secant cannot converge; bisection keeps the bracket.
  auto step = [](const lab::MicroScaling& s) {
    return lab::MacroProperties{.youngs_modulus = 1e9, .poisson_ratio = s.stiffness_ratio < 3.3 ? 0.1 : 0.3, .ucs = 1e6};
  };
  lab::CalibrationTargets t;
  t.poisson_ratio = 0.2, t.max_iterations = 12;
  const lab::CalibrationResult r = lab::calibrate(step, t, {1, 1, 1.5});
  CHECK_FALSE(r.converged);
  CHECK(r.history.size() == 12);
  for (const lab::CalibrationStep& s : r.history) {
    CHECK(s.params.stiffness_ratio >= t.stiffness_ratio_min);
    CHECK(s.params.stiffness_ratio <= t.stiffness_ratio_max);
  }
  // Bisection closes in on the jump.
  CHECK(std::abs(r.history.back().params.stiffness_ratio - 3.3) < 0.05);
}

TEST_CASE("calibration: bad targets and start values are InputErrors naming the field") {
  auto m = [](const lab::MicroScaling&) { return lab::MacroProperties{1, 0.1, 1}; };
  auto message = [&](lab::CalibrationTargets t, lab::MicroScaling s = {}) -> std::string {
    try {
      (void)lab::calibrate(m, t, s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  lab::CalibrationTargets none;
  CHECK(message(none).find("calibration.youngs_modulus") != std::string::npos);
  lab::CalibrationTargets t;
  t.ucs = 40e6;
  t.ucs_tolerance = 0;
  CHECK(message(t).find("calibration.ucs_tolerance") != std::string::npos);
  t.ucs_tolerance = 0.02, t.max_iterations = 0;
  CHECK(message(t).find("calibration.max_iterations") != std::string::npos);
  t.max_iterations = 4, t.poisson_ratio = 0.6;
  CHECK(message(t).find("calibration.poisson_ratio") != std::string::npos);
  t.poisson_ratio = 0.2;
  CHECK(message(t, {1, 1, 20}).find("calibration.start.stiffness_ratio") != std::string::npos);
  CHECK(message(t, {-1, 1, 1.5}).find("calibration.start.modulus_factor") != std::string::npos);
  // A measure that cannot be scaled is a SimulationError, not a silent NaN.
  auto broken = [](const lab::MicroScaling&) { return lab::MacroProperties{.youngs_modulus = std::nan(""), .poisson_ratio = 0.1, .ucs = 1}; };
  lab::CalibrationTargets e;
  e.youngs_modulus = 1e9;
  CHECK_THROWS_AS((void)lab::calibrate(broken, e), SimulationError);
}

TEST_CASE("calibration: scale_groups changes the chosen groups only") {
  const specimen::SpecimenGroups base = io::study_group_table();
  lab::GroupScaling sel;
  sel.modulus_groups = {"matrix-matrix", "matrix-aggregate"};
  sel.strength_groups = {"matrix-aggregate"};
  sel.stiffness_ratio_groups = {"matrix-matrix"};
  const specimen::SpecimenGroups t = lab::scale_groups(base, sel, {2.0, 0.1, 2.5});
  // Same groups, in the same order, with the same laws.
  REQUIRE(t.groups().size() == base.groups().size());
  for (std::size_t g = 0; g < t.groups().size(); ++g) {
    CHECK(t.groups()[g].name == base.groups()[g].name);
    CHECK(t.groups()[g].unbonded.law == base.groups()[g].unbonded.law);
    CHECK(t.groups()[g].bonded.law == base.groups()[g].bonded.law);
  }
  const auto& mm = bonded_lpb(t, "matrix-matrix");
  const auto& mm0 = bonded_lpb(base, "matrix-matrix");
  CHECK(mm.effective_modulus == approx(2.0 * mm0.effective_modulus).epsilon(1e-15));
  CHECK(mm.bond_effective_modulus == approx(2.0 * mm0.bond_effective_modulus).epsilon(1e-15));
  CHECK(mm.bond_tensile_strength == mm0.bond_tensile_strength);  // strengths of the ITZ only
  CHECK(mm.bond_cohesion == mm0.bond_cohesion);
  CHECK(mm.stiffness_ratio == 2.5);
  CHECK(mm.bond_stiffness_ratio == 2.5);
  CHECK(unbonded_lpb(t, "matrix-matrix").effective_modulus == approx(2.0 * 10e9).epsilon(1e-15));
  const auto& itz = bonded_lpb(t, "matrix-aggregate");
  const auto& itz0 = bonded_lpb(base, "matrix-aggregate");
  CHECK(itz.effective_modulus == approx(2.0 * itz0.effective_modulus).epsilon(1e-15));
  CHECK(itz.bond_tensile_strength == approx(0.1 * itz0.bond_tensile_strength).epsilon(1e-15));
  CHECK(itz.bond_cohesion == approx(0.1 * itz0.bond_cohesion).epsilon(1e-15));
  CHECK(itz.bond_cohesion / itz.bond_tensile_strength == approx(itz0.bond_cohesion / itz0.bond_tensile_strength).epsilon(1e-14));
  CHECK(itz.stiffness_ratio == itz0.stiffness_ratio);  // κ of the matrix only
  CHECK(itz.friction == itz0.friction);
  CHECK(itz.bond_friction_angle == itz0.bond_friction_angle);
  // The fibre groups are untouched.
  const auto& link = bonded_lpb(t, "fiber-fiber");
  CHECK(link.bond_effective_modulus == bonded_lpb(base, "fiber-fiber").bond_effective_modulus);
  for (std::size_t k = 0; k < t.params<2>().size(); ++k) {
    CHECK(t.params<2>()[k].effective_modulus == base.params<2>()[k].effective_modulus);
    CHECK(t.params<2>()[k].bond_tensile_strength == base.params<2>()[k].bond_tensile_strength);
  }
  CHECK(lab::group_stiffness_ratio(t, "matrix-matrix") == 2.5);
  CHECK(lab::group_stiffness_ratio(base, "matrix-matrix") == 1.5);
}

TEST_CASE("calibration: single-purpose helpers and unknown group names") {
  const specimen::SpecimenGroups base = io::study_group_table();
  const auto m = lab::scale_group_moduli(base, {"fiber-matrix"}, 3.0);
  CHECK(m.params<2>()[0].effective_modulus == approx(3.0 * base.params<2>()[0].effective_modulus).epsilon(1e-15));
  const auto s = lab::scale_group_strengths(base, {"matrix-matrix"}, 0.5);
  CHECK(bonded_lpb(s, "matrix-matrix").bond_tensile_strength == approx(125e6).epsilon(1e-15));
  CHECK(bonded_lpb(s, "matrix-matrix").bond_cohesion == approx(175e6).epsilon(1e-15));
  const auto k = lab::set_group_stiffness_ratio(base, {"matrix-matrix"}, 3.0);
  CHECK(bonded_lpb(k, "matrix-matrix").stiffness_ratio == 3.0);
  CHECK(bonded_lpb(k, "matrix-matrix").bond_stiffness_ratio == 3.0);
  try {
    lab::GroupScaling sel;
    sel.strength_groups = {"matrix-matirx"};
    (void)lab::scale_groups(base, sel, {});
    FAIL("unknown group accepted");
  } catch (const InputError& e) {
    const std::string w = e.what();
    CHECK(w.find("calibration.strength_groups") != std::string::npos);
    CHECK(w.find("matrix-matirx") != std::string::npos);
  }
  CHECK_THROWS_AS((void)lab::scale_group_moduli(base, {"matrix-matrix"}, 0.0), InputError);
}

namespace {
// A law's parameters with names of its own: the calibration finds them by their role tags.
struct RenamedSpringParams {
  double k_normal = 4e6, k_shear = 1e6, modulus = 0.0, ratio = 4.0, break_stress = 5e6;
  double effective_modulus = 7.0;  // named like a modulus but untagged: not a modulus to the calibration
  static constexpr auto fields() {
    using detail::field;
    using detail::Role;
    using B = detail::Bound;
    using P = RenamedSpringParams;
    return std::tuple{field("k_normal", &P::k_normal, B::non_negative, "N/m", Role::normal_stiffness),
                      field("k_shear", &P::k_shear, B::non_negative, "N/m", Role::shear_stiffness),
                      field("modulus", &P::modulus, B::non_negative, "Pa", Role::effective_modulus),
                      field("ratio", &P::ratio, B::positive, "-", Role::stiffness_ratio),
                      field("break_stress", &P::break_stress, B::non_negative, "Pa", Role::strength),
                      field("effective_modulus", &P::effective_modulus, B::any, "-")};
  }
};

template <class P>
std::vector<std::string> tagged(detail::Role role, detail::Part part) {
  std::vector<std::string> names;
  P p{};
  detail::for_each_field(p, [&](const auto& f, auto&) {
    if (f.role == role && f.part == part) names.emplace_back(f.name);
  });
  return names;
}
}  // namespace

TEST_CASE("calibration: roles are the field tables' tags, not field names") {
  using detail::Part;
  using detail::Role;
  using V = std::vector<std::string>;
  // The study's three laws carry the tags the calibration scales by (their values, here).
  CHECK(tagged<contact::LinearParams>(Role::effective_modulus, Part::contact) == V{"effective_modulus"});
  CHECK(tagged<contact::LinearParams>(Role::strength, Part::contact).empty());
  CHECK(tagged<contact::LinearParallelBondParams>(Role::normal_stiffness, Part::contact) == V{"normal_stiffness"});
  CHECK(tagged<contact::LinearParallelBondParams>(Role::normal_stiffness, Part::bond) == V{"bond_normal_stiffness"});
  CHECK(tagged<contact::LinearParallelBondParams>(Role::stiffness_ratio, Part::bond) == V{"bond_stiffness_ratio"});
  CHECK(tagged<contact::LinearParallelBondParams>(Role::strength, Part::bond) == V{"bond_tensile_strength", "bond_cohesion"});
  CHECK(tagged<contact::SoftBondParams>(Role::strength, Part::contact) == V{"bond_tensile_strength", "bond_cohesion"});
  CHECK(tagged<contact::SoftBondParams>(Role::shear_stiffness, Part::contact) == V{"shear_stiffness"});
  CHECK(tagged<contact::SoftBondParams>(Role::effective_modulus, Part::bond).empty());

  // A law with other names: moduli and strengths scale, κ sets ks = kn/κ (stiffnesses given
  // directly, modulus 0), and the untagged field named "effective_modulus" is left alone.
  RenamedSpringParams p;
  lab::calibration_detail::scale_moduli(p, 2.0);
  lab::calibration_detail::scale_strengths(p, 0.5);
  CHECK(p.k_normal == 8e6);
  CHECK(p.k_shear == 2e6);
  CHECK(p.break_stress == 2.5e6);
  CHECK(p.effective_modulus == 7.0);
  lab::calibration_detail::set_kappa(p, 2.0);
  CHECK(p.ratio == 2.0);
  CHECK(p.k_shear == 4e6);  // 8e6 / 2
  // With a modulus the stiffnesses follow from it: ks is not touched.
  p.modulus = 1e9;
  lab::calibration_detail::set_kappa(p, 8.0);
  CHECK(p.ratio == 8.0);
  CHECK(p.k_shear == 4e6);

  // A parallel bond with both sets given directly: κ sets each set's ks from its own kn.
  contact::LinearParallelBondParams b;
  b.effective_modulus = 0.0, b.normal_stiffness = 3e6, b.shear_stiffness = 1e6;
  b.bond_effective_modulus = 0.0, b.bond_normal_stiffness = 6e12, b.bond_shear_stiffness = 1e12;
  lab::calibration_detail::set_kappa(b, 1.5);
  CHECK(b.shear_stiffness == approx(2e6).epsilon(1e-15));
  CHECK(b.bond_shear_stiffness == approx(4e12).epsilon(1e-15));
  CHECK(b.stiffness_ratio == 1.5);
  CHECK(b.bond_stiffness_ratio == 1.5);
}
