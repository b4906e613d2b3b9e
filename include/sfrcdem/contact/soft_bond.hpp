#pragma once
// Soft bond (PFC 6/7/9 `softbond`): a parallel-bond-like bond that softens in tension instead
// of breaking, then an unbonded frictional contact (docs/model.md §3). The fibre–matrix interface of
// the SFRC study. Itasca documents the structure but not the softening equations; every part
// marked [RECONSTRUCTED] below follows docs/model.md §3.3–3.5 (cross-checked with Kratos'
// DEM_parallel_bond_bilinear_damage) and is the one place to change if PFC is found to differ.
//
// Springs (confirmed): one set per unit area, kn, ks [Pa/m], used bonded and unbonded; given, or
// kn = E*/L, ks = kn/κ* (deformability). Cross section of bond_geometry.hpp: R̄ = λ·min(R1, R2)
// (λ·R1 for a wall), A = πR̄², I = πR̄⁴/4, J = 2I. Contact stiffnesses kn·A, ks·A, ks·J, kn·I.
//
// Bonded, elastic (confirmed structure, §3.2). Installed stress free (PFC forces sb_mode = 1).
// The law stores the undamaged (elastic) spring state, updated like the parallel bond:
//   Fnᵉ ← Fnᵉ − kn·A·Δd_n    Fs ← rot(Fs) − ks·A·Δd_s    Mt ← Mt − ks·J·Δθ_t    Mbᵉ ← rot(Mbᵉ) − kn·I·Δθ_b
// Tensile softening [RECONSTRUCTED, §3.3]. Peripheral elongation (normal + bending, tension
// positive) u = −Fnᵉ/(kn·A) + β·|Mbᵉ|·R̄/(kn·I) = u_n + β·R̄·|θ_b|, so σᵉ = kn·u; u_max = max u.
//   u_t = σc/kn (onset)      σ_env(u) = σc − (kn/ξ)(u − u_t) for u > u_t      u_crit = u_t(1 + ξ(1 − γ))
//   secant damage D = 1 − σ_env(u_max)/(kn·u_max) for u_max > u_t, else 0
//   Fn = (1 − D)·Fnᵉ in tension, Fnᵉ in compression (compression unaffected);  Mb = (1 − D)·Mbᵉ;
//   Fs, Mt stay elastic (shear is brittle, below).
// So loading follows the envelope, unloading and reloading follow the secant to the origin.
// Removal in tension when σ_env(u_max) < γ·σc, i.e. u_max > u_crit: mode `softening_exhausted`,
// or `tension` when there is no softening branch (ξ(1 − γ) = 0: then D stays 0 and the law is
// the brittle parallel bond exactly).
// Shear failure [RECONSTRUCTED, §3.4], checked after tension: τ = |Fs|/A + β|Mt|R̄/J >
// τc = c − min(σ_avg, σc)·tan φ with σ_avg = −Fn/A the current (softened) average stress:
// immediate removal, mode `shear`, no shear softening.
// Unbonded (never bonded, or after removal; §3.5): the linear law of linear.hpp with kn·A, ks·A,
// Coulomb friction μ (the residual interface friction) and its dashpots; normal update mode as
// given (PFC sb_mode) for a never-bonded contact, incremental once it has been bonded.
// Moment resistance [RECONSTRUCTED / UNVERIFIED, Jiang et al. 2015 style], off by default
// (the study's fibre–matrix interface is "linear + Coulomb"); when on:
//   Mb ← rot(Mb) − kn·I·Δθ_b, |Mb| ≤ λ_b·Fn·R̄/4        Mt ← Mt − ks·J·Δθ_t, |Mt| ≤ ζ_t·μ·Fn·R̄
// On removal [RECONSTRUCTED] the springs keep their state, re-limited to the unbonded law:
// Fn ← max(0, Fn), |Fs| ≤ μFn, moments clipped (zero when moment resistance is off); all zero
// if the notional surfaces are apart.
// Dashpots: while bonded the full viscous force −c·Δd/dt acts (bonded contacts carry tension and
// do not slide, so dp_mode concerns only the unbonded contact); unbonded, as linear.hpp.
//
// Energies. Stored (secant): ½(1 − D)Fnᵉ²/(knA) in tension or ½Fnᵉ²/(knA) in compression,
// + ½|Fs|²/(ksA) + ½Mt²/(ksJ) + ½(1 − D)|Mbᵉ|²/(knI); unbonded: the linear part + ½|Mb|²/(knI)
// + ½Mt²/(ksJ). Softening dissipation booked per step while the bond is damaged (§3.3):
//   ΔE_soft = E_old + W − E_new,  W = −½(F_old + F_new)·Δd − ½(M_old + M_new)·Δθ  (bond force and
//   moment on piece 2, old values carried into the current frame)
// which is exact along the linear branches of the envelope and zero on secant unloading.
// On removal tally.broken gets the rest of what the step takes out of the bond, so work =
// stored + dissipated holds exactly per contact; the break record gets E_new − E_after, the
// strain energy released. Monotonic tension to removal: W/A = ½σc·u_t·[1 + ξ(1 − γ²)], of
// which ½γσc·u_crit is released at removal (docs/model.md §3.3, §3.6).
// An unbonded contact that parts books its last half step (dashpot, spring and moment-spring
// release) as LinearPart::release does. See docs/contact_laws.md for the parameter map.
// Strengths are compared with a strict `>` (as in linear_parallel_bond.hpp).
#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <tuple>

