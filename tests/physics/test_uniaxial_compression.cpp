// The virtual uniaxial compression test (lab/uniaxial_compression.hpp) on one small matrix-only
// specimen: an 8 mm × 8 mm × 16 mm box of 0.45–0.72 mm balls at porosity 0.42 (the jamming
// porosity of such a small mould, docs/specimen.md §2), about 670 balls and 1 900 parallel bonds
// with the study's matrix group (Table 2-3). What must hold if the test is right:
//   * elastic (unbreakable bonds): the curve is a straight line, and E and ν do not depend on
//     the platen speed (V20: quasi-static);
//   * E doubles when E* and Ē* (and the platens' E*) double (V19, ≤ 2 %); ν does not change;
//   * ν rises with the stiffness ratio κ (V19);
//   * with breakable bonds, the UCS doubles when σ̄c and c̄ double together (V19, ≤ 5 %), the two
//     platen forces agree before the peak (quasi-static equilibrium), bonds break in the
//     matrix group, and the energy ledger closes.
// Each case builds the specimen (0.5 s) and runs 2–3 tests of 6 000–15 000 steps (plus a
// 2 000-step seating stage each).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/lab/calibration.hpp"
#include "sfrcdem/lab/uniaxial_compression.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "support/approx.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;

namespace {

const specimen::Specimen& box() {
  static const specimen::Specimen s = specimen::build_specimen(specimen::spec_from_json(io::Json::parse(R"({
    "seed": 3,
    "domain": {"shape": "box", "size": [0.008, 0.008, 0.016]},
    "aggregate": {"volume_fraction": 0.0},
    "fiber": {"volume_fraction": 0.0},
    "matrix": {"target_porosity": 0.42}
  })")));
  return s;
}

const std::vector<std::string> kMatrix = {"matrix-matrix"};

/// The study's table with matrix bonds that cannot break (σ̄c, c̄ × 1000).
specimen::SpecimenGroups elastic_groups() { return lab::scale_group_strengths(io::study_group_table(), kMatrix, 1e3); }

lab::UniaxialCompressionParams elastic_test(double speed) {
  lab::UniaxialCompressionParams p;
  p.platen_speed = speed;
  p.max_axial_strain = 1e-3;
  p.post_peak_stress_fraction = 0.0;  // no peak: the window is 10–50 % of the final stress
  p.record_interval = 25;
  return p;
}

/// Least-squares slope of σ on ε over the samples with ε in [a, b]·ε_end.
double slope_between(const lab::UniaxialCompressionResult& r, double a, double b) {
  std::vector<double> e, s;
  const double end = r.samples.back().axial_strain;
  for (const lab::CompressionSample& c : r.samples)
    if (c.axial_strain >= a * end && c.axial_strain <= b * end) e.push_back(c.axial_strain), s.push_back(c.axial_stress);
  return lab::fit_line(e, s).slope;
}

}  // namespace

TEST_CASE("uniaxial: an elastic specimen is linear and its E and nu do not depend on the platen speed") {
  const auto fast = lab::uniaxial_compression(box(), elastic_groups(), elastic_test(0.1));
  const auto slow = lab::uniaxial_compression(box(), elastic_groups(), elastic_test(0.05));
  MESSAGE("E " << fast.youngs_modulus / 1e9 << " / " << slow.youngs_modulus / 1e9 << " GPa, nu " << fast.poisson_ratio
               << " / " << slow.poisson_ratio << ", r2 " << fast.modulus_fit_r2 << ", steps " << fast.steps << " / "
               << slow.steps << ", dt " << fast.time_step << " s, gauge particles " << fast.lateral_gauge_particles
               << ", " << fast.wall_seconds + slow.wall_seconds << " s");
  CHECK(fast.stop_reason == "max_axial_strain");
  CHECK(fast.samples.back().axial_strain >= 1e-3);
  CHECK(fast.bonds_initial == fast.samples.back().bonds);  // nothing broke
  CHECK(fast.cracks_at_end == std::vector<std::size_t>(fast.cracks_at_end.size(), 0));
  // Linear: the slope of the lower and the upper half of the curve agree, and the fit is tight.
  const double lower = slope_between(fast, 0.1, 0.5), upper = slope_between(fast, 0.5, 1.0);
  MESSAGE("slope 10-50 % of the strain " << lower / 1e9 << " GPa, 50-100 % " << upper / 1e9 << " GPa");
  CHECK(upper == approx(lower).epsilon(0.02));
  CHECK(fast.modulus_fit_r2 > 0.999);
  // A matrix of E* = 10 GPa, Ē* = 24 GPa at porosity 0.42: E of the order of 10–30 GPa.
  CHECK(fast.youngs_modulus > 10e9);
  CHECK(fast.youngs_modulus < 30e9);
  CHECK(fast.poisson_ratio > 0.05);
  CHECK(fast.poisson_ratio < 0.35);
  // Rate independence (V20-like): halving the speed leaves E and ν where they were.
  CHECK(slow.youngs_modulus == approx(fast.youngs_modulus).epsilon(0.02));
  CHECK(std::abs(slow.poisson_ratio - fast.poisson_ratio) < 0.01);
  CHECK(slow.steps > 1.8 * fast.steps);
  // Quasi-static: the two platens carry nearly the same force; the difference is the inertial
  // lag ~ E·v/c_p, so on average it halves with the speed. (The largest imbalance is a seating
  // sample at the window's start that does not scale with the speed since the specimen is bonded
  // stress free: measured max 0.053 / 0.034, mean 0.0034 / 0.0011.)
  MESSAGE("platen imbalance max " << fast.max_platen_imbalance_before_peak << " / " << slow.max_platen_imbalance_before_peak
                                  << ", mean " << fast.mean_platen_imbalance_before_peak << " / "
                                  << slow.mean_platen_imbalance_before_peak);
  CHECK(fast.max_platen_imbalance_before_peak < 0.15);
  CHECK(slow.mean_platen_imbalance_before_peak < 0.6 * fast.mean_platen_imbalance_before_peak);
}

TEST_CASE("uniaxial: a ramped start closes the gap as v t^2 / (2 t_r) and sends no stress jump into the specimen") {
  auto jump_p = elastic_test(0.2);
  jump_p.max_axial_strain = 6e-4;
  jump_p.record_interval = 10;
  auto ramp_p = jump_p;
  ramp_p.ramp_strain = 2e-4;
  const auto jump = lab::uniaxial_compression(box(), elastic_groups(), jump_p);
  const auto ramp = lab::uniaxial_compression(box(), elastic_groups(), ramp_p);
  // Kinematics: uniform acceleration to v over t_r = 2 eps_r H0 / v, then v.
  const double rate = ramp.platen_speed / ramp.initial_gap, t_r = 2.0 * ramp_p.ramp_strain / rate;
  double worst = 0.0;
  for (const lab::CompressionSample& c : ramp.samples) {
    if (c.time < 0.2 * t_r) continue;  // the first samples: strains of a few 1e-6, round-off dominated
    const double expected = c.time <= t_r ? 0.5 * rate * c.time * c.time / t_r : ramp_p.ramp_strain + rate * (c.time - t_r);
    worst = std::max(worst, std::abs(c.axial_strain - expected) / expected);
  }
  MESSAGE("ramp: t_r " << t_r << " s, worst relative strain error " << worst);
  CHECK(worst < 0.01);  // one step of v/2 in a ramp of ~1000 steps, at most
  // The jump's stress front: the platen stress runs ahead of E·eps at the start (an inertial
  // plateau of about rho c v/2), the ramp's does not. Compared over eps < eps_r/2.
  auto excess = [](const lab::UniaxialCompressionResult& r, double below) {
    double m = 0.0;
    for (const lab::CompressionSample& c : r.samples)
      if (c.axial_strain > 0 && c.axial_strain < below)
        m = std::max(m, c.axial_stress - r.youngs_modulus * c.axial_strain);
    return m;
  };
  const double e_jump = excess(jump, 1e-4), e_ramp = excess(ramp, 1e-4);
  MESSAGE("stress above E eps below eps 1e-4: jump " << e_jump / 1e6 << " MPa, ramp " << e_ramp / 1e6
                                                       << " MPa; E " << jump.youngs_modulus / 1e9 << " / "
                                                       << ramp.youngs_modulus / 1e9 << " GPa");
  CHECK(e_jump > 0.0);
  CHECK(e_ramp < 0.5 * e_jump);
  // The elastic answer is the same (measured 18.36 / 18.66 GPa: the jump's plateau tilts its fit).
  CHECK(ramp.youngs_modulus == approx(jump.youngs_modulus).epsilon(0.03));
}

TEST_CASE("uniaxial: E doubles when the moduli double and nu stays") {
  lab::UniaxialCompressionParams p = elastic_test(0.1);
  const auto base = lab::uniaxial_compression(box(), elastic_groups(), p);
  p.platen_contact.effective_modulus *= 2.0;  // every stiffness of the test doubles
  const auto twice = lab::uniaxial_compression(box(), lab::scale_group_moduli(elastic_groups(), kMatrix, 2.0), p);
  MESSAGE("E " << base.youngs_modulus / 1e9 << " -> " << twice.youngs_modulus / 1e9 << " GPa (ratio "
               << twice.youngs_modulus / base.youngs_modulus << "), nu " << base.poisson_ratio << " -> "
               << twice.poisson_ratio << ", dt " << base.time_step << " -> " << twice.time_step);
  CHECK(twice.youngs_modulus == approx(2.0 * base.youngs_modulus).epsilon(0.02));
  CHECK(std::abs(twice.poisson_ratio - base.poisson_ratio) < 0.01);
  CHECK(twice.time_step == approx(base.time_step / std::sqrt(2.0)).epsilon(0.01));  // dt ∝ 1/√k
}

TEST_CASE("uniaxial: nu rises with the stiffness ratio kappa") {
  std::vector<double> nu, e;
  for (const double kappa : {1.0, 1.5, 3.0}) {
    const auto r = lab::uniaxial_compression(box(), lab::set_group_stiffness_ratio(elastic_groups(), kMatrix, kappa),
                                             elastic_test(0.1));
    nu.push_back(r.poisson_ratio), e.push_back(r.youngs_modulus);
    MESSAGE("kappa " << kappa << ": nu " << r.poisson_ratio << ", E " << r.youngs_modulus / 1e9 << " GPa");
  }
  CHECK(nu[1] > nu[0] + 0.01);
  CHECK(nu[2] > nu[1] + 0.02);
  // E falls a little as κ rises (softer shear springs).
  CHECK(e[2] < e[0]);
  CHECK(e[2] > 0.6 * e[0]);
}

TEST_CASE("uniaxial: UCS doubles when the bond strengths double, platen forces agree before the peak") {
  // Bonds of σ̄c = 25 MPa, c̄ = 35 MPa (the study's ratio, a tenth of its values): peak near
  // 0.19 % strain. 0.2 m/s (12.5 1/s) is within 2 % of the UCS at 0.05 m/s on this box.
  lab::UniaxialCompressionParams p;
  p.platen_speed = 0.2;
  p.record_interval = 25;
  const specimen::SpecimenGroups weak = lab::scale_group_strengths(io::study_group_table(), kMatrix, 0.1);
  const auto one = lab::uniaxial_compression(box(), weak, p);
  const auto two = lab::uniaxial_compression(box(), lab::scale_group_strengths(weak, kMatrix, 2.0), p);
  const std::size_t mm = one.group_index("matrix-matrix");
  MESSAGE("UCS " << one.ucs / 1e6 << " -> " << two.ucs / 1e6 << " MPa (ratio " << two.ucs / one.ucs
                 << "), strain at peak " << one.strain_at_peak << " -> " << two.strain_at_peak << ", E "
                 << one.youngs_modulus / 1e9 << " / " << two.youngs_modulus / 1e9 << " GPa, imbalance "
                 << one.max_platen_imbalance_before_peak << " / " << two.max_platen_imbalance_before_peak
                 << ", cracks at peak " << one.cracks_of(one.cracks_at_peak, "matrix-matrix") << ", at end "
                 << one.cracks_of(one.cracks_at_end, "matrix-matrix") << " of " << one.bonds_initial[mm]
                 << " bonds, steps " << one.steps << " + " << two.steps << ", " << one.wall_seconds + two.wall_seconds
                 << " s, energy residual " << one.energy.residual() << " J of " << one.energy.boundary_work << " J");
  CHECK(one.stop_reason == "post_peak");
  CHECK(two.stop_reason == "post_peak");
  CHECK(two.ucs == approx(2.0 * one.ucs).epsilon(0.05));
  CHECK(two.strain_at_peak == approx(2.0 * one.strain_at_peak).epsilon(0.1));
  // The moduli did not change: neither did E (the window is below the damage).
  CHECK(two.youngs_modulus == approx(one.youngs_modulus).epsilon(0.03));
  // Strength of the order of the bond strength (PC2004: UCS ≈ 1.1–1.3 σ̄c; a small box: wider).
  CHECK(one.ucs > 0.7 * 25e6);
  CHECK(one.ucs < 3.0 * 25e6);
  // Quasi-static equilibrium before the peak: top and bottom platen forces within 2 % on
  // average from a tenth of the peak on, never more than 10 % apart (the inertial lag ~ E·v/c_p
  // weighs most at low stress; crack bursts near the peak send waves).
  MESSAGE("mean imbalance " << one.mean_platen_imbalance_before_peak << " / " << two.mean_platen_imbalance_before_peak);
  CHECK(one.mean_platen_imbalance_before_peak < 0.02);
  CHECK(two.mean_platen_imbalance_before_peak < 0.02);
  CHECK(one.max_platen_imbalance_before_peak < 0.10);
  CHECK(two.max_platen_imbalance_before_peak < 0.10);
  // Damage: bonds broke (in the only bonded group), more at the end than at the peak.
  const std::size_t at_peak = one.cracks_of(one.cracks_at_peak, "matrix-matrix");
  const std::size_t at_end = one.cracks_of(one.cracks_at_end, "matrix-matrix");
  CHECK(at_end > at_peak);
  CHECK(at_end > 0.02 * one.bonds_initial[mm]);
  CHECK(one.samples.back().bonds[mm] + at_end == one.bonds_initial[mm]);
  CHECK(std::isnan(one.itz_broken_fraction));  // no ITZ in a matrix-only specimen
  // The energy ledger closes: what the platens did is in the specimen's terms.
  CHECK(one.energy.boundary_work > 0);
  CHECK(std::abs(one.energy.residual()) < 0.01 * one.energy.boundary_work);
  // The term that closes the balance, bounded from the physics: an onset or release books at
  // most 2κD² (tests/support/transition_bound.hpp), about ¼kn·D² on average, against the ½kn·δ²
  // a loaded contact holds (D the step's relative displacement, δ the overlap): O((D/δ)²) of the
  // energy that passes through the contacts. Here δ ≈ ε_peak·2r̄ ≈ 2e-3 × 1.2 mm ≈ 2 µm, and
  // D ≈ v·dt ≈ 5e-9 m even for neighbours moving apart at the full platen speed v = 0.2 m/s
  // (quasi-statically they do at ε̇·2r̄ ≈ 0.015 m/s), so (D/δ)² ≲ 1e-5; with a few events per
  // contact, grazing contacts and the stiffer platen contacts, |transition| < 1e-4 of the work.
  MESSAGE("transition " << one.energy.transition << " / " << two.energy.transition << " J of "
                        << one.energy.boundary_work << " / " << two.energy.boundary_work << " J put in (dt "
                        << one.time_step << " / " << two.time_step << " s)");
  CHECK(std::abs(one.energy.transition) < 1e-4 * one.energy.boundary_work);
  CHECK(std::abs(two.energy.transition) < 1e-4 * two.energy.boundary_work);
  CHECK(one.energy.broken > 0);
  CHECK(one.energy.local_damping > 0);
}
