#pragma once
// Linear parallel bond (PFC `linearpbond`; Potyondy & Cundall 2004, IJRMMS 41:1329–1364).
//
// The linear law of linear.hpp (springs, no tension, Coulomb slip, dashpots) in parallel with
// a finite-size elastic bond that carries force and moment (docs/model.md §2). With dashpots off and
// g_r = 0 this is the 2004 parallel bond.
//
// Bond geometry (bond_geometry.hpp): R̄ = λ·min(R1, R2) (λ·R1 for a wall), A = πR̄², I = πR̄⁴/4,
// J = 2I. Bond stiffness [Pa/m] given (k̄n, k̄s) or from the bond deformability method:
// k̄n = Ē*/L, k̄s = k̄n/κ̄*, L = R1 + R2 (ball–ball) or R1 (ball–wall).
// Creation (initialize): bond force and moment zero at that configuration (stress free), so a
// bond may bridge a gap. The linear part engages iff g_s ≤ 0; by default (BondInstall::bond_only,
// PFC) bonding leaves it as it is, so it keeps k_n·δ of an existing overlap; with
// BondInstall::stress_free it restarts at zero force there and updates incrementally.
// With linear_part_while_bonded = 0 the linear part is off while the bond holds (the bonded pairs
// of ESyS-Particle and YADE) and starts at the break at zero force, incrementally from there.
// Update per step, after carrying the stored shear force and bending moment into the current
// contact plane (contact_frame.hpp; the twist part follows the normal by construction):
//   F̄n ← F̄n − k̄n·A·Δd_n        F̄s ← rot(F̄s) − k̄s·A·Δd_s          (F̄n compressive positive)
//   M̄t ← M̄t − k̄s·J·Δθ_t        M̄b ← rot(M̄b) − k̄n·I·Δθ_b
// Force on piece 2: linear part + F̄n·n + F̄s; contact moment on piece 2: M̄t·n + M̄b.
// Failure, checked after the update (docs/model.md §2.5–2.6), tension first:
//   σ̄ = −F̄n/A + β|M̄b|R̄/I > σc                    → tension crack
//   τ̄ = |F̄s|/A + β|M̄t|R̄/J > τ̄c = c − min(σ_avg, σc)·tan φ   → shear crack
// On break the bond force and moment are zeroed on that very step (PFC deletes the bond), the
// status flips to broken_tension / broken_shear and the contact carries on as the linear law.
// Bond strain energy (§2.7): ½F̄n²/(k̄nA) + ½|F̄s|²/(k̄sA) + ½M̄t²/(k̄sJ) + ½|M̄b|²/(k̄nI).
// Energy at break (§5): the record gets the strain energy of the updated bond (what PFC passes
// to bond_break). tally.broken gets what the bond actually takes out of the system on that step:
// its strain energy at the start of the step plus the trapezoidal work −½(F̄_old + 0)·Δd −
// ½(M̄_old + 0)·Δθ done on it, so that work = stored + dissipated holds exactly per contact.
// The two differ by ½F̄·Δd, which vanishes as the step shrinks. When the linear part parts
// while the bond holds, the law books its last half step as LinearPart::release does (the
// engine only ends contacts that keeps_contact lets go). The dashpots are the linear part's:
// they act only while the notional surfaces touch.
// Deviation from docs/model.md §2.6: strengths are compared with a strict `>` (a stress must exceed
// its strength), so a bond of zero strength survives while it carries no load.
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