#include "sfrcdem/contact/bond_geometry.hpp"
#include "sfrcdem/contact/contact_frame.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/detail/fields.hpp"

namespace sfrcdem::contact {

struct SoftBondParams {
  // The springs, per unit area, bonded and unbonded.
  double normal_stiffness = 0.0;      ///< kn [Pa/m] (PFC kn), used when effective_modulus is 0
  double shear_stiffness = 0.0;       ///< ks [Pa/m] (PFC ks), used when effective_modulus is 0
  double effective_modulus = 0.0;     ///< E* [Pa] (PFC emod, method deformability); > 0 selects kn = E*/L
  double stiffness_ratio = 1.0;       ///< κ* = kn/ks [-] (PFC kratio), with effective_modulus
  double friction = 0.0;              ///< μ [-] (PFC fric), Coulomb coefficient of the unbonded contact
  double normal_damping_ratio = 0.0;  ///< β_n [-] (PFC dp_nratio)
  double shear_damping_ratio = 0.0;   ///< β_s [-] (PFC dp_sratio)
  int dashpot_mode = 0;               ///< PFC dp_mode, for the unbonded contact (as linear.hpp)
  double reference_gap = 0.0;         ///< g_r [m] (PFC rgap)
  int normal_update_mode = 0;         ///< PFC sb_mode for never-bonded contacts: 0 absolute, 1 incremental
  // The bond.
  double bond_radius_multiplier = 1.0;      ///< λ [-] (PFC sb_rmul)
  double bond_tensile_strength = 0.0;       ///< σc [Pa] (PFC sb_ten)
  double bond_cohesion = 0.0;               ///< c [Pa] (PFC sb_coh)
  double bond_friction_angle = 0.0;         ///< φ [deg] (PFC sb_fa)
  double moment_contribution_factor = 1.0;  ///< β [-] (PFC sb_mcf)
  double softening_factor = 0.0;            ///< ξ [-] (PFC sb_soft): softening slope −kn/ξ; 0 = brittle
  double softening_tensile_strength_factor = 0.0;  ///< γ [-] (PFC sb_cut): removal at σ_env = γσc
  // Moment resistance of the unbonded contact [RECONSTRUCTED].
  int unbonded_moment_resistance = 0;        ///< (no PFC name) 1: Jiang-style moment limits, 0: none
  double bending_friction_multiplier = 1.0;  ///< λ_b [-] (PFC sb_bmul): |Mb| ≤ λ_b·Fn·R̄/4
  double twisting_friction_factor = 0.65;    ///< ζ_t [-] (no PFC name; Jiang 2015): |Mt| ≤ ζ_t·μ·Fn·R̄

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using detail::Role;
    using P = SoftBondParams;
    return std::tuple{
        field("normal_stiffness", &P::normal_stiffness, Bound::non_negative, "Pa/m", Role::normal_stiffness),
        field("shear_stiffness", &P::shear_stiffness, Bound::non_negative, "Pa/m", Role::shear_stiffness),
        field("effective_modulus", &P::effective_modulus, Bound::non_negative, "Pa", Role::effective_modulus),
        field("stiffness_ratio", &P::stiffness_ratio, Bound::positive, "-", Role::stiffness_ratio),
        field("friction", &P::friction, Bound::non_negative, "-"),
        field("normal_damping_ratio", &P::normal_damping_ratio, Bound::non_negative, "-"),
        field("shear_damping_ratio", &P::shear_damping_ratio, Bound::non_negative, "-"),
        field("dashpot_mode", &P::dashpot_mode, Bound::non_negative, "-"),
        field("reference_gap", &P::reference_gap, Bound::any, "m"),
        field("normal_update_mode", &P::normal_update_mode, Bound::non_negative, "-"),
        field("bond_radius_multiplier", &P::bond_radius_multiplier, Bound::positive, "-"),
        field("bond_tensile_strength", &P::bond_tensile_strength, Bound::non_negative, "Pa", Role::strength),
        field("bond_cohesion", &P::bond_cohesion, Bound::non_negative, "Pa", Role::strength),
        field("bond_friction_angle", &P::bond_friction_angle, Bound::non_negative, "deg"),
        field("moment_contribution_factor", &P::moment_contribution_factor, Bound::unit_interval, "-"),
        field("softening_factor", &P::softening_factor, Bound::non_negative, "-"),
        field("softening_tensile_strength_factor", &P::softening_tensile_strength_factor, Bound::unit_interval, "-"),
        field("unbonded_moment_resistance", &P::unbonded_moment_resistance, Bound::non_negative, "-"),
        field("bending_friction_multiplier", &P::bending_friction_multiplier, Bound::non_negative, "-"),
        field("twisting_friction_factor", &P::twisting_friction_factor, Bound::non_negative, "-")};
  }

