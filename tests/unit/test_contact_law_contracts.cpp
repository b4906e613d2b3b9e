// Contracts every contact law keeps (docs/architecture.md §6), written once and applied to each law:
// the concept, zero force at zero overlap, Newton's third law under i↔j permutation,
// objectivity under a rigid rotation of the whole configuration, no energy created over a
// closed load–unload cycle (work = stored + dissipated), and rejection of bad parameters.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <type_traits>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/contact/linear_parallel_bond.hpp"
#include "sfrcdem/contact/soft_bond.hpp"
#include "sfrcdem/io/json_params.hpp"

using namespace sfrcdem;
using contact::ContactForce;
using contact::ContactGeometry;
using contact::EnergyTally;
using contact::Linear;
using contact::LinearParallelBond;
using contact::SoftBond;

static_assert(ContactLaw<Linear>);
static_assert(ContactLaw<LinearParallelBond>);
static_assert(ContactLaw<SoftBond>);

namespace {

/// A law that forgot to report its stiffness is not a contact law.
struct NoStiffness {
  static constexpr std::string_view name = "no_stiffness";
  using Params = contact::LinearParams;
  using State = contact::LinearState;
  static constexpr bool bonded = false;
  static void initialize(const Params&, const ContactGeometry&, State&) {}
  static ContactForce force(const Params&, const ContactGeometry&, State&, double, EnergyTally&) { return {}; }
  static bool keeps_contact(const Params&, const ContactGeometry&, const State&) { return false; }
  static double strain_energy(const Params&, const State&) { return 0.0; }
};
static_assert(!ContactLaw<NoStiffness>);

constexpr double kDt = 1e-6;

/// Sample parameters per law (a mortar-like contact between balls of 1 and 1.5 mm), and the
/// bad inputs each must reject, with the field the message must name.
template <class L>
struct Sample;

template <>
struct Sample<Linear> {
  static Linear::Params params() {
    Linear::Params p;
    p.effective_modulus = 10e9;
    p.stiffness_ratio = 1.5;
    p.friction = 0.5;
    p.normal_damping_ratio = 0.1;
    p.shear_damping_ratio = 0.1;
    return p;
  }
  template <class P>
  static std::vector<std::pair<std::string, std::function<void(P&)>>> bad() {
    return {{"stiffness_ratio", [](P& p) { p.stiffness_ratio = 0.0; }},
            {"stiffness_ratio", [](P& p) { p.stiffness_ratio = -1.0; }},
            {"friction", [](P& p) { p.friction = -0.1; }},
            {"normal_damping_ratio", [](P& p) { p.normal_damping_ratio = 1.0; }},
            {"shear_damping_ratio", [](P& p) { p.shear_damping_ratio = -0.1; }},
            {"dashpot_mode", [](P& p) { p.dashpot_mode = 4; }},
            {"normal_update_mode", [](P& p) { p.normal_update_mode = 2; }},
            {"reference_gap", [](P& p) { p.reference_gap = std::numeric_limits<double>::quiet_NaN(); }},
            {"effective_modulus", [](P& p) { p.effective_modulus = -1.0; }}};
  }
  static std::vector<std::pair<std::string, std::function<void(Linear::Params&)>>> rejected() {
    return bad<Linear::Params>();
  }
};

template <>
struct Sample<LinearParallelBond> {
  static LinearParallelBond::Params params() {
    LinearParallelBond::Params p;
    static_cast<contact::LinearParams&>(p) = Sample<Linear>::params();
    p.bond_effective_modulus = 24e9;
    p.bond_stiffness_ratio = 1.5;
    p.bond_tensile_strength = 5e6;
    p.bond_cohesion = 8e6;
    p.bond_friction_angle = 30.0;
    p.moment_contribution_factor = 1.0;
    return p;
  }
  using P = LinearParallelBond::Params;
  static std::vector<std::pair<std::string, std::function<void(P&)>>> rejected() {
    auto list = Sample<Linear>::bad<P>();
    const std::vector<std::pair<std::string, std::function<void(P&)>>> more = {
        {"bond_radius_multiplier", [](P& p) { p.bond_radius_multiplier = 0.0; }},
        {"bond_radius_multiplier", [](P& p) { p.bond_radius_multiplier = -1.0; }},
        {"bond_stiffness_ratio", [](P& p) { p.bond_stiffness_ratio = 0.0; }},
        {"bond_effective_modulus", [](P& p) { p.bond_effective_modulus = -1.0; }},
        {"bond_normal_stiffness", [](P& p) { p.bond_normal_stiffness = -1.0; }},
        {"bond_normal_stiffness", [](P& p) { p.bond_effective_modulus = 0.0; }},
        {"bond_shear_stiffness", [](P& p) { p.bond_shear_stiffness = -1.0; }},
        {"bond_tensile_strength", [](P& p) { p.bond_tensile_strength = -1.0; }},
        {"bond_cohesion", [](P& p) { p.bond_cohesion = -1.0; }},
        {"bond_friction_angle", [](P& p) { p.bond_friction_angle = -5.0; }},
        {"bond_friction_angle", [](P& p) { p.bond_friction_angle = 90.0; }},
        {"moment_contribution_factor", [](P& p) { p.moment_contribution_factor = 1.5; }}};
    list.insert(list.end(), more.begin(), more.end());
    return list;
  }
};

template <>
struct Sample<SoftBond> {
  static SoftBond::Params params() {
    SoftBond::Params p;
    p.effective_modulus = 20e9;
    p.stiffness_ratio = 1.5;
    p.friction = 0.4;
    p.normal_damping_ratio = 0.1;
    p.shear_damping_ratio = 0.1;
    p.bond_tensile_strength = 5e6;
    p.bond_cohesion = 8e6;
    p.bond_friction_angle = 30.0;
    p.softening_factor = 3.0;
    p.softening_tensile_strength_factor = 0.2;
    p.unbonded_moment_resistance = 1;
    return p;
  }
  using P = SoftBond::Params;
  static std::vector<std::pair<std::string, std::function<void(P&)>>> rejected() {
    auto list = Sample<Linear>::bad<P>();
    const std::vector<std::pair<std::string, std::function<void(P&)>>> more = {
        {"normal_stiffness", [](P& p) { p.effective_modulus = 0.0; }},
        {"normal_stiffness", [](P& p) { p.normal_stiffness = -1.0; }},
        {"bond_radius_multiplier", [](P& p) { p.bond_radius_multiplier = 0.0; }},
        {"bond_tensile_strength", [](P& p) { p.bond_tensile_strength = -1.0; }},
        {"bond_cohesion", [](P& p) { p.bond_cohesion = -1.0; }},
        {"bond_friction_angle", [](P& p) { p.bond_friction_angle = 95.0; }},
        {"moment_contribution_factor", [](P& p) { p.moment_contribution_factor = -0.5; }},
        {"softening_factor", [](P& p) { p.softening_factor = -1.0; }},
        {"softening_tensile_strength_factor", [](P& p) { p.softening_tensile_strength_factor = 1.5; }},
        {"unbonded_moment_resistance", [](P& p) { p.unbonded_moment_resistance = 2; }},
        {"bending_friction_multiplier", [](P& p) { p.bending_friction_multiplier = -1.0; }},
        {"twisting_friction_factor", [](P& p) { p.twisting_friction_factor = -1.0; }}};
    list.insert(list.end(), more.begin(), more.end());
    return list;
  }
};

/// A fresh contact that carries no bond (the linear law has none to carry).
template <class L>
void initialize_unbonded(const typename L::Params& p, const ContactGeometry& g, typename L::State& s) {
  if constexpr (L::bonded) {
    L::initialize_unbonded(p, g, s);
  } else {
    L::initialize(p, g, s);
  }
}

template <class L>
bool bonded_now(const typename L::State& s) {
  if constexpr (L::bonded) {
    return L::is_bonded(s);
  } else {
    (void)s;
    return false;
  }
}

Vec3 gaussian_vector(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  return Vec3(gauss(rng), gauss(rng), gauss(rng));
}

ContactGeometry start_geometry(std::mt19937_64& rng, double gap) {
  ContactGeometry g;
  g.normal = gaussian_vector(rng).normalized();
  g.gap = gap;
  g.radius1 = 1e-3;
  g.radius2 = 1.5e-3;
  g.point = gaussian_vector(rng) * 1e-3;
  g.effective_mass = 1e-5;
  return g;
}

/// A random next step: the normal tilts, the pair twists, the pieces move and turn.
void random_step(std::mt19937_64& rng, ContactGeometry& g, double displacement, double rotation) {
  std::normal_distribution<double> gauss;
  const Vec3 n_new = (g.normal + 2e-3 * gaussian_vector(rng)).normalized();
  g.normal = n_new;
  g.twist_angle = 1e-3 * gauss(rng);
  g.displacement_increment = displacement * gaussian_vector(rng);
  g.rotation_increment = rotation * gaussian_vector(rng);
  g.gap += g.displacement_increment.dot(n_new);
  g.point += 1e-6 * gaussian_vector(rng);
}

/// The same contact seen with the pieces swapped: n, Δd, Δθ and the twist change sign.
ContactGeometry swapped(const ContactGeometry& g) {
  ContactGeometry s = g;
  s.normal = -g.normal;
  s.displacement_increment = -g.displacement_increment;
  s.rotation_increment = -g.rotation_increment;
  s.twist_angle = -g.twist_angle;
  s.radius1 = g.radius2;
  s.radius2 = g.radius1;
  return s;
}

/// The same contact after a rigid rotation Q of the whole configuration.
ContactGeometry rotated(const ContactGeometry& g, const Mat3& q) {
  ContactGeometry r = g;
  r.normal = q * g.normal;
  r.point = q * g.point;
  r.displacement_increment = q * g.displacement_increment;
  r.rotation_increment = q * g.rotation_increment;
  return r;
}

bool close(const Vec3& a, const Vec3& b, double scale) { return (a - b).norm() <= 1e-9 * (scale + b.norm()); }

}  // namespace

