// Bonded structures in the engine against closed-form answers (docs/model.md §2.8 tests 5–7 and
// §3.6 tests 2, 5; docs/study.md §5.1): a bonded-chain cantilever, a fibre in direct tension, a
// simple-cubic bonded lattice, and a soft-bonded fibre–matrix pair pulled apart then slid.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "support/scenes.hpp"

using namespace sfrcdem;
using namespace sfrcdem::testing;
using contact::LinearParallelBond;
using contact::SoftBond;

namespace {

using sfrcdem::testing::rel;  // purely relative (tests/support/approx.hpp)

using Laws = ContactLaws<contact::Linear, LinearParallelBond>;
using Table = core::GroupTable<contact::Linear, LinearParallelBond>;
using QuasiStatic = Simulation<Laws, integrator::CentralDifference, boundary::PointLoads>;
constexpr double pi = std::numbers::pi;

/// Bond only (linear part off), Ē* = 30 GPa, κ̄ = 2, λ = 1, strengths out of reach.
contact::LinearParallelBondParams elastic_bond(double bond_modulus = 30e9, double kappa = 2.0) {
  contact::LinearParallelBondParams p;
  p.normal_stiffness = 0.0;
  p.shear_stiffness = 0.0;
  p.bond_effective_modulus = bond_modulus;
  p.bond_stiffness_ratio = kappa;
  p.bond_tensile_strength = 1e15;
  p.bond_cohesion = 1e15;
  return p;
}

/// One phase; unbonded contacts are linear with `unbonded` (kn = ks = 0 by default: off).
Table one_phase_table(const contact::LinearParallelBondParams& bond, const contact::LinearParams& unbonded = {}) {
  Table t({"matrix"});
  t.set_unbonded<contact::Linear>(0, 0, unbonded);
  t.set_bonded<LinearParallelBond>(0, 0, bond);
  return t;
}

/// Largest |F| and |M| over the free particles (the unbalanced force of the last step).
template <class Sim>
std::pair<double, double> unbalanced(const Sim& sim) {
  const auto& p = sim.particles();
  double f = 0.0, m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i] != core::kFree) continue;
    f = std::max(f, p.force(i).norm());
    m = std::max(m, p.torque(i).norm());
  }
  return {f, m};
}

/// Steps until the unbalanced force is below `force_tol` and the torque below `torque_tol`
/// (checked every 100 steps); returns the steps taken. `each` runs after every step.
template <class Sim, class Each>
std::size_t relax(Sim& sim, double dt, double force_tol, double torque_tol, std::size_t max_steps, Each&& each) {
  for (std::size_t s = 1; s <= max_steps; ++s) {
    sim.step(dt);
    each();
    if (s % 100 == 0) {
      const auto [f, m] = unbalanced(sim);
      if (f < force_tol && m < torque_tol) return s;
    }
  }
  return max_steps;
}

}  // namespace

// ---- cantilever --------------------------------------------------------------------------