  void validate(std::string_view context = "") const {
    detail::check_fields(*this, context);
    const std::string c(context);
    require(normal_damping_ratio < 1, c + "normal_damping_ratio", "< 1 (underdamped)", normal_damping_ratio);
    require(shear_damping_ratio < 1, c + "shear_damping_ratio", "< 1 (underdamped)", shear_damping_ratio);
    require(dashpot_mode >= 0 && dashpot_mode <= 3, c + "dashpot_mode", "0, 1, 2 or 3", dashpot_mode);
    require(normal_update_mode == 0 || normal_update_mode == 1, c + "normal_update_mode", "0 or 1",
            normal_update_mode);
    require(unbonded_moment_resistance == 0 || unbonded_moment_resistance == 1, c + "unbonded_moment_resistance",
            "0 or 1", unbonded_moment_resistance);
    require(bond_friction_angle < 90.0, c + "bond_friction_angle", "< 90 degrees", bond_friction_angle);
    // The same springs are the bond and the contact: without a normal stiffness there is neither,
    // and the elongation u = σ/kn that drives the softening is undefined.
    require(effective_modulus > 0.0 || normal_stiffness > 0.0, c + "normal_stiffness",
            "> 0 (or set effective_modulus > 0)", normal_stiffness);
  }
};

struct SoftBondState {
  LinearState linear;                  ///< unbonded springs kn·A, ks·A [N/m], dashpots and the frame n of the last step
  BondSection section;                 ///< R̄ (A, I, J follow from it)
  double kn = 0.0;                     ///< kn [Pa/m]
  double ks = 0.0;                     ///< ks [Pa/m]
  double normal_force = 0.0;           ///< bonded: undamaged Fnᵉ [N], compressive positive, tension allowed
  Vec3 shear_force = Vec3::Zero();     ///< bonded: Fs on piece 2 [N], in the contact plane
  double twisting_moment = 0.0;        ///< Mt [N·m] along n (bonded: elastic; unbonded: limited)
  Vec3 bending_moment = Vec3::Zero();  ///< Mb [N·m] in the plane (bonded: undamaged Mbᵉ; unbonded: limited)
  double max_elongation = 0.0;         ///< u_max [m], the damage driver (irreversible)
  double damage = 0.0;                 ///< D [-] of the secant rule
  BondStatus status = BondStatus::never_bonded;
  bool bending_slip = false;           ///< PFC sb_slipb (unbonded, moment resistance on)
  bool twisting_slip = false;          ///< PFC sb_slipt
  std::uint8_t padding[5] = {};  ///< explicit padding, zero: a saved state has the same bytes on every run
};
static_assert(sizeof(SoftBondState) == sizeof(LinearState) + sizeof(BondSection) + 6 * sizeof(double) + 2 * sizeof(Vec3) + 8,
              "SoftBondState has hidden padding");

