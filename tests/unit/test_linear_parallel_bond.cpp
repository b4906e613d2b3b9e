// Linear parallel bond against the analytic answers of docs/model.md §2.8: two bonded balls of
// radius 1 mm, λ = 1, Ē* = 30 GPa, κ̄* = 2 (A = 3.1416e-6 m², I = 7.854e-13 m⁴, J = 1.5708e-12 m⁴,
// k̄n = 1.5e13 Pa/m, k̄s = 7.5e12 Pa/m), σc = 5 MPa, c = 10 MPa, φ = 30°. The test moves the two
// balls itself and builds the contact geometry from their states each step.
#include <doctest/doctest.h>

#include "support/approx.hpp"
#include "support/errors.hpp"
#include "support/transition_bound.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/linear_parallel_bond.hpp"

using namespace sfrcdem;
using contact::BondStatus;
using contact::BreakMode;
using contact::LinearParallelBond;

namespace {

constexpr double kR = 1e-3;      // ball radius [m]
constexpr double kGap0 = 1e-9;   // the balls start just apart, so only the bond acts
constexpr double kDt = 1e-6;     // [s]; only velocities depend on it
constexpr double kA = std::numbers::pi * kR * kR;
constexpr double kI = 0.25 * kA * kR * kR;
constexpr double kJ = 2.0 * kI;
constexpr double kKn = 1.5e13, kKs = 7.5e12;

struct Ball {
  Vec3 x = Vec3::Zero();
  Vec3 v = Vec3::Zero();  ///< velocity over the last step
  Vec3 w = Vec3::Zero();  ///< spin over the last step
  double r = kR;
  double m = 1e-5;
};

/// Rotation of a ball spinning at `w` for one step.
Mat3 step_rotation(const Vec3& w, double dt) {
  const double angle = w.norm() * dt;
  return angle > 0.0 ? Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix() : Mat3::Identity();
}

/// Contact geometry (docs/model.md §0) of two balls that just moved with (v, w) to their positions.
/// The increment is the relative displacement of the two material points that meet at x_c,
/// from each ball's finite motion over the step (to first order it is §0's (v_rel·dt)), so a
/// rigid motion of the pair gives zero to round-off and the tests see only the law.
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

contact::LinearParallelBondParams reference_params() {
  contact::LinearParallelBondParams p;  // linear part: zero stiffness, so only the bond acts
  p.bond_effective_modulus = 30e9;
  p.bond_stiffness_ratio = 2.0;
  p.bond_tensile_strength = 5e6;
  p.bond_cohesion = 10e6;
  p.bond_friction_angle = 30.0;
  p.moment_contribution_factor = 1.0;
  return p;
}

/// Two balls on the x axis, ball 1 at the origin, bonded at the start; accumulates the work done
/// on the contact by the two bodies (trapezoidal, as the velocity-Verlet ledger sees it).
struct Pair {
  contact::LinearParallelBondParams p = reference_params();
  LinearParallelBond::State s;
  Ball a, b;
  contact::EnergyTally tally;
  contact::ContactForce f;
  contact::ContactGeometry g;
  contact::BondBreak broken;  ///< the force's break record: set on the break step, kept until reset
  double work = 0.0;
  int steps = 0;
  sfrcdem::testing::OnsetReleaseCount onsets;  ///< of the linear part: bounds tally.transition

  explicit Pair(const contact::LinearParallelBondParams& params, double gap = kGap0) : p(params) {
    p.validate("test.");
    b.x = Vec3(2 * kR + gap, 0, 0);
    g = geometry(a, b, kDt);
    LinearParallelBond::initialize(p, g, s);
  }
  const contact::ContactForce& step(const Vec3& x2, const Vec3& w1 = Vec3::Zero(), const Vec3& w2 = Vec3::Zero(),
                                    const Vec3& x1 = Vec3::Zero()) {
    move(a, x1, w1, kDt);
    move(b, x2, w2, kDt);
    g = geometry(a, b, kDt);
    const bool was_active = s.linear.active;
    const contact::ContactForce next = LinearParallelBond::force(p, g, s, kDt, tally, broken);
    onsets.record(was_active, s.linear, g.displacement_increment, p.friction);
    work += -0.5 * (f.force + next.force).dot(g.displacement_increment) -
            0.5 * (f.moment + next.moment).dot(g.rotation_increment);
    f = next;
    ++steps;
    return f;
  }
  double energy() const { return LinearParallelBond::strain_energy(p, s); }
  bool bonded() const { return LinearParallelBond::is_bonded(s); }
  /// Ball 2 orbits ball 1 at its current distance by `angle` (rad) in the xy plane.
  Vec3 orbit(double angle) const {
    const double d = b.x.norm();
    return Vec3(d * std::cos(angle), d * std::sin(angle), 0.0);
  }
};

}  // namespace

static_assert(ContactLaw<LinearParallelBond>);