/// Parameters of the linear parallel bond: the linear part's (inherited, so the JSON table
/// stays flat: `normal_stiffness`, `effective_modulus`, `friction`, ...) plus the bond's.
struct LinearParallelBondParams : LinearParams {
  double bond_radius_multiplier = 1.0;      ///< λ̄ [-] (PFC pb_rmul)
  double bond_normal_stiffness = 0.0;       ///< k̄n [Pa/m] (PFC pb_kn), used when bond_effective_modulus is 0
  double bond_shear_stiffness = 0.0;        ///< k̄s [Pa/m] (PFC pb_ks), used when bond_effective_modulus is 0
  double bond_effective_modulus = 0.0;      ///< Ē* [Pa] (PFC pb_emod); > 0 selects k̄n = Ē*/L
  double bond_stiffness_ratio = 1.0;        ///< κ̄* = k̄n/k̄s [-] (PFC pb_kratio), with bond_effective_modulus
  double bond_tensile_strength = 0.0;       ///< σ̄c [Pa] (PFC pb_ten)
  double bond_cohesion = 0.0;               ///< c̄ [Pa] (PFC pb_coh)
  double bond_friction_angle = 0.0;         ///< φ̄ [deg] (PFC pb_fa)
  double moment_contribution_factor = 1.0;  ///< β̄ [-] (PFC pb_mcf), scales the moment terms of σ̄, τ̄
  /// Coefficient of variation [-] of σ̄c and c̄ over the group's bonds (PC2004's "mean ± std.
  /// dev." strengths): each bond draws its two strengths independently, normal with this
  /// std/mean, truncated at ±2 std; 0 (the default) gives every bond the mean. < 0.5.
  double bond_strength_scatter = 0.0;
  /// 1 (PFC linearpbond, the default): the linear part acts beside the intact bond. 0: the bond
  /// alone while intact, the linear part from the break on, starting at zero force there (the
  /// bonded pairs of ESyS-Particle and YADE, and docs/peers.md's W2).
  int linear_part_while_bonded = 1;

  static constexpr auto bond_fields() {
    using detail::Bound;
    using detail::field;
    using detail::Part;
    using detail::Role;
    using P = LinearParallelBondParams;
    return std::tuple{
        field("bond_radius_multiplier", &P::bond_radius_multiplier, Bound::positive, "-"),
        field("bond_normal_stiffness", &P::bond_normal_stiffness, Bound::non_negative, "Pa/m", Role::normal_stiffness,
              Part::bond),
        field("bond_shear_stiffness", &P::bond_shear_stiffness, Bound::non_negative, "Pa/m", Role::shear_stiffness,
              Part::bond),
        field("bond_effective_modulus", &P::bond_effective_modulus, Bound::non_negative, "Pa", Role::effective_modulus,
              Part::bond),
        field("bond_stiffness_ratio", &P::bond_stiffness_ratio, Bound::positive, "-", Role::stiffness_ratio, Part::bond),
        field("bond_tensile_strength", &P::bond_tensile_strength, Bound::non_negative, "Pa", Role::strength, Part::bond),
        field("bond_cohesion", &P::bond_cohesion, Bound::non_negative, "Pa", Role::strength, Part::bond),
        field("bond_friction_angle", &P::bond_friction_angle, Bound::non_negative, "deg"),
        field("moment_contribution_factor", &P::moment_contribution_factor, Bound::unit_interval, "-"),
        field("bond_strength_scatter", &P::bond_strength_scatter, Bound::non_negative, "-"),
        field("linear_part_while_bonded", &P::linear_part_while_bonded, Bound::non_negative, "-")};
  }
  /// The whole flat table: linear part first, then the bond.
  static constexpr auto fields() { return std::tuple_cat(LinearParams::fields(), bond_fields()); }

  void validate(std::string_view context = "") const {
    LinearParams::validate(context);
    std::apply([&](const auto&... f) {
      (detail::check_bound(context, f.name, f.bound, static_cast<double>(this->*(f.member))), ...);
    }, bond_fields());
    const std::string c(context);
    require(bond_friction_angle < 90.0, c + "bond_friction_angle", "< 90 degrees", bond_friction_angle);
    // At ±2 std a coefficient of variation of 0.5 reaches a zero strength.
    require(bond_strength_scatter < 0.5, c + "bond_strength_scatter", "< 0.5", bond_strength_scatter);
    require(linear_part_while_bonded == 0 || linear_part_while_bonded == 1, c + "linear_part_while_bonded", "0 or 1",
            linear_part_while_bonded);
    // A bond without normal stiffness carries nothing and can never break: an input mistake.
    require(bond_effective_modulus > 0.0 || bond_normal_stiffness > 0.0, c + "bond_normal_stiffness",
            "> 0 (or set bond_effective_modulus > 0)", bond_normal_stiffness);
  }
};