/// A SoftBondState read back as bytes (a checkpoint) holds valid flags and kinds.
inline bool checkpoint_valid(const SoftBondState& s) {
  return checkpoint_valid(s.linear) && checkpoint_valid(s.status) &&
         sfrcdem::detail::bool_bytes_ok(s.bending_slip) && sfrcdem::detail::bool_bytes_ok(s.twisting_slip);
}

/// The soft bond as a contact-law policy (concepts.hpp: ContactLaw).
struct SoftBond {
  static constexpr std::string_view name = "soft_bond";
  using Params = SoftBondParams;
  using State = SoftBondState;
  static constexpr bool bonded = true;

  /// Installs a bond at the current configuration (PFC `bond` method): stress free. The bond's
  /// springs are the contact's, so both BondInstall modes start the whole contact at zero force.
  static void initialize(const Params& p, const ContactGeometry& g, State& s,
                         BondInstallation = BondInstall::bond_only) {
    initialize_unbonded(p, g, s);
    s.status = BondStatus::bonded;
  }

  /// A soft-bond contact that was never bonded: the unbonded frictional contact only.
  static void initialize_unbonded(const Params& p, const ContactGeometry& g, State& s) {
    s.section = BondSection::of(p.bond_radius_multiplier, g);
    if (p.effective_modulus > 0.0) {
      s.kn = p.effective_modulus / g.stiffness_length();
      s.ks = s.kn / p.stiffness_ratio;
    } else {
      s.kn = p.normal_stiffness;
      s.ks = p.shear_stiffness;
    }
    LinearState& l = s.linear;
    l = LinearState{};
    l.normal = g.normal;
    l.kn = s.kn * s.section.area();
    l.ks = s.ks * s.section.area();
    l.cn = 2.0 * p.normal_damping_ratio * std::sqrt(g.effective_mass * l.kn);
    l.cs = 2.0 * p.shear_damping_ratio * std::sqrt(g.effective_mass * l.ks);
    clear_springs(s);
    s.max_elongation = 0.0;
    s.damage = 0.0;
    s.status = BondStatus::never_bonded;
    s.bending_slip = s.twisting_slip = false;
  }

  static bool is_bonded(const State& s) {
    return s.status == BondStatus::bonded || s.status == BondStatus::softening;
  }
  /// R̄ [m] of the bond's cross section.
  static double bond_radius(const State& s) { return s.section.radius; }
  /// g_r [m]: the unbonded contact engages at gap ≤ g_r.
  static double reference_gap(const Params& p) { return p.reference_gap; }

  /// Stress-free start of a contact found at the first step: the unbonded springs at zero force
  /// at the current overlap, incremental from there (a bond's springs are zero-force already).
  static void start_at_rest(const Params& p, const ContactGeometry& g, State& s) {
    LinearPart::start_at_rest(linear_params(p, s.status != BondStatus::never_bonded), g, s.linear);
  }

