// Soft bond against docs/model.md §3.6: r = 1 mm, λ = 1, kn = 1.5e13 Pa/m, ks = 7.5e12 Pa/m,
// σc = 5 MPa, c = 10 MPa, φ = 30°, ξ = 3, γ = 0.2, μ = 0.4. The softening envelope and the
// secant unloading are the reconstruction of §3.3; these tests pin that reconstruction down.
#include <doctest/doctest.h>

#include "support/approx.hpp"
#include "support/transition_bound.hpp"

#include <cmath>
#include <numbers>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/linear_parallel_bond.hpp"
#include "sfrcdem/contact/soft_bond.hpp"

using namespace sfrcdem;
using contact::BondStatus;
using contact::BreakMode;
using contact::SoftBond;

namespace {

constexpr double kR = 1e-3;
constexpr double kGap0 = 1e-9;  // just apart: the unbonded springs would carry nothing
constexpr double kDt = 1e-6;
constexpr double kA = std::numbers::pi * kR * kR;
constexpr double kI = 0.25 * kA * kR * kR;
constexpr double kJ = 2.0 * kI;
constexpr double kKn = 1.5e13, kKs = 7.5e12;
constexpr double kSigmaC = 5e6;
constexpr double kUt = kSigmaC / kKn;  // 3.333e-7 m

struct Ball {
  Vec3 x = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Vec3 w = Vec3::Zero();
  double r = kR;
  double m = 1e-5;
};

Mat3 step_rotation(const Vec3& w, double dt) {
  const double angle = w.norm() * dt;
  return angle > 0.0 ? Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix() : Mat3::Identity();
}

/// Contact geometry (docs/model.md §0) of two balls that just moved with (v, w) to their positions;
/// the increment is the relative displacement of the material points meeting at x_c, from each
/// ball's finite motion (as in test_linear_parallel_bond.cpp).
contact::ContactGeometry geometry(const Ball& a, const Ball& b, double dt) {
  contact::ContactGeometry g;
  const Vec3 d = b.x - a.x;
  g.normal = d.normalized();
  g.gap = d.norm() - a.r - b.r;
  g.point = a.x + (a.r + 0.5 * g.gap) * g.normal;
  const auto travel = [&](const Ball& ball) -> Vec3 {  // a Vec3, not a dangling Eigen expression
    return g.point - (ball.x - dt * ball.v) - step_rotation(ball.w, dt).transpose() * (g.point - ball.x);
  };
  g.displacement_increment = travel(b) - travel(a);
  g.rotation_increment = (b.w - a.w) * dt;
  g.twist_angle = 0.5 * dt * (a.w + b.w).dot(g.normal);
  g.radius1 = a.r;
  g.radius2 = b.r;
  g.effective_mass = a.m * b.m / (a.m + b.m);
  return g;
}

void move(Ball& b, const Vec3& to, const Vec3& spin, double dt) {
  b.v = (to - b.x) / dt;
  b.x = to;
  b.w = spin;
}

contact::SoftBondParams reference_params() {
  contact::SoftBondParams p;
  p.normal_stiffness = kKn;
  p.shear_stiffness = kKs;
  p.friction = 0.4;
  p.bond_tensile_strength = kSigmaC;
  p.bond_cohesion = 10e6;
  p.bond_friction_angle = 30.0;
  p.moment_contribution_factor = 1.0;
  p.softening_factor = 3.0;
  p.softening_tensile_strength_factor = 0.2;
  return p;
}

/// σ_env(u)·A, the envelope force of docs/model.md §3.6 test 2 [N].
double envelope_force(double u) {
  const double xi = 3.0;
  return u <= kUt ? kKn * kA * u : kA * (kSigmaC - kKn / xi * (u - kUt));
}

/// Two balls on the x axis, ball 1 at the origin, bonded at the start.
template <class Law>
struct Pair {
  typename Law::Params p;
  typename Law::State s;
  Ball a, b;
  contact::EnergyTally tally;
  contact::ContactForce f;
  contact::ContactGeometry g;
  contact::BondBreak broken;  ///< the force's break record: set on the break step, kept until reset
  double work = 0.0;  ///< done on the contact by the two balls (trapezoidal) [J]
  int steps = 0;
  /// Onsets and releases of the unbonded springs: they bound tally.transition. (A bonded step
  /// books none; its removal hands the springs over as `broken`, so it is not counted.)
  sfrcdem::testing::OnsetReleaseCount onsets;