#define CONTACT_LAWS Linear, LinearParallelBond, SoftBond

TEST_CASE_TEMPLATE("contract: zero force at zero overlap", L, CONTACT_LAWS) {
  const auto p = Sample<L>::params();
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    ContactGeometry g = start_geometry(rng, 0.0);
    EnergyTally tally;
    typename L::State s;
    initialize_unbonded<L>(p, g, s);
    ContactForce f = L::force(p, g, s, kDt, tally);
    CHECK(f.force.norm() == 0.0);
    CHECK(f.moment.norm() == 0.0);
    CHECK(L::strain_energy(p, s) == 0.0);
    CHECK(L::keeps_contact(p, g, s));  // touching
    // Apart, an unbonded contact carries nothing and is given up.
    g.gap = 1e-6;
    f = L::force(p, g, s, kDt, tally);
    CHECK(f.force.norm() == 0.0);
    CHECK_FALSE(L::keeps_contact(p, g, s));
    // A bond installed at any gap is stress free there.
    if constexpr (L::bonded) {
      for (const double gap : {0.0, 1e-6, -1e-6}) {
        g.gap = gap;
        L::initialize(p, g, s);
        CHECK(L::is_bonded(s));
        f = L::force(p, g, s, kDt, tally);
        CHECK(f.moment.norm() == 0.0);
        CHECK(L::keeps_contact(p, g, s));
        if (gap >= 0.0) CHECK(f.force.norm() == 0.0);
        // In overlap the bond is stress free; a linear part in parallel carries the overlap.
        if (gap < 0.0 && std::is_same_v<L, SoftBond>) CHECK(f.force.norm() == 0.0);
      }
    }
    // Nothing moved, so nothing dissipated (a linear part switched on in overlap books its
    // stored energy as an onset term, EnergyTally::transition: not checked here).
    CHECK(tally.slip + tally.dashpot + tally.softening + tally.broken == 0.0);
  }
}