  /// The step's force; on the removal step `broken` is filled (pending true) for the engine's
  /// crack log, otherwise it is left as it was (a one-step record, not part of the state).
  static ContactForce force(const Params& p, const ContactGeometry& g, State& s, double dt, EnergyTally& tally,
                            BondBreak& broken) {
    return is_bonded(s) ? bonded_force(p, g, s, dt, tally, broken) : unbonded_force(p, g, s, dt, tally);
  }
  /// The step's force without its break record (a caller that keeps no crack log).
  static ContactForce force(const Params& p, const ContactGeometry& g, State& s, double dt, EnergyTally& tally) {
    BondBreak ignored;
    return force(p, g, s, dt, tally, ignored);
  }

  /// Bonded (also while softening) the contact lives whatever the gap; then while it touches.
  static bool keeps_contact(const Params& p, const ContactGeometry& g, const State& s) {
    return is_bonded(s) || g.gap - p.reference_gap <= 0.0;
  }

  /// The engine ends the contact (unbonded and apart): what its springs and dashpot still
  /// hold leaves the ledger as linear.hpp books it (dashpot half step, release mismatch).
  static void release(const Params&, const ContactGeometry& g, const State& s, EnergyTally& tally) {
    book_release(s, g, tally);
  }

  /// Recoverable (secant) strain energy of the springs [J].
  static double strain_energy(const Params&, const State& s) {
    if (is_bonded(s)) return bonded_energy(s, s.normal_force, s.shear_force, s.twisting_moment, s.bending_moment, s.damage);
    return LinearPart::strain_energy(s.linear) + moment_energy(s, s.twisting_moment, s.bending_moment);
  }

  /// While bonded (or softening) the soft bond's springs are the bond: all of its strain
  /// energy is bond strain energy; after the break its linear springs hold strain energy [J].
  static double bond_strain_energy(const Params& p, const State& s) { return is_bonded(s) ? strain_energy(p, s) : 0.0; }

  /// Spring force and moment on piece 2 held by the state (softened while damaged), dashpots excluded.
  static ContactForce elastic_force(const Params&, const State& s) {
    const Vec3& n = s.linear.normal;
    if (is_bonded(s))
      return {damaged_normal(s.normal_force, s.damage) * n + s.shear_force,
              s.twisting_moment * n + (1.0 - s.damage) * s.bending_moment};
    return {LinearPart::elastic_force(s.linear), s.twisting_moment * n + s.bending_moment};
  }

  static ContactStiffness stiffness(const Params& p, const State& s) {
    const double kn = linear_detail::effective_stiffness(s.linear.kn, p.normal_damping_ratio);
    const double ks = linear_detail::effective_stiffness(s.linear.ks, p.shear_damping_ratio);
    const bool moments = is_bonded(s) || p.unbonded_moment_resistance == 1;
    return {std::max(kn, ks), ks, moments ? s.ks * s.section.polar() + s.kn * s.section.inertia() : 0.0};
  }

  /// σ, τ, σ_avg, τc of the bond with its current damage (PFC sb_sigma, sb_tau, sb_shear).
  static BondStresses stresses(const Params& p, const State& s) {
    if (!is_bonded(s)) return {};
    return bond_stresses(s.section.properties(), strength(p), p.moment_contribution_factor,
                         damaged_normal(s.normal_force, s.damage), s.shear_force, s.twisting_moment,
                         (1.0 - s.damage) * s.bending_moment);
  }

  /// u_t = σc/kn, where softening starts [m].
  static double onset_elongation(const Params& p, const State& s) { return p.bond_tensile_strength / s.kn; }
  /// u_crit = u_t(1 + ξ(1 − γ)), where the bond is removed [m].
  static double critical_elongation(const Params& p, const State& s) {
    return onset_elongation(p, s) * (1.0 + p.softening_factor * (1.0 - p.softening_tensile_strength_factor));
  }
  /// σ_env(u) [Pa] of the reconstructed bilinear envelope (not clipped at γσc).
  static double envelope(const Params& p, const State& s, double u) {
    const double u_t = onset_elongation(p, s);
    if (u <= u_t) return p.bond_tensile_strength;
    if (brittle(p)) return 0.0;
    return std::max(0.0, p.bond_tensile_strength - s.kn / p.softening_factor * (u - u_t));
  }