TEST_CASE("bonded-chain cantilever: tip deflection, rotation and bond moments match the discrete beam") {
  // docs/model.md §2.8.5: N = 10 bonds, 11 balls r = 1 mm on the x axis, ball 0 clamped, P = 1 N.
  const int N = 10;
  const double r = 1e-3, P = 1.0, E_bond = 30e9, kappa = 2.0;
  const double area = pi * r * r, inertia = pi * std::pow(r, 4) / 4;
  const double kn = E_bond / (2 * r), ks = kn / kappa;
  const double bending = P * r * r * N * (4.0 * N * N - 1) / (3 * kn * inertia);
  const double shear = N * P / (ks * area);
  const double exact = bending + shear;                                      // 1.13318e-4 m
  const double length = 2 * r * N;
  const double euler_bernoulli = P * std::pow(length, 3) / (3 * E_bond * inertia);  // continuum, 1.13177e-4 m
  CHECK(exact == rel(1.13318e-4, 1e-4));
  CHECK(euler_bernoulli == rel(1.13177e-4, 1e-4));

  auto build = [&] {
    core::ParticleStore store;
    for (int i = 0; i <= N; ++i) store.add_ball(ball({2 * r * i, 0, 0}, r, 7800));
    store.set_fixed(0, true);  // clamped: translation and rotation
    QuasiStatic sim(std::move(store), one_phase_table(elastic_bond(E_bond, kappa)), integrator::CentralDifference(0.7),
                    boundary::PointLoads{});
    for (std::uint32_t i = 0; i < N; ++i) sim.install_bond(i, i + 1);
    REQUIRE(sim.bond_count() == N);
    return sim;
  };

  SUBCASE("transverse tip load") {
    QuasiStatic sim = build();
    const double dt = 0.5 * sim.critical_time_step().critical;  // the rotation of the middle balls limits it
    sim.boundary<0>().set(N, Vec3(0, P, 0));
    double tip_rotation = 0.0;  // ∫ω_z dt of the tip ball (balls carry no orientation)
    const std::size_t steps =
        relax(sim, dt, 1e-7 * P, 1e-7 * P * r, 2'000'000, [&] { tip_rotation += sim.particles().wz[N] * dt; });
    CHECK(steps < 2'000'000);
    const double tip = sim.particles().y[N];
    MESSAGE("cantilever: tip deflection " << tip << " m (exact discrete " << exact << ", Euler-Bernoulli "
                                          << euler_bernoulli << "), tip rotation " << tip_rotation
                                          << " rad, steps " << steps);
    CHECK(tip == rel(exact, 0.01));
    CHECK(tip == rel(euler_bernoulli, 0.02));
    CHECK(tip_rotation == rel(P * r * N * N / (kn * inertia), 0.01));  // 8.49e-3 rad
    // Small displacement: the tip moves back only by the second-order shortening ≈ (3/5)·δ²/L.
    CHECK(std::abs(sim.particles().x[N] - 2 * r * N) < 0.01 * tip);
    // Statics of each bond j (between balls j−1 and j): moment P·r·(2N − 2j + 1), shear P.
    const auto& cl = sim.contacts<LinearParallelBond>();
    REQUIRE(cl.size() == static_cast<std::size_t>(N));
    for (std::size_t c = 0; c < cl.size(); ++c) {
      const int j = static_cast<int>(cl.j[c]);
      CHECK(cl.state[c].bond_bending_moment.norm() == rel(P * r * (2 * N - 2 * j + 1), 0.01));
      CHECK(cl.state[c].bond_shear_force.norm() == rel(P, 0.01));
    }
    // Clapeyron: the stored bond energy is half the work of the load; local damping took the
    // rest. The central-difference ledger closes only to O(dt) (half-step kinetic energy,
    // docs/energy.md), hence the looser residual bound.
    const auto e = sim.energy();
    CHECK(e.strain == rel(0.5 * P * tip, 0.01));
    CHECK(e.body_work == rel(P * tip, 0.01));
    CHECK(e.local_damping == rel(0.5 * P * tip, 0.01));
    MESSAGE("cantilever ledger: residual/input " << e.residual() / e.body_work);
    CHECK(std::abs(e.residual()) < 1e-3 * e.body_work);
    // Bonds only: the linear parts have no springs (kn = ks = 0), so whatever starts or ends
    // books exactly 0 (2κ|Δd|² with κ = 0, tests/support/transition_bound.hpp).
    CHECK(e.transition == 0.0);
  }

  SUBCASE("axial tip load") {
    QuasiStatic sim = build();
    const double dt = 0.5 * sim.critical_time_step().critical;
    sim.boundary<0>().set(N, Vec3(P, 0, 0));
    const std::size_t steps = relax(sim, dt, 1e-7 * P, 1e-7 * P * r, 2'000'000, [] {});
    CHECK(steps < 2'000'000);
    const double elongation = sim.particles().x[N] - 2 * r * N;
    MESSAGE("cantilever, axial: elongation " << elongation << " m (exact " << N * P / (kn * area) << "), steps "
                                             << steps);
    CHECK(elongation == rel(N * P / (kn * area), 0.01));  // 2.122e-7 m
    CHECK(std::abs(sim.particles().y[N]) < 1e-6 * elongation);
  }
}