TEST_CASE_TEMPLATE("contract: Newton's third law under i<->j permutation", L, CONTACT_LAWS) {
  const auto p = Sample<L>::params();
  int broke = 0;
  for (int seed = 0; seed < 40; ++seed) {
    std::mt19937_64 rng(100 + seed);
    const double amplitude = 2e-9 * std::pow(10.0, 1.3 * (seed % 4) / 3.0);
    ContactGeometry g = start_geometry(rng, -1e-7);
    typename L::State s, t;
    L::initialize(p, g, s);
    L::initialize(p, swapped(g), t);
    EnergyTally ts, tt;
    for (int k = 0; k < 300; ++k) {
      random_step(rng, g, amplitude, 1e3 * amplitude);
      const ContactForce f = L::force(p, g, s, kDt, ts);
      const ContactForce h = L::force(p, swapped(g), t, kDt, tt);
      REQUIRE((f.force + h.force).norm() <= 1e-12 * (1.0 + f.force.norm()));
      REQUIRE((f.moment + h.moment).norm() <= 1e-12 * (1e-3 + f.moment.norm()));
      REQUIRE(bonded_now<L>(s) == bonded_now<L>(t));
      REQUIRE(L::strain_energy(p, s) == sfrcdem::testing::approx(L::strain_energy(p, t)).epsilon(1e-12));
      REQUIRE(L::keeps_contact(p, g, s) == L::keeps_contact(p, swapped(g), t));
    }
    CHECK(ts.total() == sfrcdem::testing::approx(tt.total()).epsilon(1e-12));
    if (L::bonded && !bonded_now<L>(s)) ++broke;
  }
  if (L::bonded) CHECK(broke > 0);  // the permutation was tested through bond breaks too
}