 private:
  static BondStrength strength(const Params& p) {
    return BondStrength::of(p.bond_tensile_strength, p.bond_cohesion, p.bond_friction_angle);
  }
  /// No softening branch: the bond breaks at u_t like a parallel bond.
  static bool brittle(const Params& p) {
    return p.softening_factor * (1.0 - p.softening_tensile_strength_factor) <= 0.0;
  }
  static double damage_at(const Params& p, const State& s, double u_max) {
    if (brittle(p) || u_max <= onset_elongation(p, s)) return 0.0;
    return std::clamp(1.0 - envelope(p, s, u_max) / (s.kn * u_max), 0.0, 1.0);
  }
  static double damaged_normal(double fn_elastic, double damage) {
    return fn_elastic < 0.0 ? (1.0 - damage) * fn_elastic : fn_elastic;
  }

  static double bonded_energy(const State& s, double fn, const Vec3& fs, double mt, const Vec3& mb, double damage) {
    using bond_detail::spring_energy;
    const SectionProperties b = s.section.properties();
    const double normal_factor = fn < 0.0 ? 1.0 - damage : 1.0;
    return normal_factor * spring_energy(fn * fn, s.kn * b.area) + spring_energy(fs.squaredNorm(), s.ks * b.area) +
           spring_energy(mt * mt, s.ks * b.polar) + (1.0 - damage) * spring_energy(mb.squaredNorm(), s.kn * b.inertia);
  }
  static double moment_energy(const State& s, double mt, const Vec3& mb) {
    using bond_detail::spring_energy;
    return spring_energy(mt * mt, s.ks * s.section.polar()) + spring_energy(mb.squaredNorm(), s.kn * s.section.inertia());
  }

  static void clear_springs(State& s) {
    s.normal_force = 0.0;
    s.shear_force.setZero();
    s.twisting_moment = 0.0;
    s.bending_moment.setZero();
  }

  /// The linear part's parameters; a contact that has been bonded stays incremental (PFC
  /// forces sb_mode = 1 on bonding), so removal causes no jump to the absolute overlap force.
  static LinearParams linear_params(const Params& p, bool was_bonded) {
    LinearParams l;
    l.friction = p.friction;
    l.normal_damping_ratio = p.normal_damping_ratio;
    l.shear_damping_ratio = p.shear_damping_ratio;
    l.dashpot_mode = p.dashpot_mode;
    l.reference_gap = p.reference_gap;
    l.normal_update_mode = was_bonded ? 1 : p.normal_update_mode;
    return l;
  }

  /// Clips a trial moment to `limit`, books the rolling/twisting slip like §1.5, returns whether it slid.
  static bool limit_moment(Vec3& m, const Vec3& m_old, const Vec3& dth, double k, double limit, EnergyTally& tally) {
    const double magnitude = m.norm();
    if (magnitude <= limit) return false;
    m *= magnitude > 0.0 ? limit / magnitude : 0.0;
    const Vec3 slip = dth + (k > 0.0 ? ((m - m_old) / k).eval() : Vec3::Zero().eval());
    tally.slip += -std::min(0.0, (0.5 * (m + m_old)).dot(slip));
    return true;
  }

  /// The last half step of an unbonded contact that ends: the dashpot force of the previous
  /// step (also left by the bonded dashpot when a bond is removed apart), the springs'
  /// stored energy minus the half-step work ½F·Δd, and the same for the moment springs.
  static void book_release(const State& s, const ContactGeometry& g, EnergyTally& tally) {
    if (s.linear.active) {
      LinearPart::release(s.linear, g, tally);
    } else {
      tally.dashpot += -0.5 * s.linear.dashpot_force.dot(g.displacement_increment);
    }
    tally.transition += moment_energy(s, s.twisting_moment, s.bending_moment) -
                        0.5 * (s.twisting_moment * s.linear.normal + s.bending_moment).dot(g.rotation_increment);
  }

