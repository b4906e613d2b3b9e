// Adding a contact law is one header, one test and one entry in a type list (docs/architecture.md
// §2). Here the "header" is the struct below — a frictionless normal spring,
// F = k·δ along n — and the type list is ContactLaws<Linear, NormalSpring>: the engine, the
// group table, its JSON reader and the energy ledger take the new law without any other change.
// What must hold: a head-on collision of two balls is elastic (kinetic energy back to its
// start, the ledger closed) and its peak force is the harmonic oscillator's k·v·sqrt(m*/k).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>
#include <tuple>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/simulation.hpp"
#include "support/approx.hpp"
#include "support/scenes.hpp"

using namespace sfrcdem;
using sfrcdem::testing::approx;

namespace {

/// A frictionless linear normal spring [N/m]: the smallest complete ContactLaw.
struct NormalSpring {
  static constexpr std::string_view name = "normal_spring";
  static constexpr bool bonded = false;
  struct Params {
    double stiffness = 0.0;  ///< k [N/m]
    static constexpr auto fields() {
      return std::tuple{detail::field("stiffness", &Params::stiffness, detail::Bound::positive, "N/m")};
    }
    void validate(std::string_view context = "") const {
      std::apply([&](const auto&... f) { (detail::check_bound(context, f.name, f.bound, this->*(f.member)), ...); },
                 fields());
    }
  };
  struct State {
    double overlap = 0.0;           ///< δ of the last force call [m]
    Vec3 normal = Vec3::UnitX();    ///< n of the last force call
  };
  static void initialize(const Params&, const contact::ContactGeometry&, State& s) { s = {}; }
  static contact::ContactForce force(const Params& p, const contact::ContactGeometry& g, State& s, double,
                                     contact::EnergyTally&) {
    s.overlap = std::max(0.0, -g.gap);
    s.normal = g.normal;
    return {p.stiffness * s.overlap * g.normal, Vec3::Zero()};  // on piece 2, along n: away from piece 1
  }
  static bool keeps_contact(const Params&, const contact::ContactGeometry& g, const State&) { return g.gap <= 0.0; }
  static void release(const Params&, const contact::ContactGeometry&, const State&, contact::EnergyTally&) {}
  static double strain_energy(const Params& p, const State& s) { return 0.5 * p.stiffness * s.overlap * s.overlap; }
  static contact::ContactStiffness stiffness(const Params& p, const State&) { return {p.stiffness, 0.0, 0.0}; }
  static contact::ContactForce elastic_force(const Params& p, const State& s) {
    return {p.stiffness * s.overlap * s.normal, Vec3::Zero()};
  }
  static void start_at_rest(const Params&, const contact::ContactGeometry&, State&) {}
  static double reference_gap(const Params&) { return 0.0; }
};
static_assert(ContactLaw<NormalSpring>);

using Laws = ContactLaws<contact::Linear, NormalSpring>;  // the one line of a new law set

}  // namespace

TEST_CASE("a new law plugs into the engine, the group table and its JSON reader unchanged") {
  // The table from JSON, naming the new law by its name.
  const auto table = io::group_table_from_json_as<Laws::Groups>(io::Json::parse(R"({
    "phases": ["ball"],
    "groups": [{"phases": ["ball", "ball"], "unbonded": {"law": "normal_spring", "params": {"stiffness": 2.0e5}}}]
  })"));
  CHECK(table.groups().size() == 1);
  CHECK(table.groups()[0].unbonded.law == Laws::index_of<NormalSpring>);
  // And a bad parameter is named with its JSON path.
  CHECK_THROWS_WITH_AS(io::group_table_from_json_as<Laws::Groups>(io::Json::parse(R"({
    "phases": ["ball"],
    "groups": [{"phases": ["ball", "ball"], "unbonded": {"law": "normal_spring", "params": {"stiffness": -1}}}]
  })")), doctest::Contains("stiffness"), InputError);

  const double r = 1e-3, v = 0.2, k = 2.0e5;
  core::ParticleStore store;
  store.add_ball(sfrcdem::testing::ball({0, 0, 0}, r, 2500.0, Vec3(v / 2, 0, 0)));
  store.add_ball(sfrcdem::testing::ball({2 * r + 1e-6, 0, 0}, r, 2500.0, Vec3(-v / 2, 0, 0)));
  const double m = store.mass[0], m_eff = 0.5 * m;
  Simulation<Laws, integrator::VelocityVerlet> sim(std::move(store), table, {});
  const double ke0 = sim.energy().kinetic;
  const double period = 2.0 * std::numbers::pi * std::sqrt(m_eff / k);  // of the contact oscillator
  const double dt = period / 2000.0;
  double peak = 0.0;
  for (int s = 0; s < 4000; ++s) {
    sim.step(dt);
    peak = std::max(peak, std::abs(sim.particles().fx[1]));
  }
  const auto e = sim.energy();
  MESSAGE("peak force " << peak << " N (theory " << k * v * std::sqrt(m_eff / k) << " N), kinetic after/before "
                        << e.kinetic / ke0 << ", residual " << e.residual() / ke0);
  CHECK(sim.contact_count() == 0);                               // they met and parted
  CHECK(sim.particles().vx[1] > 0.99 * v / 2);                   // and bounced back
  CHECK(e.kinetic == approx(ke0).epsilon(1e-5));                 // elastic
  CHECK(peak == approx(k * v * std::sqrt(m_eff / k)).epsilon(1e-3));  // harmonic peak k·v·√(m*/k)
  CHECK(std::abs(e.residual()) < 1e-5 * ke0);                    // the ledger closes
  CHECK(e.transition == 0.0);  // NormalSpring books no onset or release term, and no linear contact formed
}