  explicit Pair(const typename Law::Params& params, double gap = kGap0, bool bond = true) : p(params) {
    p.validate("test.");
    b.x = Vec3(2 * kR + gap, 0, 0);
    g = geometry(a, b, kDt);
    if (bond) Law::initialize(p, g, s);
    else Law::initialize_unbonded(p, g, s);
  }
  const contact::ContactForce& step(const Vec3& x2, const Vec3& w1 = Vec3::Zero(), const Vec3& w2 = Vec3::Zero(),
                                    const Vec3& x1 = Vec3::Zero()) {
    move(a, x1, w1, kDt);
    move(b, x2, w2, kDt);
    g = geometry(a, b, kDt);
    const bool was_bonded = Law::is_bonded(s), was_active = s.linear.active;
    const contact::ContactForce next = Law::force(p, g, s, kDt, tally, broken);
    if (!was_bonded) onsets.record(was_active, s.linear, g.displacement_increment, p.friction);
    work += -0.5 * (f.force + next.force).dot(g.displacement_increment) -
            0.5 * (f.moment + next.moment).dot(g.rotation_increment);
    f = next;
    ++steps;
    return f;
  }
  /// Ball 2 at elongation u from the bonding position, on the x axis.
  const contact::ContactForce& stretch_to(double u, double gap = kGap0) { return step(Vec3(2 * kR + gap + u, 0, 0)); }
  double energy() const { return Law::strain_energy(p, s); }
  bool bonded() const { return Law::is_bonded(s); }
  Vec3 orbit(double angle) const {
    const double d = b.x.norm();
    return Vec3(d * std::cos(angle), d * std::sin(angle), 0.0);
  }
  /// Work = stored + dissipated, the per-contact energy balance.
  double residual() const { return work - energy() - tally.total(); }
};

}  // namespace

static_assert(ContactLaw<SoftBond>);

TEST_CASE("soft bond: stiffness and section from the deformability method") {
  auto p = reference_params();
  p.normal_stiffness = p.shear_stiffness = 0.0;
  p.effective_modulus = 20e9;
  p.stiffness_ratio = 1.5;
  p.bond_radius_multiplier = 2.0;  // the study's fibre–matrix interface
  Pair<SoftBond> pair(p);
  CHECK(pair.s.kn == sfrcdem::testing::approx(20e9 / (2 * kR)));
  CHECK(pair.s.ks == sfrcdem::testing::approx(20e9 / (2 * kR) / 1.5));
  CHECK(pair.s.section.radius == sfrcdem::testing::approx(2 * kR));
  const double area = std::numbers::pi * 4 * kR * kR;
  CHECK(pair.s.linear.kn == sfrcdem::testing::approx(pair.s.kn * area));
  const auto k = SoftBond::stiffness(pair.p, pair.s);
  CHECK(k.translational == sfrcdem::testing::approx(pair.s.kn * area));
  CHECK(k.shear == sfrcdem::testing::approx(pair.s.ks * area));
  CHECK(k.rotational == sfrcdem::testing::approx(pair.s.ks * pair.s.section.polar() + pair.s.kn * pair.s.section.inertia()));
  CHECK(SoftBond::onset_elongation(pair.p, pair.s) == sfrcdem::testing::approx(5e6 / pair.s.kn));
}