struct LinearParallelBondState {
  LinearState linear;                       ///< the linear part; its `normal` is the frame of the last step
  BondSection section;                      ///< R̄, fixed at bonding (A, I, J follow from it)
  double bond_kn = 0.0;                     ///< k̄n [Pa/m]
  double bond_ks = 0.0;                     ///< k̄s [Pa/m]
  double bond_normal_force = 0.0;           ///< F̄n [N], compressive positive, tension allowed
  Vec3 bond_shear_force = Vec3::Zero();     ///< F̄s on piece 2 [N], in the contact plane
  double bond_twisting_moment = 0.0;        ///< M̄t [N·m], component along n of the moment on piece 2
  Vec3 bond_bending_moment = Vec3::Zero();  ///< M̄b on piece 2 [N·m], in the contact plane
  float tensile_factor = 1.0f;              ///< this bond's σ̄c / the group's (bond_strength_scatter)
  float cohesion_factor = 1.0f;             ///< this bond's c̄ / the group's
  BondStatus status = BondStatus::never_bonded;
  std::uint8_t padding[7] = {};  ///< explicit padding, zero: a saved state has the same bytes on every run
};
static_assert(sizeof(LinearParallelBondState) ==
                  sizeof(LinearState) + sizeof(BondSection) + 4 * sizeof(double) + 2 * sizeof(Vec3) + 16,
              "LinearParallelBondState has hidden padding");

/// A LinearParallelBondState read back as bytes (a checkpoint) holds valid flags and kinds.
inline bool checkpoint_valid(const LinearParallelBondState& s) {
  return checkpoint_valid(s.linear) && checkpoint_valid(s.status);
}

/// The linear parallel bond as a contact-law policy (concepts.hpp: ContactLaw).
struct LinearParallelBond {
  static constexpr std::string_view name = "linear_parallel_bond";
  using Params = LinearParallelBondParams;
  using State = LinearParallelBondState;
  static constexpr bool bonded = true;

  /// Installs a bond at the current configuration (PFC `bond` method): the bond starts at zero
  /// force, status bonded. With BondInstall::stress_free the linear part also starts at zero
  /// force at the installed overlap (incremental normal update from here on), so the whole
  /// contact is stress free; with bond_only it carries k_n·δ of the overlap it has.
  /// With bond_strength_scatter > 0 the bond's strengths are drawn from the installation key.
  static void initialize(const Params& p, const ContactGeometry& g, State& s,
                         BondInstallation install = BondInstall::bond_only) {
    initialize_unbonded(p, g, s);
    s.status = BondStatus::bonded;
    if (p.bond_strength_scatter > 0.0) {
      s.tensile_factor = static_cast<float>(1.0 + p.bond_strength_scatter * truncated_normal(install.key, 1));
      s.cohesion_factor = static_cast<float>(1.0 + p.bond_strength_scatter * truncated_normal(install.key, 2));
    }
    if (install.how == BondInstall::stress_free) {
      s.linear.incremental = true;
      s.linear.active = LinearPart::engaged(p, g);  // engaged at zero force: no onset this step
    }
    if (!p.linear_part_while_bonded) s.linear.active = false;  // it starts (as an onset) at the break
  }

  /// A contact of this law that was never bonded (PFC pb_state 0): only the linear part acts.
  static void initialize_unbonded(const Params& p, const ContactGeometry& g, State& s) {
    LinearPart::initialize(p, g, s.linear);
    s.section = BondSection::of(p.bond_radius_multiplier, g);
    if (p.bond_effective_modulus > 0.0) {
      s.bond_kn = p.bond_effective_modulus / g.stiffness_length();
      s.bond_ks = s.bond_kn / p.bond_stiffness_ratio;
    } else {
      s.bond_kn = p.bond_normal_stiffness;
      s.bond_ks = p.bond_shear_stiffness;
    }
    clear_bond(s);
    s.tensile_factor = s.cohesion_factor = 1.0f;
    s.status = BondStatus::never_bonded;
  }

  static bool is_bonded(const State& s) { return s.status == BondStatus::bonded; }
  /// R̄ [m] of the bond's cross section.
  static double bond_radius(const State& s) { return s.section.radius; }
  /// g_r [m] of the linear part: it engages at gap ≤ g_r.
  static double reference_gap(const Params& p) { return p.reference_gap; }

  /// Stress-free start of a contact found at the first step: its linear part at zero force at
  /// the current overlap (a bond, if any, is zero-force already).
  static void start_at_rest(const Params& p, const ContactGeometry& g, State& s) {
    LinearPart::start_at_rest(p, g, s.linear);
  }