// ---- fibre in direct tension --------------------------------------------------------------

namespace {

/// The steel fibre of docs/study.md §2 (Table 2): linear part E* = 20 GPa, κ = 1.5; bond
/// Ē* = 203 GPa, κ̄ = 1.5, σc = 3500 MPa, c = 3000 MPa, φ = 0.
contact::LinearParallelBondParams fibre_bond() {
  contact::LinearParallelBondParams p;
  p.effective_modulus = 20e9;
  p.stiffness_ratio = 1.5;
  p.bond_effective_modulus = 203e9;
  p.bond_stiffness_ratio = 1.5;
  p.bond_tensile_strength = 3500e6;
  p.bond_cohesion = 3000e6;
  p.bond_friction_angle = 0.0;
  return p;
}

struct FibreResult {
  double modulus = 0.0;         ///< (F/A_nominal)/ε at half the breaking strain [Pa]
  double end_force_balance = 0.0;  ///< |F_left + F_right| / F at that moment [-]
  double peak_force = 0.0;      ///< largest end force before the first crack [N]
  double weak_area = 0.0;       ///< bond area of the weakest bond [m²]
  std::size_t cracks = 0;       ///< cracks when the run ended
  observe::CrackEvent first;
  Vec3 first_contact_point = Vec3::Zero();
  std::string first_group;
  std::size_t fibre_group_cracks = 0;
  std::size_t fibre_tension_cracks = 0;
};

/// A 30-ball fibre (r = 0.5 mm, ρ = 7800) built as a rigid clump, dissolved into balls and
/// bonded neighbour to neighbour; end balls pulled apart at ±v (imposed), the interior
/// relaxed by local damping 0.7 (quasi-static). Ball 0 has radius `first_radius`. After the
/// first crack the ends stop and the run goes on for `after` steps.
FibreResult pull_fibre(double first_radius, double v, std::size_t after) {
  const int n = 30;
  const double r = 0.5e-3, density = 7800;
  std::vector<core::Pebble> pebbles;
  pebbles.push_back({Vec3(r - first_radius, 0, 0), first_radius});  // touching ball 1
  for (int i = 1; i < n; ++i) pebbles.push_back({Vec3(2 * r * i, 0, 0), r});
  const core::ClumpTemplate rigid = core::make_clump_template(pebbles, density);
  core::ParticleStore store;
  store.add_clump(rigid, rigid.properties.centroid, Quat::Identity(), 0);
  Table table({"fiber"});
  contact::LinearParams unbonded;
  unbonded.effective_modulus = 20e9;
  unbonded.stiffness_ratio = 1.5;
  table.set_unbonded<contact::Linear>(0, 0, unbonded);
  table.set_bonded<LinearParallelBond>(0, 0, fibre_bond());
  Simulation<Laws, integrator::CentralDifference> sim(std::move(store), table, integrator::CentralDifference(0.7));
  CHECK(sim.particles().clumps.size() == 1);
  const auto range = sim.dissolve_clump(0, density);
  CHECK(range.first == 0);
  CHECK(range.second == static_cast<std::size_t>(n));
  CHECK(sim.particles().clumps.size() == 0);
  for (std::uint32_t i = 0; i + 1 < n; ++i) sim.install_bond(i, i + 1);
  REQUIRE(sim.bond_count() == static_cast<std::size_t>(n - 1));

  auto& p = sim.particles();
  p.set_fixed(0, true);
  p.set_fixed(n - 1, true);
  p.set_velocity(0, Vec3(-v, 0, 0));
  p.set_velocity(n - 1, Vec3(v, 0, 0));
  const double dt = 0.5 * sim.critical_time_step().critical;
  sim.check_time_step(dt);

  const double area = pi * r * r;
  const double length = p.x[n - 1] - p.x[0];
  const double break_strain = 3500e6 / 203e9;
  FibreResult out;
  out.weak_area = pi * std::pow(std::min(first_radius, r), 2);
  std::size_t steps_after = 0;
  for (std::size_t s = 0; s < 2'000'000 && steps_after < after; ++s) {
    sim.step(dt);
    const double f = -p.fx[n - 1];  // tension carried into the right end ball
    const double strain = (p.x[n - 1] - p.x[0] - length) / length;
    if (sim.cracks().size() == 0) {
      out.peak_force = std::max(out.peak_force, f);
      if (out.modulus == 0.0 && strain > 0.5 * break_strain) {
        out.modulus = f / area / strain;
        out.end_force_balance = std::abs(p.fx[0] + p.fx[n - 1]) / f;
      }
      continue;
    }
    if (steps_after++ == 0) {  // the step of the first crack: the machine stops
      out.first = sim.cracks().events()[0];
      const std::uint32_t a = out.first.particle1, b = out.first.particle2;
      const Vec3 normal = (p.position(b) - p.position(a)).normalized();
      const double gap = (p.position(b) - p.position(a)).norm() - p.radius[a] - p.radius[b];
      out.first_contact_point = p.position(a) + (p.radius[a] + 0.5 * gap) * normal;
      p.set_velocity(0, Vec3::Zero());
      p.set_velocity(n - 1, Vec3::Zero());
    }
  }
  out.cracks = sim.cracks().size();
  if (out.cracks) out.first_group = sim.groups().groups()[out.first.group].name;
  out.fibre_group_cracks = sim.cracks().count("fiber-fiber");
  out.fibre_tension_cracks = sim.cracks().count(0u, contact::BreakMode::tension);  // the only group
  return out;
}

}  // namespace