TEST_CASE("soft bond: with xi = 0 it is the parallel bond, step by step (docs/model.md §3.6.1)") {
  auto sp = reference_params();
  sp.softening_factor = 0.0;
  contact::LinearParallelBondParams pp;
  pp.bond_normal_stiffness = kKn;
  pp.bond_shear_stiffness = kKs;
  pp.bond_tensile_strength = kSigmaC;
  pp.bond_cohesion = 10e6;
  pp.bond_friction_angle = 30.0;
  SUBCASE("monotonic tension") {
    Pair<SoftBond> soft(sp);
    Pair<contact::LinearParallelBond> brittle(pp);
    double force_before = 0.0, u = 0.0;
    while (brittle.bonded() && brittle.steps < 10000) {
      force_before = -soft.f.force.x();
      u += 1e-10;
      soft.stretch_to(u);
      brittle.stretch_to(u);
      REQUIRE(soft.bonded() == brittle.bonded());
      REQUIRE((soft.f.force - brittle.f.force).norm() <= 1e-12 * (1.0 + brittle.f.force.norm()));
      REQUIRE(soft.energy() == sfrcdem::testing::approx(brittle.energy()).epsilon(1e-12));
    }
    REQUIRE_FALSE(soft.bonded());
    CHECK(force_before == sfrcdem::testing::approx(15.708).epsilon(5e-3));
    CHECK(u == sfrcdem::testing::approx(3.3333e-7).epsilon(5e-3));
    CHECK(soft.broken.mode == BreakMode::tension);
    CHECK(soft.s.status == BondStatus::broken_tension);
    CHECK(soft.broken.energy == sfrcdem::testing::approx(brittle.broken.energy).epsilon(1e-12));
    CHECK(soft.tally.broken == sfrcdem::testing::approx(brittle.tally.broken).epsilon(1e-12));
    CHECK(soft.tally.softening == 0.0);
    CHECK(soft.f.force.norm() == 0.0);
  }
  SUBCASE("tension with bending and shear") {
    Pair<SoftBond> soft(sp);
    Pair<contact::LinearParallelBond> brittle(pp);
    const double w = 5e-8 / kDt;
    int k = 0;
    while (brittle.bonded() && k < 20000) {
      ++k;
      const Vec3 x2 = Vec3(2 * kR + kGap0 + 2e-11 * k, 3e-11 * k, 0);
      soft.step(x2, Vec3(0, 0, -0.5 * w), Vec3(0.1 * w, 0.2 * w, 0.5 * w));
      brittle.step(x2, Vec3(0, 0, -0.5 * w), Vec3(0.1 * w, 0.2 * w, 0.5 * w));
      REQUIRE(soft.bonded() == brittle.bonded());
      REQUIRE((soft.f.force - brittle.f.force).norm() <= 1e-12 * (1.0 + brittle.f.force.norm()));
      REQUIRE((soft.f.moment - brittle.f.moment).norm() <= 1e-12 * (1e-3 + brittle.f.moment.norm()));
    }
    REQUIRE_FALSE(soft.bonded());
    CHECK(soft.broken.mode == brittle.broken.mode);
    CHECK(soft.broken.sigma == sfrcdem::testing::approx(brittle.broken.sigma).epsilon(1e-12));
    CHECK(soft.broken.energy == sfrcdem::testing::approx(brittle.broken.energy).epsilon(1e-12));
  }
}

