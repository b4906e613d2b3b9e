// The crack log in the engine (docs/model.md §6 tests 1 and 3): one event per broken bond, with the
// right mode, contact point, normal, time, particles, bodies and contact group; interfaces of
// a mixed matrix / aggregate / fibre model are told apart.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using contact::LinearParallelBond;
using contact::SoftBond;

namespace {

using sfrcdem::testing::rel;  // purely relative (tests/support/approx.hpp)

constexpr double pi = std::numbers::pi;

/// docs/model.md §2.8 reference bond, linear part off: Ē* = 30 GPa, κ̄ = 2, σc = 5 MPa, c = 10 MPa, φ = 30°.
contact::LinearParallelBondParams reference_bond() {
  contact::LinearParallelBondParams p;
  p.bond_effective_modulus = 30e9;
  p.bond_stiffness_ratio = 2.0;
  p.bond_tensile_strength = 5e6;
  p.bond_cohesion = 10e6;
  p.bond_friction_angle = 30.0;
  return p;
}

/// Contact point x_c and normal of the pair (a, b) as the engine computes them (docs/model.md §0).
std::pair<Vec3, Vec3> contact_point(const core::ParticleStore& p, std::uint32_t a, std::uint32_t b) {
  const Vec3 d = p.position(b) - p.position(a);
  const Vec3 n = d.normalized();
  const double gap = d.norm() - p.radius[a] - p.radius[b];
  return {p.position(a) + (p.radius[a] + 0.5 * gap) * n, n};
}

struct Expected {
  std::uint64_t step = 0;
  double time = 0.0;
  Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ();
  std::uint32_t a = 0, b = 0;
};

}  // namespace

TEST_CASE("k bonded pairs broken at staggered times: exactly k events, modes, points, normals, times") {
  // Five separate pairs (r = 1 mm, 10 mm apart). In each, ball a is held, ball b is given an
  // imposed velocity at its own start step: pairs 0, 2, 4 are pulled along their axis
  // (tension: F = σc A at 3.3e-7 m), pairs 1, 3 are slid across it (shear: c A at 1.3e-6 m).
  // The axes point in different directions so that normals and points are tested.
  using Laws = ContactLaws<contact::Linear, LinearParallelBond>;
  const double r = 1e-3, v = 1e-2, dt = 1e-8;
  const int k = 5;
  const Vec3 axes[k] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 1).normalized(), Vec3(0, 0, 1),
                        Vec3(1, -2, 0.5).normalized()};
  const bool shear[k] = {false, true, false, true, false};
  const std::uint64_t start[k] = {1, 15000, 30000, 45000, 60000};
  core::ParticleStore store;
  for (int m = 0; m < k; ++m) {
    const Vec3 base(0, 0, 10e-3 * m);
    store.add_ball(ball(base, r));
    store.add_ball(ball(base + 2 * r * axes[m], r));
    store.set_fixed(2 * m, true);
    store.set_fixed(2 * m + 1, true);
  }
  core::GroupTable<contact::Linear, LinearParallelBond> table({"matrix"});
  table.set_unbonded<contact::Linear>(0, 0, {});
  table.set_bonded<LinearParallelBond>(0, 0, reference_bond());
  Simulation<Laws, integrator::VelocityVerlet> sim(std::move(store), table, {});
  CHECK(sim.install_bonds(1e-9) == static_cast<std::size_t>(k));  // the pairs are 10 mm apart: no cross bonds

  auto& p = sim.particles();
  std::vector<Expected> expected;
  std::size_t bonds = k;
  for (std::uint64_t s = 1; s <= 80000; ++s) {
    for (int m = 0; m < k; ++m)
      if (s == start[m]) {
        // Shear: perpendicular to the axis, in a fixed direction.
        const Vec3 helper = std::abs(axes[m].x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
        const Vec3 dir = shear[m] ? axes[m].cross(helper).normalized().eval() : axes[m];
        p.set_velocity(2 * m + 1, v * dir);
      }
    sim.step(dt);
    if (sim.bond_count() < bonds) {
      bonds = sim.bond_count();
      // Which pair broke: the one whose contact is no longer bonded; positions are those the
      // break step used (velocity Verlet's second half-kick does not move particles).
      for (int m = 0; m < k; ++m) {
        bool still = false;
        const auto& cl = sim.contacts<LinearParallelBond>();
        for (std::size_t c = 0; c < cl.size(); ++c)
          if (cl.i[c] == static_cast<std::uint32_t>(2 * m) && LinearParallelBond::is_bonded(cl.state[c])) still = true;
        const bool logged = std::any_of(expected.begin(), expected.end(), [&](const Expected& e) { return e.a == 2u * m; });
        if (!still && !logged) {
          const auto [point, normal] = contact_point(p, 2 * m, 2 * m + 1);
          expected.push_back({s, sim.time(), point, normal, static_cast<std::uint32_t>(2 * m),
                              static_cast<std::uint32_t>(2 * m + 1)});
        }
      }
    }
  }
  CHECK(sim.bond_count() == 0);
  REQUIRE(sim.cracks().size() == static_cast<std::size_t>(k));
  REQUIRE(expected.size() == static_cast<std::size_t>(k));
  const double area = pi * r * r, kn = 30e9 / (2 * r), ks = kn / 2;
  for (int m = 0; m < k; ++m) {
    CAPTURE(m);
    const observe::CrackEvent& e = sim.cracks().events()[m];
    const Expected& x = expected[m];
    CHECK(e.particle1 == 2u * m);  // events come in the order the pairs were started
    CHECK(e.particle2 == 2u * m + 1);
    CHECK(e.particle1 == x.a);
    CHECK(e.step == x.step);
    CHECK(e.time == rel(x.time, 1e-12));
    if (m > 0) CHECK(e.time > sim.cracks().events()[m - 1].time);
    CHECK(e.step > start[m]);
    CHECK((e.position - x.point).norm() < 1e-15);
    CHECK((e.normal - x.normal).norm() < 1e-12);
    CHECK(e.normal.dot(axes[m]) == rel(1.0, 1e-6));
    CHECK(e.radius == rel(r));
    CHECK(e.body1 == -1);
    CHECK(e.body2 == -1);
    CHECK(sim.groups().groups()[e.group].name == "matrix-matrix");
    const double elapsed = (static_cast<double>(e.step - start[m]) + 1) * dt;  // the move began in step start[m]
    if (shear[m]) {
      CHECK(e.mode == contact::BreakMode::shear);
      CHECK(e.tau == rel(10e6, 2e-3));  // τ̄c ≈ c: σ_avg ≈ 0
      CHECK(e.strength == rel(e.tau, 2e-3));
      CHECK(v * elapsed == rel(10e6 / ks, 2e-3));  // 1.333e-6 m
      CHECK(e.energy == rel(0.5 * std::pow(10e6 * area, 2) / (ks * area), 5e-3));
    } else {
      CHECK(e.mode == contact::BreakMode::tension);
      CHECK(e.sigma == rel(5e6, 2e-3));
      CHECK(e.strength == 5e6);
      CHECK(v * elapsed == rel(5e6 / kn, 2e-3));  // 3.333e-7 m
      CHECK(e.energy == rel(0.5 * 5e6 * area * 5e6 / kn, 5e-3));  // 2.618e-6 J
    }
  }
  CHECK(sim.cracks().count(0u, contact::BreakMode::tension) == 3);
  CHECK(sim.cracks().count(0u, contact::BreakMode::shear) == 2);
  CHECK(sim.cracks().count("matrix-matrix") == 5);
  MESSAGE("crack times [s]: " << sim.cracks().events()[0].time << ", " << sim.cracks().events()[1].time << ", "
                              << sim.cracks().events()[2].time << ", " << sim.cracks().events()[3].time << ", "
                              << sim.cracks().events()[4].time);
}