TEST_CASE("fibre direct tension: apparent modulus is the bond modulus, one tension crack at sigma_c A") {
  const double r = 0.5e-3, area = pi * r * r, v = 0.1;
  SUBCASE("fibre with one end ball 1 % smaller: it breaks there, once") {
    // A perfectly uniform chain under a uniform quasi-static force has no preferred bond: all
    // 29 reach σc on the same step (see the next subcase). A real fibre test breaks at its
    // weakest section; here that is bond 0–1, whose area is 2 % below the others.
    const FibreResult f = pull_fibre(0.99 * r, v, 50'000);
    MESSAGE("fibre: apparent modulus " << f.modulus / 1e9 << " GPa (bond 203 GPa), end forces balance to "
                                       << f.end_force_balance << ", peak force " << f.peak_force << " N = "
                                       << f.peak_force / (3500e6 * f.weak_area) << " sigma_c A_weak = "
                                       << f.peak_force / (3500e6 * area) << " sigma_c A, cracks " << f.cracks);
    // The weak bond changes the series compliance by 0.05 %.
    CHECK(f.modulus == rel(203e9, 0.02));
    CHECK(f.modulus == rel(203e9, 0.002));
    CHECK(f.end_force_balance < 1e-3);
    CHECK(f.peak_force == rel(3500e6 * area, 0.025));
    CHECK(f.peak_force == rel(3500e6 * f.weak_area, 0.002));
    CHECK(f.cracks == 1);
    CHECK(f.fibre_group_cracks == 1);
    CHECK(f.first_group == "fiber-fiber");
    CHECK(f.first.mode == contact::BreakMode::tension);
    CHECK(f.first.particle1 == 0);
    CHECK(f.first.particle2 == 1);
    CHECK(f.first.radius == rel(0.99 * r));
    CHECK((f.first.position - f.first_contact_point).norm() < 1e-12);
    CHECK(f.first.sigma == rel(3500e6, 1e-3));
    CHECK(f.first.strength == 3500e6);
  }
  SUBCASE("uniform fibre: first crack at sigma_c A, all cracks tensile in the fibre group") {
    const FibreResult f = pull_fibre(r, v, 5'000);
    MESSAGE("uniform fibre: apparent modulus " << f.modulus / 1e9 << " GPa, peak " << f.peak_force / (3500e6 * area)
                                               << " sigma_c A, cracks " << f.cracks << " (all bonds equally loaded)");
    CHECK(f.modulus == rel(203e9, 0.002));
    CHECK(f.peak_force == rel(3500e6 * area, 0.002));
    CHECK(f.cracks >= 1);
    CHECK(f.fibre_group_cracks == f.cracks);
    CHECK(f.fibre_tension_cracks == f.cracks);
    CHECK(f.first.mode == contact::BreakMode::tension);
  }
}

// ---- simple-cubic lattice -----------------------------------------------------------------

TEST_CASE("simple-cubic bonded lattice: E = (pi/4) Ebar* in tension, (pi/4)(Ebar* + E*) in compression, nu = 0") {
  // docs/model.md §2.8.6: 5 × 5 × 8 balls r = 1 mm at spacing 2r, bonds on the 495 lattice
  // neighbours, bottom layer clamped, a force F on each top ball. Each column is a chain: every
  // bond carries F and stretches F/(k̄n A), so E = k̄n A/(2r) = (π/4)Ē*; the lateral bonds carry
  // nothing, so ν = 0.
  const int nx = 5, ny = 5, nz = 8;
  const double r = 1e-3, E_bond = 30e9, E_linear = 10e9, F = 1.0;
  auto run = [&](double force, double linear_modulus, double& modulus, double& poisson) {
    core::ParticleStore store;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) store.add_ball(ball(2 * r * Vec3(i, j, k), r, 2500));
    auto index = [&](int i, int j, int k) { return static_cast<std::uint32_t>((k * ny + j) * nx + i); };
    contact::LinearParallelBondParams bond = elastic_bond(E_bond, 2.0);
    contact::LinearParams unbonded;
    if (linear_modulus > 0) {
      bond.effective_modulus = unbonded.effective_modulus = linear_modulus;
      bond.stiffness_ratio = unbonded.stiffness_ratio = 2.0;
    }
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) store.set_fixed(index(i, j, 0), true);
    QuasiStatic sim(std::move(store), one_phase_table(bond, unbonded), integrator::CentralDifference(0.7),
                    boundary::PointLoads{});
    const std::size_t bonds = sim.install_bonds(1e-6 * r);
    CHECK(bonds == static_cast<std::size_t>(nx * ny * (nz - 1) + 2 * (nx - 1) * ny * nz));  // 495
    CHECK(sim.bond_count() == bonds);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) sim.boundary<0>().set(index(i, j, nz - 1), Vec3(0, 0, force));
    const double dt = 0.5 * sim.critical_time_step().critical;
    const std::size_t steps = relax(sim, dt, 1e-7 * std::abs(force), 1e-7 * std::abs(force) * r, 1'000'000, [] {});
    CHECK(steps < 1'000'000);
    const auto& p = sim.particles();
    // Axial strain between layers 1 and nz−1 (away from the clamp), averaged over the columns;
    // lateral strain of the mid layer from its x and y extents.
    double dz = 0.0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) dz += p.z[index(i, j, nz - 1)] - p.z[index(i, j, 1)];
    dz /= nx * ny;
    const double axial = (dz - 2 * r * (nz - 2)) / (2 * r * (nz - 2));
    const int mid = nz / 2;
    double lateral = 0.0;
    for (int j = 0; j < ny; ++j) lateral += (p.x[index(nx - 1, j, mid)] - p.x[index(0, j, mid)]) / (2 * r * (nx - 1)) - 1;
    for (int i = 0; i < nx; ++i) lateral += (p.y[index(i, ny - 1, mid)] - p.y[index(i, 0, mid)]) / (2 * r * (ny - 1)) - 1;
    lateral /= nx + ny;
    const double stress = force / (4 * r * r);
    modulus = stress / axial;
    poisson = -lateral / axial;
    MESSAGE("lattice, F = " << force << " N per top ball: E = " << modulus / 1e9 << " GPa, nu = " << poisson
                            << ", steps " << steps);
  };
  double modulus = 0, poisson = 1;
  run(F, 0.0, modulus, poisson);
  CHECK(modulus == rel(pi / 4 * E_bond, 0.01));
  CHECK(std::abs(poisson) < 1e-3);
  // In compression the touching balls' linear springs (k = A E*/L) act in parallel with the bonds.
  run(-F, E_linear, modulus, poisson);
  CHECK(modulus == rel(pi / 4 * (E_bond + E_linear), 0.01));
  CHECK(std::abs(poisson) < 1e-3);
  // In tension the linear parts open and only the bonds carry the load.
  run(F, E_linear, modulus, poisson);
  CHECK(modulus == rel(pi / 4 * E_bond, 0.01));
}