TEST_CASE_TEMPLATE("contract: objectivity under a rigid rotation of the whole configuration", L, CONTACT_LAWS) {
  const auto p = Sample<L>::params();
  int broke = 0;
  for (int seed = 0; seed < 40; ++seed) {
    std::mt19937_64 rng(500 + seed);
    std::normal_distribution<double> gauss;
    const Eigen::Vector4d c(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    const Mat3 q = Quat(c.normalized()).toRotationMatrix();  // uniformly random rotation
    const double amplitude = 2e-9 * std::pow(10.0, 1.3 * (seed % 4) / 3.0);
    ContactGeometry g = start_geometry(rng, -1e-7);
    typename L::State s, t;
    L::initialize(p, g, s);
    L::initialize(p, rotated(g, q), t);
    EnergyTally ts, tt;
    for (int k = 0; k < 300; ++k) {
      random_step(rng, g, amplitude, 1e3 * amplitude);
      const ContactForce f = L::force(p, g, s, kDt, ts);
      const ContactForce h = L::force(p, rotated(g, q), t, kDt, tt);
      REQUIRE(close(h.force, q * f.force, 1e-3));
      REQUIRE(close(h.moment, q * f.moment, 1e-6));
      REQUIRE(bonded_now<L>(s) == bonded_now<L>(t));
      REQUIRE(L::strain_energy(p, t) == sfrcdem::testing::approx(L::strain_energy(p, s)).epsilon(1e-9).scale(1e-15));
    }
    CHECK(tt.total() == sfrcdem::testing::approx(ts.total()).epsilon(1e-9).scale(1e-15));
    if (L::bonded && !bonded_now<L>(s)) ++broke;
  }
  if (L::bonded) CHECK(broke > 0);
}

/// What a closed load–unload cycle of one contact gave.
struct CycleResult {
  double work = 0.0;      ///< done on the contact by the pieces, trapezoidal [J]
  double scale = 0.0;     ///< Σ|ΔW| over the cycle [J]
  double stored = 0.0;    ///< strain energy at the end [J]
  EnergyTally tally;
  bool broke = false;
};

/// Drives a contact installed at zero gap around a smooth closed path of normal, shear and
/// rotation (as a quasi-static test would impose), forward and back. The gap stays ≤ 0, so the
/// notional surfaces never part and no contact starts or ends.
template <class L>
CycleResult closed_cycle(const typename L::Params& p, std::uint64_t seed, double level) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  ContactGeometry g = start_geometry(rng, 0.0);
  const Vec3 n = g.normal;
  const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  const int n_steps = 400;
  constexpr double two_pi = 6.283185307179586;
  // Each path is a few random harmonics under an envelope sin²(πk/N) that vanishes at both ends;
  // the normal path adds a compression δ0·sin(πk/N), so F_n > 0 inside the path.
  const auto harmonics = [&](double amplitude) {
    std::vector<double> a(4), phase(4);
    for (int m = 0; m < 4; ++m) a[m] = amplitude * gauss(rng), phase[m] = two_pi * gauss(rng);
    return [=](int k) {
      const double envelope = std::pow(std::sin(0.5 * two_pi * k / n_steps), 2);
      double v = 0.0;
      for (int m = 0; m < 4; ++m) v += a[m] * std::sin(two_pi * (m + 1) * k / n_steps + phase[m]);
      return envelope * v;
    };
  };
  const auto wobble = harmonics(1e-7 * level);
  const auto closing = [&](int k) { return 1e-7 * level * std::sin(0.5 * two_pi * k / n_steps) + std::abs(wobble(k)); };
  const auto s1 = harmonics(1e-7 * level), s2 = harmonics(1e-7 * level);
  const auto r1 = harmonics(5e-5 * level), r2 = harmonics(5e-5 * level), r3 = harmonics(5e-5 * level);
  std::vector<Vec3> dd(n_steps), dth(n_steps);
  for (int k = 0; k < n_steps; ++k) {
    dd[k] = (closing(k) - closing(k + 1)) * n + (s1(k + 1) - s1(k)) * t1 + (s2(k + 1) - s2(k)) * t2;
    dth[k] = Vec3(r1(k + 1) - r1(k), r2(k + 1) - r2(k), r3(k + 1) - r3(k));
  }
  typename L::State s;
  L::initialize(p, g, s);
  CycleResult r;
  ContactForce f = L::force(p, g, s, kDt, r.tally);  // a still first step engages the contact
  const auto advance = [&](const Vec3& d, const Vec3& rot, double gap) {
    g.displacement_increment = d;
    g.rotation_increment = rot;
    g.gap = gap;  // not accumulated: round-off must not open the contact at the end
    const ContactForce next = L::force(p, g, s, kDt, r.tally);
    const double dw = -0.5 * (f.force + next.force).dot(d) - 0.5 * (f.moment + next.moment).dot(rot);
    r.work += dw;
    r.scale += std::abs(dw);
    f = next;
  };
  for (int k = 0; k < n_steps; ++k) advance(dd[k], dth[k], -closing(k + 1));
  for (int k = n_steps - 1; k >= 0; --k) advance(-dd[k], -dth[k], -closing(k));  // back to the start
  REQUIRE(g.gap == 0.0);
  r.stored = L::strain_energy(p, s);
  r.broke = L::bonded && !bonded_now<L>(s);
  return r;
}