TEST_CASE("soft bond: monotonic tension follows the envelope to removal at u_crit (docs/model.md §3.6.2)") {
  Pair<SoftBond> pair(reference_params());
  const double du = 1e-10;
  double u = 0.0, force_before = 0.0, work_before = 0.0, energy_before = 0.0;
  bool softened = false;
  while (pair.bonded() && pair.steps < 20000) {
    force_before = -pair.f.force.x();
    work_before = pair.work;
    energy_before = pair.energy();
    u += du;
    pair.stretch_to(u);
    if (!pair.bonded()) break;
    REQUIRE(-pair.f.force.x() == sfrcdem::testing::approx(envelope_force(u)).epsilon(1e-2));  // point by point
    REQUIRE(std::abs(pair.residual()) <= 1e-9 * pair.work);
    if (u > kUt * 1.001) {
      softened = true;
      REQUIRE(pair.s.status == BondStatus::softening);
      REQUIRE(SoftBond::keeps_contact(pair.p, pair.g, pair.s));
    }
  }
  REQUIRE(softened);
  REQUIRE_FALSE(pair.bonded());
  const double u_crit = kUt * (1 + 3.0 * (1 - 0.2));
  CHECK(u_crit == sfrcdem::testing::approx(1.1333e-6).epsilon(1e-4));
  CHECK(SoftBond::critical_elongation(pair.p, pair.s) == sfrcdem::testing::approx(u_crit));
  MESSAGE("softening tension: removal at ", u, " m, F before ", force_before, " N, work ", pair.work,
          " J, broken ", pair.tally.broken, " J, softening ", pair.tally.softening, " J, residual ", pair.residual(), " J");
  CHECK(u == sfrcdem::testing::approx(u_crit).epsilon(5e-3));
  CHECK(force_before == sfrcdem::testing::approx(3.1416).epsilon(1e-2));  // γ·F_t
  CHECK(work_before == sfrcdem::testing::approx(1.0158e-5).epsilon(1e-2));
  CHECK(pair.work == sfrcdem::testing::approx(1.0158e-5).epsilon(1e-2));
  // The stored energy at removal (½γσc·u_crit·A) is released; the rest was softening.
  const double released = 0.5 * 0.2 * kSigmaC * u_crit * kA;
  CHECK(energy_before == sfrcdem::testing::approx(released).epsilon(1e-2));
  CHECK(pair.broken.energy == sfrcdem::testing::approx(released).epsilon(1e-2));
  CHECK(pair.tally.broken == sfrcdem::testing::approx(released).epsilon(1e-2));
  CHECK(pair.tally.softening == sfrcdem::testing::approx(1.0158e-5 - released).epsilon(1e-2));
  CHECK(std::abs(pair.residual()) <= 1e-9 * pair.work);
  CHECK(pair.tally.transition == 0.0);  // bonded to removal, then apart: no spring started or ended
  CHECK(pair.broken.mode == BreakMode::softening_exhausted);
  CHECK(contact::is_tensile(pair.broken.mode));
  CHECK(pair.broken.strength == sfrcdem::testing::approx(0.2 * kSigmaC));
  CHECK(pair.s.status == BondStatus::broken_softening);
  CHECK(pair.f.force.norm() == 0.0);
  CHECK_FALSE(SoftBond::keeps_contact(pair.p, pair.g, pair.s));
}

TEST_CASE("soft bond: unloading and reloading in softening follow the secant (docs/model.md §3.6.3)") {
  Pair<SoftBond> pair(reference_params());
  const double du = 1e-10;
  const double u_peak = 7e-7;
  const int n_peak = static_cast<int>(std::lround(u_peak / du));
  for (int k = 1; k <= n_peak; ++k) pair.stretch_to(k * du);
  const double f_peak = -pair.f.force.x();
  CHECK(f_peak == sfrcdem::testing::approx(envelope_force(u_peak)).epsilon(1e-2));
  CHECK(f_peak == sfrcdem::testing::approx(kA * (kSigmaC - kKn / 3.0 * (u_peak - kUt))).epsilon(1e-6));
  const double secant = f_peak / u_peak;  // [N/m]
  CHECK(pair.s.damage == sfrcdem::testing::approx(1.0 - secant / (kKn * kA)).epsilon(1e-9));
  const double softening_at_peak = pair.tally.softening;
  CHECK(softening_at_peak > 0.0);
  // Unload through zero into compression, which keeps the full stiffness.
  for (int k = n_peak - 1; k >= -1000; --k) {
    const double u = k * du;
    pair.stretch_to(u);
    const double expected = u > 0 ? secant * u : kKn * kA * u;
    REQUIRE(-pair.f.force.x() == sfrcdem::testing::approx(expected).epsilon(1e-2).scale(1e-6 * f_peak));
    REQUIRE(pair.tally.softening == sfrcdem::testing::approx(softening_at_peak).epsilon(1e-9));
  }
  CHECK(pair.f.force.x() == sfrcdem::testing::approx(kKn * kA * 1e-7).epsilon(1e-6));
  // Reload: back along the secant to the same envelope point, then on along the envelope.
  for (int k = -999; k <= n_peak; ++k) pair.stretch_to(k * du);
  CHECK(-pair.f.force.x() == sfrcdem::testing::approx(f_peak).epsilon(1e-6));
  CHECK(pair.tally.softening == sfrcdem::testing::approx(softening_at_peak).epsilon(1e-6));
  for (int k = n_peak + 1; k <= n_peak + 1000; ++k) pair.stretch_to(k * du);
  CHECK(-pair.f.force.x() == sfrcdem::testing::approx(envelope_force((n_peak + 1000) * du)).epsilon(1e-2));
  CHECK(pair.tally.softening > softening_at_peak);
  CHECK(std::abs(pair.residual()) <= 1e-9 * pair.work);
  CHECK(pair.tally.transition == 0.0);  // bonded throughout: the bond's springs never start or end
  CHECK(pair.bonded());
}