  static ContactForce unbonded_force(const Params& p, const ContactGeometry& g, State& s, double dt, EnergyTally& tally) {
    // Driven past the point where the engine would have ended it: book the end, then the
    // linear part carries nothing (and zeroes its state).
    if (g.gap - p.reference_gap > 0.0) book_release(s, g, tally);
    // One frame rotation for the linear part's shear and the moment (LinearPart::force moves
    // s.linear.normal on).
    const FrameRotation frame(s.linear.normal, g.normal, g.twist_angle);
    ContactForce out =
        LinearPart::force(linear_params(p, s.status != BondStatus::never_bonded), g, s.linear, dt, tally, frame);
    if (p.unbonded_moment_resistance == 0 || !s.linear.active) {
      s.twisting_moment = 0.0;
      s.bending_moment.setZero();
      s.bending_slip = s.twisting_slip = false;
      return out;
    }
    const Vec3& n = g.normal;
    const double fn = s.linear.normal_force;
    const Vec3& dth = g.rotation_increment;
    const double dth_t = dth.dot(n);
    const Vec3 dth_b = dth - dth_t * n;
    const double kb = s.kn * s.section.inertia(), kt = s.ks * s.section.polar();

    const Vec3 mb_old = frame.apply(s.bending_moment);
    Vec3 mb = mb_old - kb * dth_b;
    s.bending_slip = limit_moment(mb, mb_old, dth_b, kb, p.bending_friction_multiplier * fn * s.section.radius / 4.0, tally);

    const Vec3 mt_old = s.twisting_moment * n;
    Vec3 mt = mt_old - kt * dth_t * n;
    s.twisting_slip = limit_moment(mt, mt_old, dth_t * n, kt, p.twisting_friction_factor * p.friction * fn * s.section.radius, tally);

    s.bending_moment = mb;
    s.twisting_moment = mt.dot(n);
    out.moment = mt + mb;
    return out;
  }