TEST_CASE("parallel bond: geometry and stiffness from the bond deformability method (docs/model.md §2.2)") {
  Pair pair(reference_params());
  const auto& s = pair.s;
  CHECK(s.section.radius == sfrcdem::testing::approx(kR));
  CHECK(s.section.area() == sfrcdem::testing::approx(3.1416e-6).epsilon(1e-4));
  CHECK(s.section.inertia() == sfrcdem::testing::approx(7.854e-13).epsilon(1e-4));
  CHECK(s.section.polar() == sfrcdem::testing::approx(1.5708e-12).epsilon(1e-4));
  CHECK(s.bond_kn == sfrcdem::testing::approx(kKn));
  CHECK(s.bond_ks == sfrcdem::testing::approx(kKs));
  CHECK(s.status == BondStatus::bonded);
  const auto k = LinearParallelBond::stiffness(pair.p, s);
  CHECK(k.translational == sfrcdem::testing::approx(kKn * kA));
  CHECK(k.shear == sfrcdem::testing::approx(kKs * kA));
  CHECK(k.rotational == sfrcdem::testing::approx(kKs * kJ + kKn * kI));

  // Radius multiplier and a wall: R̄ = λ·R1, L = R1.
  auto p = reference_params();
  p.bond_radius_multiplier = 0.5;
  contact::ContactGeometry wall;
  wall.radius1 = kR;
  wall.radius2 = contact::kWallRadius;
  LinearParallelBond::State w;
  LinearParallelBond::initialize(p, wall, w);
  CHECK(w.section.radius == sfrcdem::testing::approx(0.5 * kR));
  CHECK(w.bond_kn == sfrcdem::testing::approx(30e9 / kR));

  // Given stiffnesses (PFC pb_kn, pb_ks) are used as they are.
  p.bond_effective_modulus = 0.0;
  p.bond_normal_stiffness = 2e13;
  p.bond_shear_stiffness = 1e13;
  LinearParallelBond::initialize(p, wall, w);
  CHECK(w.bond_kn == 2e13);
  CHECK(w.bond_ks == 1e13);
}

TEST_CASE("parallel bond: direct tension breaks at sigma_c A and delta_t, energy goes to broken (docs/model.md §2.8.1)") {
  auto params = reference_params();
  params.effective_modulus = 10e9;  // a linear part too: it stays disengaged while the balls open
  params.stiffness_ratio = 1.5;
  Pair pair(params);
  const double du = 1e-10;
  double energy_before = 0.0, force_before = 0.0, elongation = 0.0;
  while (pair.bonded() && pair.steps < 10000) {
    energy_before = pair.energy();
    force_before = pair.f.force.x();
    const Vec3 x2 = pair.b.x + Vec3(du, 0, 0);
    pair.step(x2);
    if (pair.bonded()) {
      elongation += du;
      REQUIRE(pair.f.force.x() == sfrcdem::testing::approx(-kKn * kA * elongation).epsilon(1e-9));
    }
  }
  REQUIRE_FALSE(pair.bonded());
  const double delta_break = elongation + du;  // the elongation of the break step
  const double f_t = 5e6 * kA;                 // 15.708 N
  const double delta_t = 5e6 / kKn;            // 3.333e-7 m
  MESSAGE("tension: F before break ", -force_before, " N, break at ", delta_break, " m, E_pbstrain before ",
          energy_before, " J, tally.broken ", pair.tally.broken, " J, record energy ", pair.broken.energy, " J");
  CHECK(f_t == sfrcdem::testing::approx(15.708).epsilon(1e-4));
  CHECK(delta_break == sfrcdem::testing::approx(delta_t).epsilon(5e-3));
  CHECK(-force_before == sfrcdem::testing::approx(f_t).epsilon(5e-3));
  CHECK(energy_before == sfrcdem::testing::approx(2.618e-6).epsilon(5e-3));       // ½ F_t δ_t
  CHECK(pair.tally.broken == sfrcdem::testing::approx(energy_before).epsilon(5e-3));
  CHECK(pair.f.force.norm() == 0.0);  // the bond force drops on the break step
  CHECK(pair.energy() == 0.0);

  const auto& rec = pair.broken;
  CHECK(rec.pending);
  CHECK(rec.mode == BreakMode::tension);
  CHECK(contact::is_tensile(rec.mode));
  CHECK(rec.strength == 5e6);
  CHECK(rec.sigma > 5e6);
  CHECK(rec.sigma == sfrcdem::testing::approx(5e6).epsilon(5e-3));
  CHECK(rec.tau == sfrcdem::testing::approx(0.0));
  CHECK(rec.energy == sfrcdem::testing::approx(energy_before).epsilon(5e-3));
  CHECK(pair.s.status == BondStatus::broken_tension);
  // The ledger closes exactly: the work done on the contact is what the tally took. The linear
  // part never touched (the balls only opened), so nothing started or ended: no transition.
  CHECK(pair.work == sfrcdem::testing::approx(pair.tally.total() + pair.energy()).epsilon(1e-10));
  CHECK(pair.onsets.events() == 0);
  CHECK(pair.tally.transition == 0.0);

  // After the break the contact follows the linear part: apart, so it is given up.
  CHECK_FALSE(LinearParallelBond::keeps_contact(pair.p, pair.g, pair.s));
  // The caller resets the record (as the engine does); the law does not set it again while
  // nothing breaks.
  pair.broken.pending = false;
  pair.step(pair.b.x + Vec3(du, 0, 0));
  CHECK_FALSE(pair.broken.pending);
  CHECK(pair.f.force.norm() == 0.0);
}