TEST_CASE("soft bond: bending drives the softening through the elongation beta R |theta_b| (docs/model.md §3.6.4)") {
  Pair<SoftBond> pair(reference_params());
  const double dtheta = 1e-7, w = dtheta / kDt;
  double theta = 0.0, onset = 0.0, moment_at_onset = 0.0;
  while (pair.bonded() && theta < 3e-3) {
    const double moment_before = pair.f.moment.norm();
    pair.step(pair.b.x, Vec3(0, 0, -0.5 * w), Vec3(0, 0, 0.5 * w));
    theta += dtheta;
    if (!pair.bonded()) break;
    if (onset == 0.0 && pair.s.status == BondStatus::softening) {
      onset = theta;
      moment_at_onset = moment_before;
    }
    // Moment along the envelope: M = σ_env(R̄θ)·I/R̄ (the secant of the peripheral spring).
    const double u = kR * theta;
    const double expected = (u <= kUt ? kKn * u : kSigmaC - kKn / 3.0 * (u - kUt)) * kI / kR;
    REQUIRE(pair.f.moment.norm() == sfrcdem::testing::approx(expected).epsilon(1e-2));
  }
  REQUIRE_FALSE(pair.bonded());
  MESSAGE("bending softening: onset ", onset, " rad (M ", moment_at_onset, " N m), removal ", theta, " rad");
  CHECK(onset == sfrcdem::testing::approx(3.3333e-4).epsilon(5e-3));
  CHECK(moment_at_onset == sfrcdem::testing::approx(3.927e-3).epsilon(5e-3));
  CHECK(theta == sfrcdem::testing::approx(1.1333e-3).epsilon(5e-3));
  CHECK(pair.broken.mode == BreakMode::softening_exhausted);
  CHECK(pair.tally.softening > 0.0);
  CHECK(std::abs(pair.residual()) <= 1e-9 * pair.work);
  CHECK(pair.tally.transition == 0.0);  // bonded to removal, apart after it
}

TEST_CASE("soft bond: shear failure at c A, no softening branch (docs/model.md §3.6.6)") {
  Pair<SoftBond> pair(reference_params());
  const double dphi = 5e-10 / pair.b.x.norm();
  double shear_before = 0.0;
  while (pair.bonded() && pair.steps < 10000) {
    shear_before = pair.f.force.norm();
    pair.step(pair.orbit((pair.steps + 1) * dphi));
  }
  REQUIRE_FALSE(pair.bonded());
  CHECK(shear_before == sfrcdem::testing::approx(31.416).epsilon(5e-3));
  CHECK(pair.broken.mode == BreakMode::shear);
  CHECK(pair.s.status == BondStatus::broken_shear);
  CHECK(pair.broken.strength == sfrcdem::testing::approx(10e6).epsilon(1e-3));
  CHECK(pair.tally.softening == 0.0);
  CHECK(pair.s.damage == 0.0);
  // Apart: the unbonded contact carries nothing and is given up.
  CHECK(pair.f.force.norm() == 0.0);
  CHECK_FALSE(SoftBond::keeps_contact(pair.p, pair.g, pair.s));
}