  /// The step's force; on the step the bond breaks `broken` is filled (pending true) for the
  /// engine's crack log, otherwise it is left as it was. The record is not part of the state:
  /// it lives one step, so the state does not carry it (40 B per contact).
  static ContactForce force(const Params& p, const ContactGeometry& g, State& s, double dt, EnergyTally& tally,
                            BondBreak& broken) {
    ContactForce out;
    // One frame rotation (s.linear.normal → g.normal, with the twist) for the linear part's
    // shear and the bond's shear and bending: the bond goes first, as LinearPart::force moves
    // s.linear.normal on.
    const FrameRotation frame(s.linear.normal, g.normal, g.twist_angle);
    if (s.status == BondStatus::bonded) {
      out = bond_force(p, g, s, tally, frame, broken);
      if (!p.linear_part_while_bonded) {
        if (s.status == BondStatus::bonded) {
          s.linear.normal = g.normal;  // the frame the next step rotates from
          return out;
        }
        // Broken this step: the linear part starts here at zero force, as a contact of a
        // stress-free start, so no energy appears with it (the bond's goes to `broken`).
        LinearPart::start_at_rest(p, g, s.linear);
      }
    }
    // A bond keeps the contact alive when the linear part lets go, so the engine's release
    // does not run: book the linear part's last half step here (as the engine would).
    if (s.linear.active && !LinearPart::engaged(p, g)) LinearPart::release(s.linear, g, tally);
    const ContactForce lin = LinearPart::force(p, g, s.linear, dt, tally, frame);
    out.force += lin.force;
    out.moment += lin.moment;
    return out;
  }
  /// The step's force without its break record (a caller that keeps no crack log).
  static ContactForce force(const Params& p, const ContactGeometry& g, State& s, double dt, EnergyTally& tally) {
    BondBreak ignored;
    return force(p, g, s, dt, tally, ignored);
  }

  /// PFC never deletes a bonded contact; after the break it lives while the linear part touches.
  static bool keeps_contact(const Params& p, const ContactGeometry& g, const State& s) {
    return s.status == BondStatus::bonded || LinearPart::engaged(p, g);
  }

  /// The engine ends the contact (keeps_contact was false: no bond, linear part apart): the
  /// linear part's last half step, as linear.hpp books it.
  static void release(const Params&, const ContactGeometry& g, const State& s, EnergyTally& tally) {
    LinearPart::release(s.linear, g, tally);
  }

  /// Linear strain energy + bond strain energy (docs/model.md §1.5, §2.7) [J].
  static double strain_energy(const Params&, const State& s) {
    return LinearPart::strain_energy(s.linear) + bond_strain_energy(s);
  }

  /// Spring force and moment on piece 2 held by the state (linear part + bond), dashpots excluded.
  static ContactForce elastic_force(const Params&, const State& s) {
    ContactForce out{LinearPart::elastic_force(s.linear), Vec3::Zero()};
    if (s.status == BondStatus::bonded) {
      out.force += s.bond_normal_force * s.linear.normal + s.bond_shear_force;
      out.moment = s.bond_twisting_moment * s.linear.normal + s.bond_bending_moment;
    }
    return out;
  }

  /// The bond part alone (PFC energy-pbstrain) [J].
  static double bond_strain_energy(const Params&, const State& s) { return bond_strain_energy(s); }
  static double bond_strain_energy(const State& s) {
    if (s.status != BondStatus::bonded) return 0.0;
    return bond_energy(s, s.bond_normal_force, s.bond_shear_force, s.bond_twisting_moment, s.bond_bending_moment);
  }

  /// Linear part (with the dashpot correction; not while bonded with linear_part_while_bonded 0)
  /// plus, while bonded, k̄A and k̄I, k̄J (§2.2, §4.5).
  static ContactStiffness stiffness(const Params& p, const State& s) {
    const double kn = linear_detail::effective_stiffness(s.linear.kn, p.normal_damping_ratio);
    const double ks = linear_detail::effective_stiffness(s.linear.ks, p.shear_damping_ratio);
    if (s.status != BondStatus::bonded) return {std::max(kn, ks), ks, 0.0};
    const double bn = s.bond_kn * s.section.area(), bs = s.bond_ks * s.section.area();
    const double rotational = s.bond_ks * s.section.polar() + s.bond_kn * s.section.inertia();
    if (!p.linear_part_while_bonded) return {std::max(bn, bs), bs, rotational};
    return {std::max(kn + bn, ks + bs), ks + bs, rotational};
  }