TEST_CASE("parallel bond: pure shear breaks at c A (docs/model.md §2.8.2)") {
  Pair pair(reference_params());
  const double ds = 5e-10;  // shear displacement per step at the contact
  const double dphi = ds / pair.b.x.norm();
  double shear_before = 0.0, slid = 0.0;
  while (pair.bonded() && pair.steps < 10000) {
    shear_before = pair.f.force.norm();
    pair.step(pair.orbit((pair.steps + 1) * dphi));
    const Vec3 dd = pair.g.displacement_increment;
    slid += (dd - dd.dot(pair.g.normal) * pair.g.normal).norm();
    if (pair.bonded()) REQUIRE(pair.f.force.norm() == sfrcdem::testing::approx(kKs * kA * slid).epsilon(1e-6));
  }
  REQUIRE_FALSE(pair.bonded());
  MESSAGE("pure shear: |F| before break ", shear_before, " N at ", slid, " m");
  CHECK(shear_before == sfrcdem::testing::approx(31.416).epsilon(5e-3));  // c·A
  CHECK(slid == sfrcdem::testing::approx(1.3333e-6).epsilon(5e-3));
  CHECK(pair.broken.mode == BreakMode::shear);
  CHECK(pair.s.status == BondStatus::broken_shear);
  CHECK(pair.broken.strength == sfrcdem::testing::approx(10e6).epsilon(1e-3));  // σ_avg ≈ 0
  CHECK(pair.tally.broken == sfrcdem::testing::approx(0.5 * 31.416 * 1.3333e-6).epsilon(1e-2));
}

TEST_CASE("parallel bond: Mohr-Coulomb shear strength under normal preload (docs/model.md §2.8.2)") {
  struct Case {
    double sigma_avg;  // tension positive [Pa]
    double tau_c;      // expected shear strength [Pa]
  };
  for (const Case c : {Case{-10e6, 15.774e6}, Case{2e6, 8.845e6}}) {
    CAPTURE(c.sigma_avg);
    Pair pair(reference_params());
    const int n_steps = 1000;
    const double opening = c.sigma_avg / kKn;  // elongation that gives σ_avg
    for (int k = 1; k <= n_steps; ++k) pair.step(Vec3(2 * kR + kGap0 + opening * k / n_steps, 0, 0));
    REQUIRE(pair.bonded());
    CHECK(LinearParallelBond::stresses(pair.p, pair.s).average_normal == sfrcdem::testing::approx(c.sigma_avg).epsilon(1e-9));
    CHECK(LinearParallelBond::stresses(pair.p, pair.s).shear_strength == sfrcdem::testing::approx(c.tau_c).epsilon(1e-4));
    const double dphi = 5e-10 / pair.b.x.norm();
    double tau_before = 0.0;
    int k = 0;
    while (pair.bonded() && k < 20000) {
      tau_before = LinearParallelBond::stresses(pair.p, pair.s).tau;
      pair.step(pair.orbit(++k * dphi));
    }
    REQUIRE_FALSE(pair.bonded());
    MESSAGE("preload ", c.sigma_avg, " Pa: shear break at tau ", pair.broken.tau, " Pa, strength ",
            pair.broken.strength, " Pa");
    CHECK(pair.broken.mode == BreakMode::shear);
    CHECK(pair.broken.strength == sfrcdem::testing::approx(c.tau_c).epsilon(5e-3));
    CHECK(pair.broken.tau == sfrcdem::testing::approx(c.tau_c).epsilon(5e-3));
    CHECK(tau_before == sfrcdem::testing::approx(c.tau_c).epsilon(5e-3));
  }
}

TEST_CASE("parallel bond: bending fails in tension at sigma_c/(beta kn R) (docs/model.md §2.8.3)") {
  struct Case {
    double beta;
    double theta;  // expected failure angle [rad]; 0: never
  };
  for (const Case c : {Case{1.0, 3.3333e-4}, Case{0.5, 6.6667e-4}, Case{0.0, 0.0}}) {
    CAPTURE(c.beta);
    auto params = reference_params();
    params.moment_contribution_factor = c.beta;
    Pair pair(params);
    const double dtheta = 1e-7, w = dtheta / kDt;
    double theta = 0.0, moment_before = 0.0;
    // Opposite spins about z: pure relative bending, no slip at the contact point, no twist.
    while (pair.bonded() && theta < 2e-3) {
      moment_before = pair.f.moment.norm();
      pair.step(pair.b.x, Vec3(0, 0, -0.5 * w), Vec3(0, 0, 0.5 * w));
      theta += dtheta;
      if (pair.bonded()) {
        REQUIRE(pair.f.moment.z() == sfrcdem::testing::approx(-kKn * kI * theta).epsilon(1e-9));
        REQUIRE(pair.f.force.norm() < 1e-4);  // second-order closing of the spinning surfaces
      }
    }
    if (c.theta == 0.0) {
      CHECK(pair.bonded());  // σ̄ carries no moment term: bending never breaks it
      CHECK(std::abs(LinearParallelBond::stresses(pair.p, pair.s).sigma) < 10.0);  // [Pa]
      continue;
    }
    REQUIRE_FALSE(pair.bonded());
    MESSAGE("bending, beta ", c.beta, ": break at ", theta, " rad, M before ", moment_before, " N m");
    CHECK(theta == sfrcdem::testing::approx(c.theta).epsilon(5e-3));
    CHECK(pair.broken.mode == BreakMode::tension);
    if (c.beta == 1.0) CHECK(moment_before == sfrcdem::testing::approx(3.927e-3).epsilon(5e-3));
  }
}