TEST_CASE("soft bond: after debonding the contact slides at mu N and dissipates mu N s (docs/model.md §3.6.5)") {
  Pair<SoftBond> pair(reference_params(), 0.0);
  const double normal_load = 10.0;  // N [N]
  const double closing = normal_load / (kKn * kA);
  for (int k = 1; k <= 500; ++k) pair.stretch_to(-closing * k / 500, 0.0);
  REQUIRE(pair.f.force.x() == sfrcdem::testing::approx(normal_load).epsilon(1e-9));
  const double tau_c = 10e6 + normal_load / kA * std::tan(std::numbers::pi / 6);
  CHECK(SoftBond::stresses(pair.p, pair.s).shear_strength == sfrcdem::testing::approx(tau_c).epsilon(1e-9));
  const double dphi = 5e-10 / pair.b.x.norm();
  int k = 0;
  while (pair.bonded() && k < 20000) pair.step(pair.orbit(++k * dphi));
  REQUIRE_FALSE(pair.bonded());
  CHECK(pair.broken.mode == BreakMode::shear);
  CHECK(pair.broken.strength == sfrcdem::testing::approx(tau_c).epsilon(1e-6));
  CHECK(pair.tally.softening == 0.0);
  CHECK(SoftBond::keeps_contact(pair.p, pair.g, pair.s));  // still pressed together
  // The shear force is cut to μN on the removal step; the cut part is released.
  const double mu_n = 0.4 * normal_load;
  const auto shear_of = [&](const Vec3& f) { return (f - f.dot(pair.g.normal) * pair.g.normal).norm(); };
  CHECK(shear_of(pair.f.force) == sfrcdem::testing::approx(mu_n).epsilon(1e-6));
  CHECK(pair.tally.broken > 0.0);
  const double slip_before = pair.tally.slip;
  const double s_total = 1e-5;
  const int n_slide = static_cast<int>(s_total / 5e-10);
  // (The orbit's chords open the contact by d(1 − cos Δφ) a step: N drifts by ~1e-5.)
  for (int j = 1; j <= n_slide; ++j) {
    pair.step(pair.orbit(++k * dphi));
    const double fn = pair.f.force.dot(pair.g.normal);
    REQUIRE(fn == sfrcdem::testing::approx(normal_load).epsilon(1e-4));
    REQUIRE(shear_of(pair.f.force) == sfrcdem::testing::approx(0.4 * fn).epsilon(1e-9));
    REQUIRE(pair.s.linear.slipping);
  }
  MESSAGE("pull-out: slip energy ", pair.tally.slip - slip_before, " J for mu N s = ", mu_n * s_total, " J");
  CHECK(pair.tally.slip - slip_before == sfrcdem::testing::approx(mu_n * s_total).epsilon(1e-3));
  CHECK(std::abs(pair.residual()) <= 1e-6 * pair.work);
  // Removed while pressed together: the springs are handed over engaged (booked as `broken`)
  // and stay engaged while sliding, so nothing starts or ends.
  CHECK(pair.onsets.events() == 0);
  CHECK(pair.tally.transition == 0.0);
  CHECK(SoftBond::strain_energy(pair.p, pair.s) ==
        sfrcdem::testing::approx(0.5 * normal_load * normal_load / (kKn * kA) + 0.5 * mu_n * mu_n / (kKs * kA)).epsilon(2e-5));
}