// ---- soft bond ----------------------------------------------------------------------------

TEST_CASE("soft-bonded fibre-matrix pair: softening envelope, removal at u_crit, then Coulomb sliding") {
  // docs/model.md §3.6 tests 2 and 5: r = 1 mm, λ = 1, kn = 1.5e13 Pa/m, σc = 5 MPa, ξ = 3, γ = 0.2;
  // μ = 0.4. Both balls have imposed velocities (no inertia). The reference gap (2 µm) keeps
  // the notional surfaces touching beyond u_crit, so the broken contact itself is then
  // pushed back under a normal load and slid.
  using SoftLaws = ContactLaws<contact::Linear, SoftBond>;
  const double r = 1e-3, area = pi * r * r, kn = 1.5e13, ks = 1.0e13, sigma_c = 5e6, xi = 3, gamma = 0.2, mu = 0.4;
  const double u_t = sigma_c / kn, u_crit = u_t * (1 + xi * (1 - gamma));  // 3.333e-7 m, 1.1333e-6 m
  contact::SoftBondParams sb;
  sb.normal_stiffness = kn;
  sb.shear_stiffness = ks;
  sb.friction = mu;
  sb.reference_gap = 2e-6;
  sb.bond_tensile_strength = sigma_c;
  sb.bond_cohesion = 1e9;  // no shear failure
  sb.softening_factor = xi;
  sb.softening_tensile_strength_factor = gamma;
  core::GroupTable<contact::Linear, SoftBond> table({"matrix", "fiber"});
  const std::uint16_t matrix = 0, fiber = 1;
  table.set_unbonded<contact::Linear>(matrix, matrix, {});
  table.set_unbonded<contact::Linear>(fiber, fiber, {});
  table.set_unbonded<SoftBond>(fiber, matrix, sb);
  table.set_bonded<SoftBond>(fiber, matrix, sb);

  core::ParticleStore store;
  core::BallSpec f = ball({0, 0, 0}, r, 7800), m = ball({2 * r, 0, 0}, r, 3000);
  f.phase = fiber, m.phase = matrix;
  f.fixed = m.fixed = true;
  store.add_ball(f);
  store.add_ball(m);
  Simulation<SoftLaws, integrator::VelocityVerlet> sim(std::move(store), table, {});
  sim.install_bond(0, 1);
  REQUIRE(sim.bond_count() == 1);
  auto& p = sim.particles();
  const double v = 1e-2, dt = 1e-8;  // 1e-10 m per step: u_crit in 11 333 steps
  p.set_velocity(1, Vec3(v, 0, 0));

  // Pull to removal, recording the force–elongation curve.
  std::vector<std::pair<double, double>> curve;  // (u, F), F tension positive
  double peak = 0, u_peak = 0, u_removed = 0, force_before_removal = 0, work_at_removal = 0;
  for (int s = 0; s < 20000; ++s) {
    sim.step(dt);
    const double u = p.x[1] - 2 * r, force = -p.fx[1];
    if (sim.bond_count() == 0) {
      u_removed = u;
      work_at_removal = sim.energy().boundary_work;
      CHECK(std::abs(force) < 1e-12);  // removed apart (in tension): the broken contact carries nothing
      break;
    }
    curve.emplace_back(u, force);
    force_before_removal = force;
    if (force > peak) peak = force, u_peak = u;
  }
  MESSAGE("soft bond: peak " << peak << " N at u = " << u_peak << " m, removed at u = " << u_removed
                             << " m with last force " << force_before_removal << " N, work " << work_at_removal << " J");
  CHECK(peak == rel(sigma_c * area, 1e-3));  // 15.708 N
  CHECK(u_peak == rel(u_t, 1e-3));
  CHECK(u_removed == rel(u_crit, 1e-3));
  CHECK(force_before_removal == rel(gamma * sigma_c * area, 1e-2));  // 3.1416 N
  // The softening branch: σ_env(u) = σc − (kn/ξ)(u − u_t), slope −kn A/ξ = −1.571e7 N/m.
  int checked = 0;
  double worst_branch = 0.0;  // largest relative departure from the envelope along the branch
  for (const auto& [u, force] : curve) {
    if (u < 1.05 * u_t || u > 0.98 * u_crit) continue;
    worst_branch = std::max(worst_branch, std::abs(force / (area * (sigma_c - kn / xi * (u - u_t))) - 1));
    ++checked;
  }
  MESSAGE("soft bond: softening branch within " << worst_branch << " of the envelope over " << checked << " steps");
  CHECK(checked > 5000);
  CHECK(worst_branch < 1e-6);
  const double work = area * 0.5 * sigma_c * u_t * (1 + xi * (1 - gamma * gamma));  // 1.0158e-5 J
  CHECK(work_at_removal == rel(work, 2e-3));
  {
    const auto e = sim.energy();
    CHECK(e.softening + e.broken == rel(work_at_removal, 1e-9));
    CHECK(e.broken == rel(0.5 * gamma * sigma_c * u_crit * area, 2e-3));  // 1.78e-6 J
    CHECK(std::abs(e.residual()) < 1e-9 * work);
    // Bonded to removal, and removed within g_r: the springs are handed over engaged (booked
    // as `broken`), so no spring started or ended.
    CHECK(e.transition == 0.0);
  }
  REQUIRE(sim.cracks().size() == 1);
  const observe::CrackEvent& crack = sim.cracks().events()[0];
  CHECK(crack.mode == contact::BreakMode::softening_exhausted);
  CHECK(sim.groups().groups()[crack.group].name == "fiber-matrix");
  CHECK(sim.cracks().count("fiber-matrix") == 1);
  CHECK(sim.cracks().count(crack.group, contact::BreakMode::softening_exhausted) == 1);
  CHECK(crack.phase1 == fiber);
  CHECK(crack.phase2 == matrix);
  CHECK(crack.strength == rel(gamma * sigma_c));
  REQUIRE(sim.contacts<SoftBond>().size() == 1);  // the broken contact, still within g_r

  // Push back by 3e-7 m past the removal point: the broken contact (incremental since it was
  // bonded) builds Fn = kn A·3e-7 = 14.1 N. Then slide along y by 1.5 µm.
  p.set_velocity(1, Vec3(-v, 0, 0));
  const double x_removed = p.x[1];
  while (p.x[1] > x_removed - 3e-7) sim.step(dt);
  p.set_velocity(1, Vec3(0, v, 0));
  const double slip_before = sim.energy().slip;
  double fn_min = 1e300, fn_max = 0, worst_ratio_error = 0, slid = 0, slip_expected = 0;
  bool sliding = false;
  for (int s = 0; s < 15000; ++s) {
    sim.step(dt);
    const Vec3 n = (p.position(1) - p.position(0)).normalized();
    const Vec3 force = p.force(1);  // on the matrix ball, from the fibre
    const double fn = force.dot(n);  // compressive positive
    const double ft = (force - fn * n).norm();
    fn_min = std::min(fn_min, fn), fn_max = std::max(fn_max, fn);
    sliding = sim.contacts<SoftBond>().state[0].linear.slipping;
    if (sliding) {
      worst_ratio_error = std::max(worst_ratio_error, std::abs(ft / fn - mu));
      slip_expected += mu * fn * v * dt;
      slid += v * dt;
    }
  }
  const double slip = sim.energy().slip - slip_before;
  MESSAGE("soft bond, sliding: Fn in [" << fn_min << ", " << fn_max << "] N, |Ft/Fn - mu| <= " << worst_ratio_error
                                        << ", slid " << slid << " m, E_slip " << slip << " J (mu Fn s = "
                                        << slip_expected << " J)");
  CHECK(sliding);
  CHECK(fn_min == rel(kn * area * 3e-7, 0.01));
  CHECK(fn_max == rel(kn * area * 3e-7, 0.01));
  CHECK(worst_ratio_error < 1e-9);
  CHECK(slid > 1e-6);
  CHECK(slip == rel(slip_expected, 0.005));
  CHECK(sim.cracks().size() == 1);
}