TEST_CASE("parallel bond: twist fails in shear at c/(beta ks R) (docs/model.md §2.8.4)") {
  Pair pair(reference_params());
  const double dtheta = 2e-7, w = dtheta / kDt;
  double theta = 0.0;
  while (pair.bonded() && theta < 5e-3) {
    pair.step(pair.b.x, Vec3(-0.5 * w, 0, 0), Vec3(0.5 * w, 0, 0));
    theta += dtheta;
    if (pair.bonded()) REQUIRE(pair.f.moment.x() == sfrcdem::testing::approx(-kKs * kJ * theta).epsilon(1e-9));
  }
  REQUIRE_FALSE(pair.bonded());
  MESSAGE("twist: break at ", theta, " rad");
  CHECK(theta == sfrcdem::testing::approx(1.3333e-3).epsilon(5e-3));
  CHECK(pair.broken.mode == BreakMode::shear);
}

TEST_CASE("parallel bond: a rigidly rotated pair keeps its bond loads (docs/model.md §2.8.8)") {
  for (const bool preload : {false, true}) {
    for (const Vec3& axis : {Vec3(0, 0, 1), Vec3(1, 2, 3).normalized().eval()}) {
      CAPTURE(preload);
      auto params = reference_params();
      params.effective_modulus = 10e9;  // the linear part rides along (engaged under the preload)
      params.friction = 0.5;
      Pair pair(params, 0.0);
      if (preload) {
        // Compression, shear, bending and twist, all below the strengths.
        const double dphi = 2e-10 / pair.b.x.norm();
        for (int k = 1; k <= 200; ++k) pair.step(Vec3(2 * kR - 1e-9 * k, 0, 0));
        for (int k = 1; k <= 1000; ++k) pair.step(pair.orbit(k * dphi));
        const double w = 1e-7 / kDt;
        for (int k = 1; k <= 500; ++k) pair.step(pair.b.x, Vec3(-0.5 * w, 0, -0.25 * w), Vec3(0.5 * w, 0, 0.25 * w));
        REQUIRE(pair.bonded());
      }
      const auto& s = pair.s;
      const double fn = s.bond_normal_force, fs = s.bond_shear_force.norm();
      const double mt = s.bond_twisting_moment, mb = s.bond_bending_moment.norm();
      const double total = pair.f.force.norm();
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
      MESSAGE("rigid 90 deg rotation, preload ", preload, ": |dFn| ", std::abs(s.bond_normal_force - fn), " N, |d|Fs|| ",
              std::abs(s.bond_shear_force.norm() - fs), " N, |dMt| ", std::abs(s.bond_twisting_moment - mt), " N m, |d|Mb|| ",
              std::abs(s.bond_bending_moment.norm() - mb), " N m");
      const double tol = 1e-6;
      CHECK(s.bond_normal_force == sfrcdem::testing::approx(fn).epsilon(tol).scale(15.0));
      CHECK(s.bond_shear_force.norm() == sfrcdem::testing::approx(fs).epsilon(tol).scale(15.0));
      CHECK(s.bond_twisting_moment == sfrcdem::testing::approx(mt).epsilon(tol).scale(1e-2));
      CHECK(s.bond_bending_moment.norm() == sfrcdem::testing::approx(mb).epsilon(tol).scale(1e-2));
      CHECK(pair.f.force.norm() == sfrcdem::testing::approx(total).epsilon(tol).scale(15.0));
      // The shear force stays in the (rotated) contact plane.
      CHECK(std::abs(s.bond_shear_force.dot(pair.g.normal)) < 1e-12 * (1.0 + fs));
      CHECK(std::abs(s.bond_bending_moment.dot(pair.g.normal)) < 1e-12 * (1.0 + mb));
    }
  }
}