/// The same law with friction too high to slide: no Coulomb or rolling slip.
template <class L>
typename L::Params without_sliding(typename L::Params p) {
  p.friction = 100.0;
  if constexpr (std::is_same_v<L, SoftBond>) p.bending_friction_multiplier = 1e3;
  return p;
}

TEST_CASE_TEMPLATE("contract: no energy created over a closed load-unload cycle", L, CONTACT_LAWS) {
  // Amplitudes from gentle (elastic) to enough to slide, soften and break; with the sample
  // friction and with friction too high to slide.
  const auto level = [](int seed) { return std::pow(10.0, 1.5 * (seed % 6) / 5.0 - 0.5); };
  int broke = 0, softened = 0, slid = 0;
  double worst = 0.0;
  for (const bool sliding : {true, false}) {
    const auto p = sliding ? Sample<L>::params() : without_sliding<L>(Sample<L>::params());
    for (int seed = 0; seed < 60; ++seed) {
      CAPTURE(sliding);
      CAPTURE(seed);
      const CycleResult r = closed_cycle<L>(p, 900 + seed, level(seed));
      const double residual = r.work - r.stored - r.tally.total();
      CHECK(r.work >= 0.0);
      CHECK(std::abs(residual) <= 1e-9 * r.scale);  // work = stored + dissipated
      // The gap stays ≤ 0 and the still first step engages the springs at zero overlap: no
      // spring started or ended with a force, so the term that closes the balance is exactly 0.
      CHECK(r.tally.transition == 0.0);
      CHECK(r.tally.slip >= 0.0);
      CHECK(r.tally.dashpot >= 0.0);
      CHECK(r.tally.broken >= 0.0);
      CHECK(r.tally.softening >= -1e-12 * r.scale);
      worst = std::max(worst, std::abs(residual) / r.scale);
      broke += r.broke;
      softened += r.tally.softening > 0.0;
      slid += r.tally.slip > 1e-9 * r.scale;
    }
  }
  MESSAGE(L::name, ": worst |work - stored - dissipated| / sum|dW| = ", worst, "; cycles that slid ", slid,
          ", broke ", broke, ", softened ", softened, " (of 120)");
  CHECK(slid > 0);
  if (L::bonded) CHECK(broke > 0);
  if (std::is_same_v<L, SoftBond>) CHECK(softened > 0);
}