  static ContactForce bonded_force(const Params& p, const ContactGeometry& g, State& s, double dt, EnergyTally& tally,
                                   BondBreak& broken) {
    const Vec3& n = g.normal;
    const Vec3 n_old = s.linear.normal;  // a copy: the frame is moved on below
    const SectionProperties b = s.section.properties();
    const double beta = p.moment_contribution_factor;

    // Old state, carried into the current frame.
    const double d_old = s.damage;
    const double fn_old = s.normal_force, mt_old = s.twisting_moment;
    const FrameRotation frame(n_old, n, g.twist_angle);
    const Vec3 fs_old = frame.apply(s.shear_force);
    const Vec3 mb_old = frame.apply(s.bending_moment);
    const double energy_old = bonded_energy(s, fn_old, fs_old, mt_old, mb_old, d_old);
    const Vec3 force_old = damaged_normal(fn_old, d_old) * n + fs_old;
    const Vec3 moment_old = mt_old * n + (1.0 - d_old) * mb_old;

    // Undamaged springs.
    const Vec3& dd = g.displacement_increment;
    const Vec3& dth = g.rotation_increment;
    const double dd_n = dd.dot(n), dth_t = dth.dot(n);
    const Vec3 dd_s = dd - dd_n * n, dth_b = dth - dth_t * n;
    const double fn_e = fn_old - s.kn * b.area * dd_n;
    const Vec3 fs = fs_old - s.ks * b.area * dd_s;
    const double mt = mt_old - s.ks * b.polar * dth_t;
    const Vec3 mb_e = mb_old - s.kn * b.inertia * dth_b;

    // Damage from the peripheral elongation u = σᵉ/kn [RECONSTRUCTED].
    const double u = (-fn_e / b.area + beta * mb_e.norm() * b.radius / b.inertia) / s.kn;
    const double u_max = std::max(s.max_elongation, u);
    const double damage = damage_at(p, s, u_max);
    const double fn = damaged_normal(fn_e, damage);
    const Vec3 mb = (1.0 - damage) * mb_e;
    const Vec3 force_new = fn * n + fs;
    const Vec3 moment_new = mt * n + mb;
    const double energy_new = bonded_energy(s, fn_e, fs, mt, mb_e, damage);

    // Bonded dashpots: full viscous force (trapezoidal energy, as linear.hpp).
    const Vec3 dashpot = -(s.linear.cn * dd_n / dt) * n - (s.linear.cs / dt) * dd_s;
    tally.dashpot += -0.5 * (dashpot + s.linear.dashpot_force).dot(dd);
    s.linear.dashpot_force = dashpot;

    // Softening dissipation: work done on the bond minus the change of what it stores.
    double softening = 0.0;
    if (damage > 0.0 || d_old > 0.0) {
      const double work = -0.5 * (force_old + force_new).dot(dd) - 0.5 * (moment_old + moment_new).dot(dth);
      softening = energy_old + work - energy_new;
      tally.softening += softening;
    }

    const BondStrength st = strength(p);
    BreakMode mode = BreakMode::none;
    double exceeded = 0.0;
    if (u_max > critical_elongation(p, s)) {  // tension first, as the parallel bond
      mode = brittle(p) ? BreakMode::tension : BreakMode::softening_exhausted;
      exceeded = brittle(p) ? st.tensile : p.softening_tensile_strength_factor * st.tensile;
    } else if (bond_shear_passed(b, st, beta, fn, fs, mt)) {
      mode = BreakMode::shear;  // exceeded: τ̄c, from the record's stresses below
    }

    s.linear.normal = n;
    s.max_elongation = u_max;
    s.damage = damage;
    if (mode == BreakMode::none) {
      s.normal_force = fn_e;
      s.shear_force = fs;
      s.twisting_moment = mt;
      s.bending_moment = mb_e;
      if (damage > 0.0) s.status = BondStatus::softening;
      return {force_new + dashpot, moment_new};
    }

    // Removal [RECONSTRUCTED]: hand the springs to the unbonded contact, re-limited.
    const bool engaged = g.gap - p.reference_gap <= 0.0;
    LinearState& l = s.linear;
    l.normal_force = engaged ? std::max(0.0, fn) : 0.0;
    const double shear_limit = p.friction * l.normal_force;
    l.shear_force = engaged ? fs : Vec3::Zero().eval();
    l.slipping = engaged && fs.norm() > shear_limit;
    if (l.slipping) l.shear_force *= shear_limit / fs.norm();
    l.active = engaged;
    clear_springs(s);
    s.bending_slip = s.twisting_slip = false;
    if (engaged && p.unbonded_moment_resistance == 1) {
      Vec3 mb_kept = mb;
      const double limit_b = p.bending_friction_multiplier * l.normal_force * b.radius / 4.0;
      if (mb_kept.norm() > limit_b) mb_kept *= limit_b / mb_kept.norm();
      const double limit_t = p.twisting_friction_factor * p.friction * l.normal_force * b.radius;
      s.twisting_moment = std::clamp(mt, -limit_t, limit_t);
      s.bending_moment = mb_kept;
    }
    const double energy_after = LinearPart::strain_energy(l) + moment_energy(s, s.twisting_moment, s.bending_moment);
    const Vec3 force_kept = l.normal_force * n + l.shear_force;
    const Vec3 moment_kept = s.twisting_moment * n + s.bending_moment;
    const double work_kept = -0.5 * (force_old + force_kept).dot(dd) - 0.5 * (moment_old + moment_kept).dot(dth);
    tally.broken += energy_old + work_kept - energy_after - softening;
    const BondStresses str = bond_stresses(b, st, beta, fn, fs, mt, mb);  // with roots: for the record
    if (mode == BreakMode::shear) exceeded = str.shear_strength;
    broken = {.pending = true, .mode = mode, .sigma = str.sigma, .tau = str.tau, .strength = exceeded,
              .energy = energy_new - energy_after};
    s.status = mode == BreakMode::shear       ? BondStatus::broken_shear
               : mode == BreakMode::tension   ? BondStatus::broken_tension
                                              : BondStatus::broken_softening;
    return {force_kept + dashpot, moment_kept};
  }
};

}  // namespace sfrcdem::contact