TEST_CASE("parallel bond: quasi-static work equals stored plus released energy (docs/model.md §2.8.7)") {
  auto params = reference_params();
  params.effective_modulus = 10e9;
  params.friction = 0.3;
  Pair pair(params, 0.0);
  // Combined loading: compress, shear and bend until the bond breaks, then keep sliding.
  const double dphi = 5e-10 / pair.b.x.norm();
  for (int k = 1; k <= 300; ++k) pair.step(Vec3(2 * kR - 1e-9 * k, 0, 0));
  CHECK(pair.work == sfrcdem::testing::approx(pair.energy()).epsilon(1e-9));
  const double w = 1e-7 / kDt;
  int k = 0;
  while (pair.bonded() && k < 20000) {
    ++k;
    pair.step(pair.orbit(k * dphi), Vec3(0, -0.5 * w, 0), Vec3(0, 0.5 * w, 0));
    // The ledger sees the old force in the old frame: a second-order mismatch while n turns.
    if (pair.bonded()) REQUIRE(pair.work == sfrcdem::testing::approx(pair.energy() + pair.tally.slip).epsilon(1e-6));
  }
  REQUIRE_FALSE(pair.bonded());
  CHECK(pair.tally.broken > 0.0);
  // The contact is in compression: after the break it carries on as the linear law.
  CHECK(LinearParallelBond::keeps_contact(pair.p, pair.g, pair.s));
  CHECK(pair.f.force.dot(pair.g.normal) == sfrcdem::testing::approx(pair.s.linear.normal_force));
  for (int j = 1; j <= 200; ++j) pair.step(pair.orbit((k + j) * dphi));
  CHECK(pair.work == sfrcdem::testing::approx(pair.energy() + pair.tally.total()).epsilon(1e-6));
  // The term that closes that balance: the linear part's onset on the first step, at most
  // 2κ|Δd|² per onset or release (support/transition_bound.hpp).
  MESSAGE("quasi-static: transition ", pair.tally.transition, " J, bound ", pair.onsets.bound(), " J (",
          pair.onsets.events(), " onsets/releases, max |dd| ", pair.onsets.largest_increment(), " m)");
  CHECK(pair.onsets.events() >= 1);
  CHECK(std::abs(pair.tally.transition) <= pair.onsets.bound());
  // Pulled apart, the broken contact is given up, where a bond would have held.
  pair.step(Vec3(2 * kR + 1e-6, 0, 0));
  CHECK_FALSE(LinearParallelBond::keeps_contact(pair.p, pair.g, pair.s));
  Pair intact(reference_params());
  intact.step(Vec3(2 * kR + 1e-7, 0, 0));
  CHECK(LinearParallelBond::keeps_contact(intact.p, intact.g, intact.s));
}

TEST_CASE("parallel bond: a never-bonded contact is the linear law") {
  auto p = reference_params();
  p.effective_modulus = 10e9;
  p.stiffness_ratio = 1.5;
  p.friction = 0.4;
  Ball a, b;
  b.x = Vec3(2 * kR - 1e-7, 0, 0);
  const auto g0 = geometry(a, b, kDt);
  LinearParallelBond::State s;
  LinearParallelBond::initialize_unbonded(p, g0, s);
  contact::Linear::State ls;
  contact::Linear::initialize(p, g0, ls);
  CHECK_FALSE(LinearParallelBond::is_bonded(s));
  contact::EnergyTally t1, t2;
  for (int k = 1; k <= 100; ++k) {
    move(b, Vec3(2 * kR - 1e-7 - 1e-9 * k, 2e-9 * k, 0), Vec3::Zero(), kDt);
    const auto g = geometry(a, b, kDt);
    const auto f1 = LinearParallelBond::force(p, g, s, kDt, t1);
    const auto f2 = contact::Linear::force(p, g, ls, kDt, t2);
    REQUIRE((f1.force - f2.force).norm() == 0.0);
    REQUIRE(f1.moment.norm() == 0.0);
  }
  CHECK(LinearParallelBond::strain_energy(p, s) == contact::Linear::strain_energy(p, ls));
  CHECK(t1.slip == t2.slip);
  CHECK(LinearParallelBond::stiffness(p, s).rotational == 0.0);
}

TEST_CASE("parallel bond: the linear part parts and touches again under an intact bond; the ledger closes") {
  auto params = reference_params();
  params.effective_modulus = 10e9;
  params.friction = 0.3;
  params.normal_damping_ratio = params.shear_damping_ratio = 0.2;
  Pair pair(params, 0.0);
  // Normal oscillation of ±2e-7 m about touching (below δ_t = 3.3e-7 m), with some shear.
  double transition_seen = 0.0;
  for (int k = 1; k <= 4000; ++k) {
    const double u = 2e-7 * std::sin(k * 2e-3 * std::numbers::pi);
    pair.step(Vec3(2 * kR + u, 1e-7 * std::sin(k * 1e-3), 0));
    REQUIRE(pair.bonded());
    REQUIRE(LinearParallelBond::keeps_contact(pair.p, pair.g, pair.s));
    REQUIRE(std::abs(pair.work - pair.energy() - pair.tally.total()) <= 1e-6 * std::abs(pair.work) + 1e-15);
    REQUIRE(std::abs(pair.tally.transition) <= pair.onsets.bound());
    transition_seen = std::max(transition_seen, std::abs(pair.tally.transition));
  }
  CHECK(transition_seen > 0.0);  // the linear part did start and end
  // ... and each start or end books at most 2κ|Δd|² (support/transition_bound.hpp), so the term
  // that closes the balance cannot hide a wrong amount.
  MESSAGE("parting linear part: transition ", pair.tally.transition, " J (largest seen ", transition_seen,
          " J), bound ", pair.onsets.bound(), " J (", pair.onsets.events(), " onsets/releases, max |dd| ",
          pair.onsets.largest_increment(), " m)");
  CHECK(pair.onsets.events() >= 4);
  CHECK(std::abs(pair.tally.transition) <= pair.onsets.bound());
  CHECK(pair.tally.dashpot > 0.0);
}