TEST_CASE("soft bond: optional moment resistance of the unbonded contact") {
  auto p = reference_params();
  const double normal_load = 10.0;
  const double closing = normal_load / (kKn * kA);
  const double w = 1e-7 / kDt;
  SUBCASE("off by default: no moment") {
    Pair<SoftBond> pair(p, 0.0, false);
    for (int k = 1; k <= 100; ++k) pair.stretch_to(-closing * k / 100, 0.0);
    for (int k = 1; k <= 100; ++k) pair.step(pair.b.x, Vec3(0, 0, -0.5 * w), Vec3(0, 0, 0.5 * w));
    CHECK(pair.f.moment.norm() == 0.0);
    CHECK(SoftBond::stiffness(pair.p, pair.s).rotational == 0.0);
  }
  SUBCASE("on: elastic, then capped at lambda_b Fn R / 4 and mu zeta_t Fn R") {
    p.unbonded_moment_resistance = 1;
    p.bending_friction_multiplier = 0.5;
    Pair<SoftBond> pair(p, 0.0, false);
    for (int k = 1; k <= 100; ++k) pair.stretch_to(-closing * k / 100, 0.0);
    REQUIRE(pair.f.force.x() == sfrcdem::testing::approx(normal_load).epsilon(1e-9));  // never bonded: absolute mode
    pair.step(pair.b.x, Vec3(0, 0, -0.5 * w), Vec3(0, 0, 0.5 * w));
    CHECK(pair.f.moment.norm() == sfrcdem::testing::approx(kKn * kI * 1e-7).epsilon(1e-6));
    for (int k = 1; k <= 2000; ++k) pair.step(pair.b.x, Vec3(0, 0, -0.5 * w), Vec3(0, 0, 0.5 * w));
    CHECK(pair.f.moment.norm() == sfrcdem::testing::approx(0.5 * normal_load * kR / 4).epsilon(1e-3));
    CHECK(pair.s.bending_slip);
    for (int k = 1; k <= 4000; ++k) pair.step(pair.b.x, Vec3(-0.5 * w, 0, 0), Vec3(0.5 * w, 0, 0));
    CHECK(std::abs(pair.s.twisting_moment) == sfrcdem::testing::approx(0.65 * 0.4 * normal_load * kR).epsilon(1e-3));
    CHECK(pair.s.twisting_slip);
    CHECK(pair.tally.slip > 0.0);
    CHECK(std::abs(pair.residual()) <= 1e-6 * pair.work);
    // One onset (the first closing step; the moment springs start from zero and book none),
    // no release: at most 2κ|Δd|² (support/transition_bound.hpp).
    MESSAGE("moment resistance: transition ", pair.tally.transition, " J, bound ", pair.onsets.bound(), " J (",
            pair.onsets.events(), " onsets/releases)");
    CHECK(pair.onsets.events() == 1);
    CHECK(std::abs(pair.tally.transition) <= pair.onsets.bound());
    CHECK(SoftBond::stiffness(pair.p, pair.s).rotational > 0.0);
  }
}

TEST_CASE("soft bond: a bonded contact lives whatever the gap; the break record is set on the removal step alone") {
  Pair<SoftBond> pair(reference_params());
  pair.stretch_to(5e-7);  // in one step: past u_t, into softening, far beyond the contact gap
  CHECK(pair.s.status == BondStatus::softening);
  CHECK(SoftBond::is_bonded(pair.s));
  CHECK(SoftBond::keeps_contact(pair.p, pair.g, pair.s));
  CHECK_FALSE(pair.broken.pending);
  pair.stretch_to(2e-6);
  CHECK(pair.broken.pending);
  pair.broken.pending = false;  // what the engine does after logging the crack
  pair.stretch_to(3e-6);
  CHECK_FALSE(pair.broken.pending);
  CHECK(std::abs(pair.residual()) <= 1e-9 * pair.work);
  CHECK(pair.tally.transition == 0.0);  // removed apart, and apart since: no spring started or ended
}