TEST_CASE("mixed matrix / aggregate / fibre model: each break is tagged with its interface") {
  // Phases {matrix, aggregate, fiber} with the laws of the study's Table 1. Four bonded pairs,
  // pulled apart one after the other: matrix–matrix, matrix–aggregate (ITZ; the aggregate is a
  // held rigid clump of two pebbles), fibre–matrix (soft bond) and fibre–fibre (a fibre's own
  // bond). Each crack must carry its own group, never matrix–matrix for the interfaces.
  using Laws = ContactLaws<contact::Linear, LinearParallelBond, SoftBond>;
  const std::uint16_t matrix = 0, aggregate = 1, fiber = 2;
  core::GroupTable<contact::Linear, LinearParallelBond, SoftBond> table({"matrix", "aggregate", "fiber"});
  contact::LinearParams friction;
  friction.normal_stiffness = 1e5;
  friction.friction = 0.5;
  contact::LinearParallelBondParams bond = reference_bond();
  table.set_unbonded<LinearParallelBond>(matrix, matrix, bond);
  table.set_bonded<LinearParallelBond>(matrix, matrix, bond);
  table.set_unbonded<LinearParallelBond>(matrix, aggregate, bond);
  table.set_bonded<LinearParallelBond>(matrix, aggregate, bond);
  table.set_unbonded<contact::Linear>(aggregate, aggregate, friction);
  contact::SoftBondParams sb;
  sb.normal_stiffness = 1.5e13;
  sb.shear_stiffness = 1e13;
  sb.friction = 0.4;
  sb.bond_tensile_strength = 5e6;
  sb.bond_cohesion = 1e9;
  sb.softening_factor = 3;
  sb.softening_tensile_strength_factor = 0.2;
  table.set_unbonded<SoftBond>(fiber, matrix, sb);
  table.set_bonded<SoftBond>(fiber, matrix, sb);
  table.set_unbonded<contact::Linear>(fiber, aggregate, friction);
  table.set_unbonded<contact::Linear>(fiber, fiber, friction);
  table.set_bonded<LinearParallelBond>(fiber, fiber, bond);
  table.require_complete();

  const double r = 1e-3;
  core::ParticleStore store;
  // Particles 0, 1: a held aggregate clump (two pebbles along y).
  const std::vector<core::Pebble> pebbles = {{Vec3(0, 0, 0), r}, {Vec3(0, 1.5 * r, 0), r}};
  const core::ClumpTemplate rock = core::make_clump_template(pebbles, 2700);
  store.add_clump(rock, rock.properties.centroid + Vec3(0, 0, 10e-3), Quat::Identity(), aggregate, Vec3::Zero(),
                  Vec3::Zero(), 1.0, true);
  auto add = [&](Vec3 x, std::uint16_t phase) {  // all velocities imposed
    core::BallSpec b = ball(x, r);
    b.phase = phase;
    b.fixed = true;
    return static_cast<std::uint32_t>(store.add_ball(b));
  };
  struct Pair {
    std::uint32_t a, b;  // b moves along +x
    std::string group;
    std::uint16_t phase_a, phase_b;
    contact::BreakMode mode;
  };
  std::vector<Pair> pairs;
  {
    const std::uint32_t a = add(Vec3(0, 0, 0), matrix), b = add(Vec3(2 * r, 0, 0), matrix);
    pairs.push_back({a, b, "matrix-matrix", matrix, matrix, contact::BreakMode::tension});
  }
  {
    // A matrix ball touching pebble 0 of the clump (particle 0) on its +x side.
    const Vec3 pebble = store.position(0);
    const std::uint32_t b = add(pebble + Vec3(2 * r, 0, 0), matrix);
    pairs.push_back({0, b, "matrix-aggregate", aggregate, matrix, contact::BreakMode::tension});
  }
  {
    const std::uint32_t a = add(Vec3(0, 0, 20e-3), fiber), b = add(Vec3(2 * r, 0, 20e-3), matrix);
    pairs.push_back({a, b, "fiber-matrix", fiber, matrix, contact::BreakMode::softening_exhausted});
  }
  {
    const std::uint32_t a = add(Vec3(0, 0, 30e-3), fiber), b = add(Vec3(2 * r, 0, 30e-3), fiber);
    pairs.push_back({a, b, "fiber-fiber", fiber, fiber, contact::BreakMode::tension});
  }
  Simulation<Laws, integrator::VelocityVerlet> sim(std::move(store), table, {});
  CHECK(sim.install_bonds(1e-9) == 4);  // the two pebbles of the clump never bond (same body)
  const double v = 1e-2, dt = 1e-8;
  auto& p = sim.particles();
  for (std::size_t m = 0; m < pairs.size(); ++m) {
    for (std::uint64_t s = 0; s < 15000; ++s) {
      if (s == 0) p.set_velocity(pairs[m].b, Vec3(v, 0, 0));
      sim.step(dt);
    }
    CHECK(sim.cracks().size() == m + 1);
  }
  REQUIRE(sim.cracks().size() == pairs.size());
  for (std::size_t m = 0; m < pairs.size(); ++m) {
    CAPTURE(m);
    const observe::CrackEvent& e = sim.cracks().events()[m];
    CHECK(e.particle1 == std::min(pairs[m].a, pairs[m].b));
    CHECK(e.particle2 == std::max(pairs[m].a, pairs[m].b));
    CHECK(sim.groups().groups()[e.group].name == pairs[m].group);
    CHECK(e.mode == pairs[m].mode);
    CHECK(((e.phase1 == pairs[m].phase_a && e.phase2 == pairs[m].phase_b) ||
           (e.phase1 == pairs[m].phase_b && e.phase2 == pairs[m].phase_a)));
    CHECK(sim.cracks().count(pairs[m].group) == 1);
    if (m > 0) CHECK(e.time > sim.cracks().events()[m - 1].time);
  }
  // The ITZ crack names the aggregate clump as a body; the others are free balls.
  const observe::CrackEvent& itz = sim.cracks().events()[1];
  CHECK(itz.body1 == 0);
  CHECK(itz.body2 == -1);
  CHECK(sim.cracks().events()[0].body1 == -1);
  CHECK(sim.cracks().count("matrix-matrix") == 1);  // the interfaces were not counted as matrix cracks
  CHECK(sim.cracks().count("aggregate-aggregate") == 0);
  CHECK(sim.cracks().count("fiber-aggregate") == 0);
  CHECK(sim.cracks().group_names().size() == 6);
}