TEST_CASE_TEMPLATE("contract: bad parameters are rejected, naming the field", L, CONTACT_LAWS) {
  CHECK_NOTHROW(Sample<L>::params().validate("groups.test."));
  for (const auto& [field, mutate] : Sample<L>::rejected()) {
    CAPTURE(field);
    auto p = Sample<L>::params();
    mutate(p);
    std::string message;
    try {
      p.validate("groups.test.");
    } catch (const InputError& e) {
      message = e.what();
    }
    CAPTURE(message);
    CHECK(message.find("groups.test." + field) != std::string::npos);
  }
}

TEST_CASE_TEMPLATE("contract: parameters go to and from flat JSON through their field table", L, CONTACT_LAWS) {
  const auto p = Sample<L>::params();
  const io::Json j = io::params_to_json(p);
  CHECK(j.size() == std::tuple_size_v<decltype(L::Params::fields())>);
  for (const auto& [key, value] : j.items()) CHECK(value.is_number());  // flat: no nested objects
  const auto q = io::params_from_json<typename L::Params>(j, "groups.test");
  CHECK(io::params_to_json(q) == j);
  if constexpr (L::bonded) {
    CHECK(j.contains("bond_tensile_strength"));
    CHECK(j.contains("friction"));
    io::Json bad = j;
    bad["bond_radius_multiplier"] = -1.0;
    CHECK_THROWS_WITH_AS(io::params_from_json<typename L::Params>(bad, "groups.test"),
                         doctest::Contains("groups.test.bond_radius_multiplier"), InputError);
  }
}

TEST_CASE("contract: a default-constructed bonded parameter set is rejected (no bond stiffness)") {
  CHECK_THROWS_AS(LinearParallelBond::Params{}.validate(), InputError);
  CHECK_THROWS_AS(SoftBond::Params{}.validate(), InputError);
  CHECK_NOTHROW(Linear::Params{}.validate());
}
