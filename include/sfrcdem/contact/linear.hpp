#pragma once
// Linear contact law (PFC `linear`; Cundall & Strack 1979) — the prototype the other laws copy.
//
// Springs (docs/model.md §1.2–1.3). Stiffness either given (kn, ks [N/m]) or by the deformability
// method: kn = A·E*/L, ks = kn/κ*, A = π·r̄², r̄ = min(R1, R2), L = R1 + R2 (ball–ball) or
// r̄ = R1, L = R1 (ball–wall). With overlap δ = g_r − g_c:
//   Fn = kn·δ (absolute mode) or Fn ← Fn − corr·kn·Δd_n (incremental mode); Fn ← max(0, Fn)
//   Fs ← rot(Fs) − corr·ks·Δd_s;  |Fs| > μ·Fn  ⇒  Fs ← Fs·μ·Fn/|Fs|  (slip)
// where rot() carries Fs into the current contact plane (contact_frame.hpp) and corr is the
// fraction of the step spent in contact on the step the contact becomes active.
// Dashpots: c = 2β·√(m_c·k); Fd_n = −c_n·Δd_n/dt, Fd_s = −c_s·Δd_s/dt; dashpot mode 1/3 keeps
// the total normal force non-tensile, mode 2/3 drops the shear dashpot while sliding.
// Force on piece 2: (Fn + Fd_n)·n + Fs + Fd_s; no contact moment.
// Energies (§1.5): strain ½Fn²/kn + ½|Fs|²/ks (state); slip −Fs_avg·(Δd_s + ΔFs/ks) while
// sliding; dashpot −½(Fd_old + Fd_new)·Δd. Both accumulated. The trapezoidal dashpot average
// is what the velocity-Verlet work identity needs for the ledger to close (docs/energy.md).
// Time step (Itasca): a dashpot stiffens the contact to k/(√(1+β²) − β)².
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>
#include <tuple>

#include "sfrcdem/contact/contact_frame.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/detail/raw_bytes.hpp"

namespace sfrcdem::contact {

/// The elastic–frictional–viscous part shared by the linear law and the bonded laws that
/// carry a linear part in parallel (linear parallel bond).
struct LinearParams {
  double normal_stiffness = 0.0;     ///< kn [N/m] (used when effective_modulus is 0)
  double shear_stiffness = 0.0;      ///< ks [N/m] (used when effective_modulus is 0)
  double effective_modulus = 0.0;    ///< E* [Pa]; > 0 selects the deformability method
  double stiffness_ratio = 1.0;      ///< κ* = kn/ks [-], with the deformability method
  double friction = 0.0;             ///< μ [-], Coulomb coefficient
  double normal_damping_ratio = 0.0; ///< β_n [-], of critical (PFC dp_nratio)
  double shear_damping_ratio = 0.0;  ///< β_s [-], of critical (PFC dp_sratio)
  int dashpot_mode = 0;              ///< PFC dp_mode: 0 full, 1 no tensile normal, 2 no shear while sliding, 3 both
  double reference_gap = 0.0;        ///< g_r [m] (PFC rgap)
  int normal_update_mode = 0;        ///< PFC lin_mode: 0 absolute, 1 incremental

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using detail::Role;
    using P = LinearParams;
    return std::tuple{field("normal_stiffness", &P::normal_stiffness, Bound::non_negative, "N/m", Role::normal_stiffness),
                      field("shear_stiffness", &P::shear_stiffness, Bound::non_negative, "N/m", Role::shear_stiffness),
                      field("effective_modulus", &P::effective_modulus, Bound::non_negative, "Pa", Role::effective_modulus),
                      field("stiffness_ratio", &P::stiffness_ratio, Bound::positive, "-", Role::stiffness_ratio),
                      field("friction", &P::friction, Bound::non_negative, "-"),
                      field("normal_damping_ratio", &P::normal_damping_ratio, Bound::non_negative, "-"),
                      field("shear_damping_ratio", &P::shear_damping_ratio, Bound::non_negative, "-"),
                      field("dashpot_mode", &P::dashpot_mode, Bound::non_negative, "-"),
                      field("reference_gap", &P::reference_gap, Bound::any, "m"),
                      field("normal_update_mode", &P::normal_update_mode, Bound::non_negative, "-")};
  }

  void validate(std::string_view context = "") const {
    detail::check_fields(*this, context);
    const std::string c(context);
    require(normal_damping_ratio < 1, c + "normal_damping_ratio", "< 1 (underdamped)", normal_damping_ratio);
    require(shear_damping_ratio < 1, c + "shear_damping_ratio", "< 1 (underdamped)", shear_damping_ratio);
    require(dashpot_mode == 0 || dashpot_mode == 1 || dashpot_mode == 2 || dashpot_mode == 3,
            c + "dashpot_mode", "0, 1, 2 or 3", dashpot_mode);
    require(normal_update_mode == 0 || normal_update_mode == 1, c + "normal_update_mode", "0 or 1",
            normal_update_mode);
  }
};