// ---- strength scatter (bond_strength_scatter: PC2004's "mean ± std. dev." bond strengths) ----

namespace {
/// The (tensile, cohesion) factors a bond with installation key `key` draws.
std::pair<double, double> drawn_factors(const contact::LinearParallelBondParams& p, std::uint64_t key) {
  Ball a, b;
  b.x = Vec3(2 * kR + kGap0, 0, 0);
  LinearParallelBond::State s;
  LinearParallelBond::initialize(p, geometry(a, b, kDt), s, contact::BondInstallation{contact::BondInstall::bond_only, key});
  return {s.tensile_factor, s.cohesion_factor};
}
}  // namespace

TEST_CASE("parallel bond: strength scatter is a truncated normal of the stated coefficient of variation") {
  auto p = reference_params();
  const double cv = 0.3;
  p.bond_strength_scatter = cv;
  p.validate("test.");
  // Moments of the standard normal truncated to [-2, 2]: mean 0, variance 1 - 4 phi(2)/(Phi(2) - Phi(-2)).
  const double phi2 = std::exp(-2.0) / std::sqrt(2.0 * std::numbers::pi);
  const double sd_truncated = std::sqrt(1.0 - 4.0 * phi2 / std::erf(2.0 / std::sqrt(2.0)));  // 0.8796
  const int n = 20000;
  double st = 0, sc = 0, stt = 0, scc = 0, stc = 0, lo = 1e300, hi = -1e300;
  for (int k = 0; k < n; ++k) {
    // Keys as the engine makes them: seed 7, neighbouring particle pairs.
    const auto [t, c] = drawn_factors(p, contact::bond_key(7, k, k + 1 + k % 5));
    st += t, sc += c, stt += t * t, scc += c * c, stc += t * c;
    lo = std::min({lo, t, c}), hi = std::max({hi, t, c});
  }
  const double mt = st / n, mc = sc / n;
  const double vt = stt / n - mt * mt, vc = scc / n - mc * mc;
  const double corr = (stc / n - mt * mc) / std::sqrt(vt * vc);
  MESSAGE("factors: mean ", mt, " / ", mc, ", sd ", std::sqrt(vt), " / ", std::sqrt(vc), " (expected ",
          cv * sd_truncated, "), range [", lo, ", ", hi, "], correlation ", corr);
  const double mean_bound = 4.0 * cv * sd_truncated / std::sqrt(double(n));  // 4 standard errors
  CHECK(std::abs(mt - 1.0) < mean_bound);
  CHECK(std::abs(mc - 1.0) < mean_bound);
  CHECK(std::sqrt(vt) == sfrcdem::testing::approx(cv * sd_truncated).epsilon(0.03));
  CHECK(std::sqrt(vc) == sfrcdem::testing::approx(cv * sd_truncated).epsilon(0.03));
  CHECK(std::abs(corr) < 4.0 / std::sqrt(double(n)));  // tensile and cohesion drawn independently
  CHECK(lo >= 1.0 - 2.0 * cv - 1e-6);                 // truncated at ±2 std (float storage)
  CHECK(hi <= 1.0 + 2.0 * cv + 1e-6);
  CHECK(lo < 1.0 - 1.9 * cv);                          // and the tails are really used
  CHECK(hi > 1.0 + 1.9 * cv);

  // A pure function of the key, symmetric in the two particles; no scatter gives the mean.
  CHECK(drawn_factors(p, contact::bond_key(7, 3, 9)) == drawn_factors(p, contact::bond_key(7, 9, 3)));
  CHECK(drawn_factors(p, contact::bond_key(7, 3, 9)) != drawn_factors(p, contact::bond_key(8, 3, 9)));
  p.bond_strength_scatter = 0.0;
  CHECK(drawn_factors(p, contact::bond_key(7, 3, 9)) == std::pair<double, double>{1.0, 1.0});
}

TEST_CASE("parallel bond: a scattered bond breaks at its own strength in tension and in shear") {
  auto p = reference_params();
  p.bond_strength_scatter = 0.4;
  // Find a weak-in-tension and a strong-in-shear draw, so the test can tell them from the mean.
  std::uint64_t key = 0;
  for (std::uint64_t k = 0;; ++k) {
    const auto [t, c] = drawn_factors(p, contact::bond_key(1, k, k + 1));
    if (t < 0.8 && c > 1.2) {
      key = contact::bond_key(1, k, k + 1);
      break;
    }
  }
  const auto [ft, fc] = drawn_factors(p, key);
  const contact::BondInstallation install{contact::BondInstall::bond_only, key};
  {  // direct tension: breaks at ft·σc·A
    Pair pair(p);
    LinearParallelBond::initialize(pair.p, pair.g, pair.s, install);
    double force_before = 0.0;
    while (pair.bonded() && pair.steps < 20000) {
      force_before = -pair.f.force.x();
      pair.step(pair.b.x + Vec3(1e-10, 0, 0));
    }
    REQUIRE_FALSE(pair.bonded());
    CHECK(force_before == sfrcdem::testing::approx(ft * 5e6 * kA).epsilon(5e-3));
    CHECK(pair.broken.strength == sfrcdem::testing::approx(ft * 5e6).epsilon(1e-6));
    CHECK(LinearParallelBond::stresses(pair.p, pair.s).sigma == 0.0);  // broken: no stresses
  }
  {  // pure shear: breaks at fc·c·A (σ_avg ≈ 0)
    Pair pair(p);
    LinearParallelBond::initialize(pair.p, pair.g, pair.s, install);
    const double dphi = 5e-10 / pair.b.x.norm();
    double shear_before = 0.0;
    while (pair.bonded() && pair.steps < 20000) {
      shear_before = pair.f.force.norm();
      pair.step(pair.orbit((pair.steps + 1) * dphi));
      if (pair.steps == 10) {  // the reported shear strength is the bond's own
        CHECK(LinearParallelBond::stresses(pair.p, pair.s).shear_strength ==
              sfrcdem::testing::approx(fc * 10e6).epsilon(1e-3));
      }
    }
    REQUIRE_FALSE(pair.bonded());
    CHECK(pair.broken.mode == BreakMode::shear);
    CHECK(shear_before == sfrcdem::testing::approx(fc * 10e6 * kA).epsilon(5e-3));
  }
}