  /// σ̄, τ̄, σ_avg, τ̄c of the current bond (PFC pb_sigma, pb_tau, pb_shear); zero when unbonded.
  static BondStresses stresses(const Params& p, const State& s) {
    if (s.status != BondStatus::bonded) return {};
    return bond_stresses(s.section.properties(), strength(p, s), p.moment_contribution_factor, s.bond_normal_force,
                         s.bond_shear_force, s.bond_twisting_moment, s.bond_bending_moment);
  }

 private:
  /// This bond's strengths (the group's, times its draw).
  static BondStrength strength(const Params& p, const State& s) {
    return BondStrength::of(p.bond_tensile_strength * s.tensile_factor, p.bond_cohesion * s.cohesion_factor,
                            p.bond_friction_angle);
  }

  static double bond_energy(const State& s, double fn, const Vec3& fs, double mt, const Vec3& mb) {
    using bond_detail::spring_energy;
    const SectionProperties b = s.section.properties();
    return spring_energy(fn * fn, s.bond_kn * b.area) + spring_energy(fs.squaredNorm(), s.bond_ks * b.area) +
           spring_energy(mt * mt, s.bond_ks * b.polar) + spring_energy(mb.squaredNorm(), s.bond_kn * b.inertia);
  }

  static void clear_bond(State& s) {
    s.bond_normal_force = 0.0;
    s.bond_shear_force.setZero();
    s.bond_twisting_moment = 0.0;
    s.bond_bending_moment.setZero();
  }

  static ContactForce bond_force(const Params& p, const ContactGeometry& g, State& s, EnergyTally& tally,
                                 const FrameRotation& frame, BondBreak& broken) {
    const Vec3& n = g.normal;
    const SectionProperties b = s.section.properties();
    // History in the current frame: magnitudes kept exactly, so a rigid motion loads nothing.
    const double fn_old = s.bond_normal_force;
    const double mt_old = s.bond_twisting_moment;
    const Vec3 fs_old = frame.apply(s.bond_shear_force);
    const Vec3 mb_old = frame.apply(s.bond_bending_moment);

    const Vec3& dd = g.displacement_increment;
    const Vec3& dth = g.rotation_increment;
    const double dd_n = dd.dot(n), dth_t = dth.dot(n);
    const Vec3 dd_s = dd - dd_n * n, dth_b = dth - dth_t * n;

    const double fn = fn_old - s.bond_kn * b.area * dd_n;
    const Vec3 fs = fs_old - s.bond_ks * b.area * dd_s;
    const double mt = mt_old - s.bond_ks * b.polar * dth_t;
    const Vec3 mb = mb_old - s.bond_kn * b.inertia * dth_b;

    const BondStrength st = strength(p, s);
    const BreakMode mode = bond_limit_passed(b, st, p.moment_contribution_factor, fn, fs, mt, mb);
    if (mode == BreakMode::none) {
      s.bond_normal_force = fn;
      s.bond_shear_force = fs;
      s.bond_twisting_moment = mt;
      s.bond_bending_moment = mb;
      return {fn * n + fs, mt * n + mb};
    }

    // Break on this step: the bond returns nothing, so the work done on it this step is the
    // trapezoid of its old force and zero. The stresses (with their roots) for the record.
    const BondStresses str = bond_stresses(b, st, p.moment_contribution_factor, fn, fs, mt, mb);
    const double exceeded = mode == BreakMode::tension ? st.tensile : str.shear_strength;
    const double energy_old = bond_energy(s, fn_old, fs_old, mt_old, mb_old);
    const double work = -0.5 * (fn_old * n + fs_old).dot(dd) - 0.5 * (mt_old * n + mb_old).dot(dth);
    tally.broken += energy_old + work;
    broken = {.pending = true, .mode = mode, .sigma = str.sigma, .tau = str.tau, .strength = exceeded,
              .energy = bond_energy(s, fn, fs, mt, mb)};
    s.status = mode == BreakMode::tension ? BondStatus::broken_tension : BondStatus::broken_shear;
    clear_bond(s);
    return {};
  }
};

}  // namespace sfrcdem::contact