struct LinearState {
  Vec3 normal = Vec3::UnitZ();          ///< n of the previous step, to rotate history
  Vec3 shear_force = Vec3::Zero();      ///< Fs on piece 2 [N]
  Vec3 dashpot_force = Vec3::Zero();    ///< last dashpot force on piece 2 [N] (energy average)
  double normal_force = 0.0;            ///< Fn [N], compressive positive
  double kn = 0.0, ks = 0.0;            ///< contact stiffnesses [N/m]
  double cn = 0.0, cs = 0.0;            ///< dashpot coefficients [N·s/m]
  bool active = false;                  ///< the springs were engaged on the last step
  bool slipping = false;
  /// Normal force updated incrementally whatever the group's normal_update_mode: set when a
  /// bond is installed stress free (BondInstall::stress_free), so the installed overlap is the
  /// zero-force reference; kept for the life of the contact.
  bool incremental = false;
  std::uint8_t padding[5] = {};  ///< explicit padding, zero: a saved state has the same bytes on every run
};
static_assert(sizeof(LinearState) == 3 * sizeof(Vec3) + 5 * sizeof(double) + 8, "LinearState has hidden padding");

/// A LinearState read back as bytes (a checkpoint, io/binary.hpp) holds valid flags.
inline bool checkpoint_valid(const LinearState& s) {
  return sfrcdem::detail::bool_bytes_ok(s.active) && sfrcdem::detail::bool_bytes_ok(s.slipping) &&
         sfrcdem::detail::bool_bytes_ok(s.incremental);
}

namespace linear_detail {
inline double effective_stiffness(double k, double beta) {
  const double d = std::sqrt(1.0 + beta * beta) - beta;
  return k / (d * d);
}
}  // namespace linear_detail

/// The linear part, as a set of functions other laws call.
struct LinearPart {
  static void initialize(const LinearParams& p, const ContactGeometry& g, LinearState& s) {
    if (p.effective_modulus > 0) {
      const double rbar = g.min_radius();
      s.kn = std::numbers::pi * rbar * rbar * p.effective_modulus / g.stiffness_length();
      s.ks = s.kn / p.stiffness_ratio;
    } else {
      s.kn = p.normal_stiffness;
      s.ks = p.shear_stiffness;
    }
    s.cn = 2.0 * p.normal_damping_ratio * std::sqrt(g.effective_mass * s.kn);
    s.cs = 2.0 * p.shear_damping_ratio * std::sqrt(g.effective_mass * s.ks);
    s.normal = g.normal;
    s.shear_force.setZero();
    s.dashpot_force.setZero();
    s.normal_force = 0.0;
    s.active = false;
    s.slipping = false;
    s.incremental = false;
  }

  /// A contact found at the start of a stress-free run (BondInstall::stress_free): zero force at
  /// its current overlap, incremental from there, so the packing's overlap is not a load.
  static void start_at_rest(const LinearParams& p, const ContactGeometry& g, LinearState& s) {
    s.incremental = true;
    s.normal_force = 0.0;
    s.shear_force.setZero();
    s.active = engaged(p, g);
  }

  /// Springs engaged iff the notional surfaces touch (g_s = g_c − g_r ≤ 0).
  static bool engaged(const LinearParams& p, const ContactGeometry& g) { return g.gap - p.reference_gap <= 0.0; }