TEST_CASE("parallel bond: a strength scatter that can reach zero is refused by name") {
  auto p = reference_params();
  p.bond_strength_scatter = 0.5;
  const std::string what = sfrcdem::testing::input_error_of([&] { p.validate("groups[0].bonded.params."); });
  CHECK(sfrcdem::testing::contains(what, "groups[0].bonded.params.bond_strength_scatter"));
  p.bond_strength_scatter = -0.1;
  CHECK(sfrcdem::testing::contains(sfrcdem::testing::input_error_of([&] { p.validate("g."); }), "g.bond_strength_scatter"));
}

// ---- linear_part_while_bonded = 0: the bond alone while intact (ESyS-Particle, YADE, W2) ------

TEST_CASE("parallel bond: without the linear part while bonded, the intact bond alone carries a compression") {
  auto params = reference_params();
  params.effective_modulus = 10e9;  // linear part kn = pi R^2 E*/(2R) = 1.5708e7 N/m
  params.friction = 0.3;
  auto bond_only = params;
  bond_only.linear_part_while_bonded = 0;
  Pair both(params, 0.0), alone(bond_only, 0.0);
  const double kn_linear = both.s.linear.kn, kn_bond = kKn * kA;
  REQUIRE(kn_linear > 0.0);
  for (int k = 1; k <= 100; ++k) {  // ball 2 pushed in by 1e-10 m per step to 1e-8 m overlap
    const Vec3 x2(2 * kR - 1e-10 * k, 0, 0);
    both.step(x2);
    alone.step(x2);
  }
  const double overlap = 1e-8;
  // The compressive force pushes ball 2 along +x: the bond alone gives k̄n A δ, PFC's pair adds kn δ.
  CHECK(alone.f.force.x() == sfrcdem::testing::rel(kn_bond * overlap, 1e-9));
  CHECK(both.f.force.x() == sfrcdem::testing::rel((kn_bond + kn_linear) * overlap, 1e-9));
  CHECK_FALSE(alone.s.linear.active);
  CHECK(LinearParallelBond::strain_energy(alone.p, alone.s) ==
        sfrcdem::testing::rel(0.5 * kn_bond * overlap * overlap, 1e-9));
  // The time-step estimate sees the bond alone too.
  const auto k_alone = LinearParallelBond::stiffness(alone.p, alone.s);
  const auto k_both = LinearParallelBond::stiffness(both.p, both.s);
  CHECK(k_alone.translational == sfrcdem::testing::rel(kn_bond));
  CHECK(k_both.translational == sfrcdem::testing::rel(kn_bond + kn_linear));
  CHECK(k_alone.rotational == k_both.rotational);
}

TEST_CASE("parallel bond: without the linear part while bonded, the linear law takes over at a shear break") {
  auto params = reference_params();
  params.effective_modulus = 10e9;
  params.friction = 0.3;
  params.linear_part_while_bonded = 0;
  Pair pair(params, 0.0);
  for (int k = 1; k <= 100; ++k) pair.step(Vec3(2 * kR - 1e-10 * k, 0, 0));
  // Shear ball 2 along y (1e-9 m per step) until the bond breaks in shear (|F̄s|/A > c + σ tan φ).
  int k = 0;
  while (pair.bonded() && k < 5000) {
    ++k;
    pair.step(Vec3(2 * kR - 1e-8, 1e-9 * k, 0));
    if (pair.bonded()) REQUIRE_FALSE(pair.s.linear.active);
  }
  REQUIRE_FALSE(pair.bonded());
  CHECK(pair.s.status == BondStatus::broken_shear);
  // From the break step on the linear part acts, from zero force at the start of that step:
  // kn times the compression since then, its shear within the Coulomb limit, and the work
  // balance holds with no energy appearing at the hand-over (transition within its bound).
  // The break step's own increment (the shear slide opens the pair a little: no tension, so 0).
  double compression = std::max(0.0, -pair.g.displacement_increment.dot(pair.g.normal));
  for (int j = 1; j <= 50; ++j) {
    pair.step(Vec3(2 * kR - 1e-8 - 1e-11 * j, 1e-9 * k, 0));
    compression += -pair.g.displacement_increment.dot(pair.g.normal);
    REQUIRE(pair.s.linear.active);
    CHECK(pair.s.linear.normal_force == sfrcdem::testing::rel(pair.s.linear.kn * compression, 1e-9));
    CHECK(pair.s.linear.shear_force.norm() <= 0.3 * pair.s.linear.normal_force * (1 + 1e-12));
  }
  CHECK(compression == sfrcdem::testing::rel(50e-11, 2e-3));  // about the 50 pushes of 1e-11 m
  CHECK(std::abs(pair.tally.transition) <= pair.onsets.bound());
  CHECK(std::abs(pair.work - pair.energy() - pair.tally.total()) <= 1e-6 * std::abs(pair.work));
}