TEST_CASE("soft bond: after removal the unbonded contact closes and parts again; the ledger closes") {
  auto p = reference_params();
  p.normal_damping_ratio = p.shear_damping_ratio = 0.2;
  Pair<SoftBond> pair(p, 0.0);
  double u = 0.0;
  while (pair.bonded()) pair.stretch_to(u += 2e-10, 0.0);  // to removal, apart
  CHECK_FALSE(SoftBond::keeps_contact(pair.p, pair.g, pair.s));
  // Pushed back into contact and out again, twice: onset and release are booked each time.
  // The term that closes the balance is bounded after every step: each onset or release books
  // at most 2κ|Δd|² (support/transition_bound.hpp), so it cannot hide a wrong amount. (Over a
  // whole cycle the onset and release terms of this symmetric path nearly cancel.)
  double transition_seen = 0.0;
  const auto stretch_to = [&](double to) {
    pair.stretch_to(to, 0.0);
    REQUIRE(std::abs(pair.tally.transition) <= pair.onsets.bound());
    transition_seen = std::max(transition_seen, std::abs(pair.tally.transition));
  };
  for (int cycle = 0; cycle < 2; ++cycle) {
    for (int k = 0; k < 3000; ++k) stretch_to(u -= 1e-9);
    CHECK(SoftBond::keeps_contact(pair.p, pair.g, pair.s));
    CHECK(pair.f.force.x() > 0.0);  // compression only
    for (int k = 0; k < 3000; ++k) stretch_to(u += 1e-9);
    CHECK(pair.f.force.norm() == 0.0);
  }
  CHECK(pair.tally.transition != 0.0);
  CHECK(std::abs(pair.residual()) <= 1e-9 * std::abs(pair.work));
  MESSAGE("close and part twice: transition ", pair.tally.transition, " J (largest seen ", transition_seen,
          " J), bound ", pair.onsets.bound(), " J (", pair.onsets.events(), " onsets/releases, max |dd| ",
          pair.onsets.largest_increment(), " m)");
  CHECK(pair.onsets.events() == 4);
  CHECK(std::abs(pair.tally.transition) <= pair.onsets.bound());
}

TEST_CASE("soft bond: a rigidly rotated pair keeps its loads and its damage, also while softening") {
  for (const Vec3& axis : {Vec3(0, 0, 1), Vec3(1, 2, 3).normalized().eval()}) {
    Pair<SoftBond> pair(reference_params());
    // Into softening by tension, with shear, twist and bending below their limits.
    for (int k = 1; k <= 3000; ++k) pair.stretch_to(2e-10 * k);
    const double dphi_s = 1e-10 / pair.b.x.norm();
    for (int k = 1; k <= 1000; ++k) pair.step(pair.orbit(k * dphi_s));
    const double w = 5e-8 / kDt;
    for (int k = 1; k <= 500; ++k) pair.step(pair.b.x, Vec3(-0.5 * w, 0, -0.25 * w), Vec3(0.5 * w, 0, 0.25 * w));
    REQUIRE(pair.s.status == BondStatus::softening);
    const double force = pair.f.force.norm(), moment = pair.f.moment.norm();
    const double damage = pair.s.damage, softening = pair.tally.softening;
    const Vec3 centre = 0.5 * (pair.a.x + pair.b.x);
    const Vec3 a0 = pair.a.x - centre, b0 = pair.b.x - centre;
    const int n_steps = 2000;
    const double dphi = 0.5 * std::numbers::pi / n_steps;
    for (int k = 1; k <= n_steps; ++k) {
      const Eigen::AngleAxisd rot(k * dphi, axis);
      const Vec3 spin = axis * dphi / kDt;
      pair.step(centre + rot * b0, spin, spin, centre + rot * a0);
    }
    REQUIRE(pair.bonded());
    CHECK(pair.f.force.norm() == sfrcdem::testing::approx(force).epsilon(1e-6));
    CHECK(pair.f.moment.norm() == sfrcdem::testing::approx(moment).epsilon(1e-6));
    CHECK(pair.s.damage == sfrcdem::testing::approx(damage).epsilon(1e-9));
    CHECK(pair.tally.softening == sfrcdem::testing::approx(softening).epsilon(1e-6));
    CHECK(std::abs(pair.s.shear_force.dot(pair.g.normal)) < 1e-12 * (1.0 + pair.s.shear_force.norm()));
  }
}