  static ContactForce force(const LinearParams& p, const ContactGeometry& g, LinearState& s, double dt,
                            EnergyTally& tally) {
    return force(p, g, s, dt, tally, FrameRotation(s.normal, g.normal, g.twist_angle));
  }
  /// The same with the contact's frame rotation of this step already built (a bonded law shares
  /// it between its linear part and its bond): `frame` must take s.normal to g.normal.
  static ContactForce force(const LinearParams& p, const ContactGeometry& g, LinearState& s, double dt,
                            EnergyTally& tally, const FrameRotation& frame) {
    const Vec3& n = g.normal;
    const Vec3 shear_old = frame.apply(s.shear_force);
    s.normal = n;
    const double overlap = p.reference_gap - g.gap;
    if (overlap < 0.0) {  // notional surfaces apart: the linear part carries nothing
      s.shear_force.setZero();
      s.dashpot_force.setZero();
      s.normal_force = 0.0;
      s.active = s.slipping = false;
      return {};
    }
    const Vec3& dd = g.displacement_increment;
    const double dd_n = dd.dot(n);
    const Vec3 dd_s = dd - dd_n * n;
    double corr = 1.0;
    if (!s.active && dd_n != 0.0) {
      corr = -overlap / dd_n;
      if (corr < 0.0 || corr > 1.0) corr = 1.0;
    }
    const double fn_old = s.normal_force;
    double fn = p.normal_update_mode == 0 && !s.incremental ? s.kn * overlap : fn_old - corr * s.kn * dd_n;
    fn = std::max(0.0, fn);

    Vec3 shear = shear_old - corr * s.ks * dd_s;
    const double limit = p.friction * fn;
    // Compared squared so the decision does not wait on a square root (both sides ≥ 0).
    s.slipping = shear.squaredNorm() > limit * limit;
    double tally_slip_of_step = 0.0;
    if (s.slipping) {
      shear *= limit / shear.norm();  // |Fs| > limit ≥ 0
      const Vec3 slip = corr * dd_s + (s.ks > 0 ? (shear - shear_old) / s.ks : Vec3::Zero().eval());
      tally_slip_of_step = -std::min(0.0, (0.5 * (shear + shear_old)).dot(slip));
      tally.slip += tally_slip_of_step;
    }

    double fd_n = -s.cn * dd_n / dt;
    // Most groups have no shear dashpot: skip its three divisions (a zero either way).
    Vec3 fd_s = s.cs != 0.0 ? (-s.cs * dd_s / dt).eval() : Vec3::Zero().eval();
    const int mode = p.dashpot_mode;
    if ((mode == 1 || mode == 3) && fd_n + fn < 0.0) fd_n = -fn;
    if ((mode == 2 || mode == 3) && s.slipping) fd_s.setZero();
    const Vec3 dashpot = fd_n * n + fd_s;
    tally.dashpot += -0.5 * (dashpot + s.dashpot_force).dot(dd);

    const bool starting = !s.active;
    s.normal_force = fn;
    s.shear_force = shear;
    s.dashpot_force = dashpot;
    s.active = true;
    if (starting) {
      // The springs took −½·F·Δd from the particles this step (their force was 0 before);
      // what of it is neither stored nor slipped is the onset mismatch.
      const double slipped = s.slipping ? tally_slip_of_step : 0.0;
      tally.transition += -0.5 * (fn * n + shear).dot(dd) - strain_energy(s) - slipped;
    }
    return {(fn + fd_n) * n + shear + fd_s, Vec3::Zero()};
  }

  /// Books the last half step of a contact that ends this step: its dashpot force of the
  /// previous step acts, in the integrator's trapezoidal work, over half of this step's
  /// displacement, and that work is dissipated like any other dashpot work.
  /// The springs' stored energy leaves the state; ½·F_spring·Δd of it goes to the particles,
  /// the rest is the release mismatch.
  static void release(const LinearState& s, const ContactGeometry& g, EnergyTally& tally) {
    if (!s.active) return;
    const Vec3& dd = g.displacement_increment;
    tally.dashpot += -0.5 * s.dashpot_force.dot(dd);
    tally.transition += strain_energy(s) - 0.5 * (s.normal_force * s.normal + s.shear_force).dot(dd);
  }

  static double strain_energy(const LinearState& s) {
    if (!s.active) return 0.0;
    double e = 0.0;
    if (s.kn > 0) e += 0.5 * s.normal_force * s.normal_force / s.kn;
    if (s.ks > 0) e += 0.5 * s.shear_force.squaredNorm() / s.ks;
    return e;
  }

  /// The spring force on piece 2 that the state holds (dashpot excluded), in the last step's frame.
  static Vec3 elastic_force(const LinearState& s) {
    return s.active ? (s.normal_force * s.normal + s.shear_force).eval() : Vec3::Zero().eval();
  }

  static ContactStiffness stiffness(const LinearParams& p, const LinearState& s) {
    const double kn = linear_detail::effective_stiffness(s.kn, p.normal_damping_ratio);
    const double ks = linear_detail::effective_stiffness(s.ks, p.shear_damping_ratio);
    return {std::max(kn, ks), ks, 0.0};
  }
};

/// The linear law as a contact-law policy (concepts.hpp: ContactLaw).
struct Linear {
  static constexpr std::string_view name = "linear";
  using Params = LinearParams;
  using State = LinearState;
  static constexpr bool bonded = false;

  static void initialize(const Params& p, const ContactGeometry& g, State& s) { LinearPart::initialize(p, g, s); }
  static ContactForce force(const Params& p, const ContactGeometry& g, State& s, double dt, EnergyTally& t) {
    return LinearPart::force(p, g, s, dt, t);
  }
  /// An unbonded contact lives while the notional surfaces touch.
  static bool keeps_contact(const Params& p, const ContactGeometry& g, const State&) {
    return LinearPart::engaged(p, g);
  }
  static void release(const Params&, const ContactGeometry& g, const State& s, EnergyTally& t) {
    LinearPart::release(s, g, t);
  }
  static double strain_energy(const Params&, const State& s) { return LinearPart::strain_energy(s); }
  static void start_at_rest(const Params& p, const ContactGeometry& g, State& s) { LinearPart::start_at_rest(p, g, s); }
  /// Spring force and moment on piece 2 held by the state, dashpots excluded (stress, force field).
  static ContactForce elastic_force(const Params&, const State& s) { return {LinearPart::elastic_force(s), Vec3::Zero()}; }
  static ContactStiffness stiffness(const Params& p, const State& s) { return LinearPart::stiffness(p, s); }
  /// g_r [m]: the contact engages at gap ≤ g_r.
  static double reference_gap(const Params& p) { return p.reference_gap; }
};

}  // namespace sfrcdem::contact