TEST_CASE("parallel bond: linear_part_while_bonded other than 0 or 1 is refused by name") {
  auto p = reference_params();
  p.linear_part_while_bonded = 2;
  CHECK(sfrcdem::testing::contains(sfrcdem::testing::input_error_of([&] { p.validate("g."); }),
                                   "g.linear_part_while_bonded"));
}

TEST_CASE("bond limits decided on squares agree with the stresses' decision away from the limit itself") {
  // bond_limit_passed skips the roots of |F̄s| and |M̄b|; it must say what comparing
  // bond_stresses' σ̄ with σc (first) and τ̄ with τ̄c says. Random sections, strengths and loads
  // scaled so that σ̄ and τ̄ fall on both sides of their limits, many within 1e-6 of them; the
  // decisions may differ only where σ̄ or τ̄ is within round-off (1e-12) of its limit.
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  auto direction = [&] { return Vec3(u(rng), u(rng), u(rng)).normalized(); };
  int tension = 0, shear = 0, none = 0, near_limit = 0, compared = 0;
  for (int k = 0; k < 20000; ++k) {
    const contact::SectionProperties b = contact::BondSection{1e-4 + 1e-3 * unit(rng)}.properties();
    const auto st = contact::BondStrength::of(1e6 + 1e7 * unit(rng), 1e6 + 2e7 * unit(rng), 60.0 * unit(rng));
    const double beta = unit(rng);
    // Loads as stresses of the order of the strengths, then one of them rescaled to sit
    // within ±1e-6 of its limit for a quarter of the cases.
    const double fn = st.tensile * b.area * 3.0 * u(rng);
    Vec3 fs = st.cohesion * b.area * 2.0 * unit(rng) * direction();
    const double mt = st.cohesion * b.polar / b.radius * u(rng);
    Vec3 mb = st.tensile * b.inertia / b.radius * 2.0 * unit(rng) * direction();
    contact::BondStresses s = contact::bond_stresses(b, st, beta, fn, fs, mt, mb);
    if (k % 4 == 1 && s.sigma - s.average_normal > 0) {  // σ̄ to σc (1 ± 1e-6) through |M̄b|
      const double target = st.tensile * (1.0 + 1e-6 * u(rng));
      mb *= std::max(0.0, target - s.average_normal) / (s.sigma - s.average_normal);
    } else if (k % 4 == 3 && fs.norm() > 0) {  // τ̄ to τ̄c (1 ± 1e-6) through |F̄s|
      const double twist = s.tau - fs.norm() / b.area;
      fs *= std::max(0.0, s.shear_strength * (1.0 + 1e-6 * u(rng)) - twist) * b.area / fs.norm();
    }
    s = contact::bond_stresses(b, st, beta, fn, fs, mt, mb);
    const BreakMode by_stresses = s.sigma > st.tensile         ? BreakMode::tension
                                  : s.tau > s.shear_strength ? BreakMode::shear
                                                             : BreakMode::none;
    const BreakMode by_squares = contact::bond_limit_passed(b, st, beta, fn, fs, mt, mb);
    const bool sigma_at_limit = std::abs(s.sigma - st.tensile) <= 1e-12 * st.tensile;
    const bool tau_at_limit = std::abs(s.tau - s.shear_strength) <= 1e-12 * std::abs(s.shear_strength);
    if (std::abs(s.sigma - st.tensile) < 1e-5 * st.tensile || std::abs(s.tau - s.shear_strength) < 1e-5 * std::abs(s.shear_strength))
      ++near_limit;
    if (sigma_at_limit || (by_stresses != BreakMode::tension && tau_at_limit)) continue;
    ++compared;
    CAPTURE(k);
    CHECK(by_squares == by_stresses);
    // The shear half alone, as the soft bond uses it.
    CHECK(contact::bond_shear_passed(b, st, beta, fn, fs, mt) == (s.tau > s.shear_strength));
    tension += by_stresses == BreakMode::tension, shear += by_stresses == BreakMode::shear, none += by_stresses == BreakMode::none;
  }
  // Every outcome occurs often, and many cases sit next to a limit.
  CHECK(tension > 2000);
  CHECK(shear > 2000);
  CHECK(none > 2000);
  CHECK(near_limit > 5000);
  CHECK(compared > 19000);
}
