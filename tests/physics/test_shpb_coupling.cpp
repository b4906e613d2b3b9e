// Bar–DEM coupling through shpb::BarInterface (docs/shpb.md §6, §8; docs/targets.md §3.7):
// momentum and energy cross the platen without loss, and small DEM systems between platens
// reproduce their analytic bar-end responses.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <sfrcdem/shpb/bar_interface.hpp>
#include <sfrcdem/engine.hpp>
#include <sfrcdem/shpb/split_hopkinson_bar.hpp>

#include "support/approx.hpp"
#include "support/scenes.hpp"
#include "support/transition_bound.hpp"

using namespace sfrcdem;
using namespace sfrcdem::shpb;
using sfrcdem::testing::approx;
using sfrcdem::testing::ball;
using sfrcdem::testing::linear_table;
using Platen = shpb::BarInterface<contact::Linear>;
using PairSim = Simulation<ContactLaws<contact::Linear>, integrator::VelocityVerlet, Platen, Platen>;
using OneSim = Simulation<ContactLaws<contact::Linear>, integrator::VelocityVerlet, Platen>;

namespace {
/// A steel bar whose cells make Δt Courant `courant` < 1: room for the platen's stiffness on
/// the end node (at Courant 1 any end stiffness makes an end-localised mode grow; docs/shpb.md §8).
BarParams steel_bar(double length, double dt, double diameter = 0.02, double courant = 0.99) {
  BarParams p{210e9, 7850.0, diameter, length, 1.0};
  p.cell_size = length / std::floor(length / (p.wave_speed() * dt / courant));
  return p;
}

/// A platen contact that is a plain normal spring k [N/m]: no shear, friction or damping.
contact::LinearParams spring(double k) {
  contact::LinearParams p;
  p.normal_stiffness = k;
  p.shear_stiffness = 0.0;
  return p;
}
}  // namespace

TEST_CASE("a ball squeezed between two bars acts as the spring k/2 between the bar ends; momentum and energy pass") {
  // Incident bar → platen → spring k → light ball → spring k → platen → transmitted bar. With
  // the ball's own period (2π√(m/2k) = 0.8 µs) far below the pulse's, the ball is a massless
  // node and the two springs in series are k/2 between the ends: the BarSystem's spring
  // interface, evaluated inside the bar line every step, is the exact reference.
  const double k = 1e9, r = 2e-3, dt = 5e-8;
  const HalfSinePulse pulse{2e-4, 100e-6, 0.0};
  const double t_end = 600e-6;
  const BarParams pi = steel_bar(1.0, dt), pt = steel_bar(1.0, dt);

  BarSystem ref;
  ref.add_bar(Bar(pi, "incident"));
  ref.add_bar(Bar(pt, "transmitted"), {InterfaceKind::spring, 0.5 * k, 0.0});
  apply_pulse(ref.bar(0), End::left, pulse);
  ref.bar(1).set_quiet(End::right);
  const int ref_gi = ref.bar(0).add_mid_gauge(), ref_gt = ref.bar(1).add_mid_gauge();
  ref.set_time_step(dt);
  ref.run_until(t_end);

  Bar inc(pi, "incident"), tra(pt, "transmitted");
  apply_pulse(inc, End::left, pulse);
  tra.set_quiet(End::right);
  const int gi = inc.add_mid_gauge(), gt = tra.add_mid_gauge();
  core::ParticleStore store;
  store.add_ball(ball({r, 0, 0}, r, 1000.0));
  PairSim sim(std::move(store), linear_table(contact::LinearParams{}), {}, Platen(spring(k), "incident_platen"),
              Platen(spring(k), "transmitted_platen"));
  auto& p1 = sim.boundary<0>();
  auto& p2 = sim.boundary<1>();
  p1.attach(inc, End::right, Vec3::Zero(), Vec3::UnitX());
  p2.attach(tra, End::left, Vec3(2 * r, 0, 0), Vec3::UnitX());
  CHECK(p1.plane().normal.x() == 1.0);
  CHECK(p2.plane().normal.x() == -1.0);
  testing::EngineOnsetCount onsets;  // the ball touching and leaving the platens: they bound E_transition
  const auto observe = [&] {
    onsets.platen(p1, sim.particles());
    onsets.platen(p2, sim.particles());
    onsets.end_observation(sim.particles(), dt);
  };
  observe();
  double source_impulse = 0.0, quiet_impulse = 0.0, worst_identity = 0.0;
  while (inc.time() < t_end - 0.5 * dt) {
    inc.step(dt);
    tra.step(dt);
    source_impulse += dt * inc.end_force(End::left);
    quiet_impulse += dt * tra.end_force(End::right);
    sim.step(dt);
    observe();
    for (const Platen* pl : {&p1, &p2})
      worst_identity = std::max(worst_identity, std::abs(pl->work() + pl->bar_end_work() + pl->pending_bar_work()));
  }
  const auto& hr_i = ref.bar(0).gauge(ref_gi).history();
  const auto& hr_t = ref.bar(1).gauge(ref_gt).history();
  const auto& hi = inc.gauge(gi).history();
  const auto& ht = tra.gauge(gt).history();
  REQUIRE(hi.size() == hr_i.size());
  double peak = 0.0, worst_t = 0.0, worst_r = 0.0;
  for (std::size_t n = 0; n < hi.size(); ++n) peak = std::max(peak, std::abs(hr_t.strain[n]));
  for (std::size_t n = 0; n < hi.size(); ++n) {
    worst_t = std::max(worst_t, std::abs(ht.strain[n] - hr_t.strain[n]));
    worst_r = std::max(worst_r, std::abs(hi.strain[n] - hr_i.strain[n]));
  }
  const double source = inc.end_work(End::left);
  const auto e = sim.energy();
  // The half step of the current platen force the bars book next (bar_interface.hpp) counts
  // with the bars: the ball is squeezed again at t_end by the pulse reflected at the free end.
  const double pending = p1.pending_bar_work() + p2.pending_bar_work();
  const double total = inc.energy() + tra.energy() + pending + tra.dashpot_dissipation(End::right) + e.kinetic +
                       e.strain + e.dissipated();
  const double momentum = inc.momentum() + tra.momentum() + sim.particles().mass[0] * sim.particles().vx[0];
  std::printf("ball between bars: transmitted %.3e of peak %.4e from the k/2 reference, incident gauge %.3e; "
              "platen work identity %.2e J; energy: pulse %.6e J, closure %.2e; momentum closure %.2e of %.4e N s\n",
              worst_t / peak, peak, worst_r / peak, worst_identity, source, (source - total) / source,
              (momentum - source_impulse - quiet_impulse) / source_impulse, source_impulse);
  CHECK(peak > 0.2 * pulse.amplitude);  // the spring is stiff enough to pass most of the pulse
  CHECK(worst_t <= 1e-3 * peak);
  CHECK(worst_r <= 1e-3 * peak);
  CHECK(worst_identity <= 1e-12 * source);
  CHECK(std::abs(source - total) <= 1e-6 * source);
  CHECK(std::abs(momentum - source_impulse - quiet_impulse) <= 1e-6 * source_impulse);
  CHECK(std::abs(e.residual()) <= 1e-6 * source);
  // The term that closes both balances: each onset or release on a platen books at most
  // 2κ|Δd|² (tests/support/transition_bound.hpp); with no contact starting or ending it is 0.
  std::printf("ball between bars: transition %.3e J, bound %.3e J (%d onsets/releases, max |dd| %.3e m)\n",
              e.transition, onsets.bound(), onsets.events(), onsets.largest_increment());
  CHECK(std::abs(e.transition) <= onsets.bound());
}

TEST_CASE("a ball striking a platen on a quiet-ended bar is the rigid striker of docs/targets.md §3.2 (damped oscillator)") {
  // Mass M at V hits the platen on a bar's left end through a spring k; the bar's far end is
  // quiet, so the end is a dashpot Z: s'' + (k/Z) s' + (k/M) s = 0 (RigidStrikerResponse).
  const double v = 10.0, dt = 1e-7;
  for (const double zeta_target : {0.44, 1.5}) {
    // Courant 0.98 keeps the stiffer spring (k/k_cell = 0.03) inside Gershgorin's bound.
    const BarParams bp = steel_bar(0.5, dt, 0.075, 0.98);
    const double mass = 5.0;
    const double z = bp.impedance();
    const double k = std::pow(2.0 * z * zeta_target, 2) / mass;
    Bar bar(bp, "bar");
    REQUIRE(dt <= bar.stable_time_step_with_end_stiffness(End::left, k));
    bar.set_quiet(End::right);
    const double r = 0.01;
    core::ParticleStore store;
    store.add_ball(ball({-r, 0, 0}, r, 1000.0, Vec3(v, 0, 0)));
    store.set_mass(0, mass, 0.4 * mass * r * r);
    OneSim sim(std::move(store), linear_table(contact::LinearParams{}), {}, Platen(spring(k), "platen"));
    auto& platen = sim.boundary<0>();
    platen.attach(bar, End::left, Vec3::Zero(), Vec3::UnitX());
    CHECK(platen.plane().normal.x() == -1.0);
    const RigidStrikerResponse exact(mass, v, k, bar.impedance(End::left));
    // Touch at t = 0: the ball starts at zero gap.
    const double duration = std::isfinite(exact.contact_duration()) ? exact.contact_duration() : 12 * mass / z;
    double worst = 0.0, peak = 0.0, impulse = 0.0;
    while (sim.time() < 1.2 * duration) {
      bar.step(dt);
      sim.step(dt);
      const double f = platen.compressive_force();
      impulse += dt * f;
      worst = std::max(worst, std::abs(f - exact.force(sim.time())));
      peak = std::max(peak, f);
    }
    const double rebound = sim.particles().vx[0];
    std::printf("ball striker zeta %.2f (k %.3g N/m, Courant %.4f): force error %.2e of peak %.4g N, impulse %.6f "
                "(exact %.6f), rebound %.4f m/s (exact %.4f)\n",
                exact.damping_ratio(), k, bar.wave_speed() * dt / bar.cell_size(), worst / peak, peak, impulse, exact.impulse(), rebound,
                exact.rebound_velocity());
    CHECK(exact.damping_ratio() == approx(zeta_target).epsilon(1e-12));
    CHECK(worst <= 2e-3 * peak);
    CHECK(impulse == approx(exact.impulse()).epsilon(2e-3));
    // The rebound is 0 for ζ ≥ 1: compare it to 0.2 % of the impact speed.
    CHECK(std::abs(rebound - exact.rebound_velocity()) <= 2e-3 * v);
  }
}

TEST_CASE("a platen with a spring k to a fixed ball: the bar end obeys Z u' + k u = 2 Z v_I(t)") {
  // A half-sine reaches the incident bar's right end, where the platen presses a spring k on a
  // fixed ball. The end velocity is 2v_I − F/Z (free-end doubling minus the reaction's own
  // wave), F = k u: u(t) = ∫ 2 v_I(s) e^{−a(t−s)} ds, a = k/Z, closed form for v_I = V0 sin ωs.
  const double dt = 5e-8, r = 2e-3;
  const BarParams bp = steel_bar(0.6, dt);
  const HalfSinePulse pulse{3e-4, 80e-6, 0.0};
  Bar bar(bp, "incident");
  apply_pulse(bar, End::left, pulse);
  const double z = bar.impedance(End::right), c0 = bar.wave_speed();
  const double k = 2.0 * z / pulse.duration;  // a·T = 2: neither rigid nor free
  core::ParticleStore store;
  store.add_ball(ball({r, 0, 0}, r, 7800.0));
  store.set_fixed(0, true);
  OneSim sim(std::move(store), linear_table(contact::LinearParams{}), {}, Platen(spring(k), "platen"));
  auto& platen = sim.boundary<0>();
  platen.attach(bar, End::right, Vec3::Zero(), Vec3::UnitX());
  const double a = k / z, w = std::numbers::pi / pulse.duration, v0 = c0 * pulse.amplitude;
  const double t_arrival = bar.length() / c0;
  auto exact_u = [&](double t) {
    auto during = [&](double s) {
      return 2.0 * v0 * (a * std::sin(w * s) - w * std::cos(w * s) + w * std::exp(-a * s)) / (a * a + w * w);
    };
    if (t <= 0) return 0.0;
    if (t <= pulse.duration) return during(t);
    return during(pulse.duration) * std::exp(-a * (t - pulse.duration));
  };
  double worst = 0.0, peak = 0.0;
  // Until the reflection from the specimen end, reflected again at the free impact end, returns.
  while (bar.time() < 3.0 * t_arrival - 10 * dt) {
    bar.step(dt);
    sim.step(dt);
    const double f = platen.compressive_force();
    worst = std::max(worst, std::abs(f - k * exact_u(bar.time() - t_arrival)));
    peak = std::max(peak, f);
  }
  const auto e = sim.energy();
  std::printf("platen spring on a fixed ball: force error %.2e of peak %.4g N (a T = %.1f); ledger residual %.2e J, "
              "platen work %.3e J\n",
              worst / peak, peak, a * pulse.duration, e.residual(), platen.work());
  CHECK(worst <= 2e-3 * peak);
  // The pulse's energy is in the bar and the spring (the ball is fixed: no kinetic energy).
  const double source = bar.end_work(End::left);
  CHECK(std::abs(bar.energy() + platen.pending_bar_work() + e.strain - source) <= 1e-9 * source);
  CHECK(std::abs(platen.work() + platen.bar_end_work() + platen.pending_bar_work()) <= 1e-12 * source);
}

TEST_CASE("a bonded block between the bars: the SplitHopkinsonBar energy ledger closes against the pulse energy") {
  // A 3×3×4 simple-cubic bonded block (LinearParallelBond, elastic) with contact dashpots, so
  // the ledger has dissipation; bars, DEM ledger and quiet end must add up to the pulse.
  using Laws = ContactLaws<contact::Linear, contact::LinearParallelBond>;
  using Sim = Simulation<Laws, integrator::VelocityVerlet, Platen, Platen>;
  const double r = 1e-3;
  core::ParticleStore store;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) store.add_ball(ball({(2 * i + 1) * r, (2 * j + 1) * r, (2 * l + 1) * r}, r, 3000.0));
  contact::LinearParallelBondParams bond;
  bond.effective_modulus = 10e9;
  bond.stiffness_ratio = 1.5;
  bond.normal_damping_ratio = 0.2;
  bond.shear_damping_ratio = 0.2;
  bond.bond_effective_modulus = 24e9;
  bond.bond_stiffness_ratio = 1.5;
  bond.bond_tensile_strength = 1e20;
  bond.bond_cohesion = 1e20;
  bond.bond_friction_angle = 45.0;
  core::GroupTable<contact::Linear, contact::LinearParallelBond> groups({"matrix"});
  groups.set_unbonded<contact::Linear>(0, 0, bond);
  groups.set_bonded<contact::LinearParallelBond>(0, 0, bond);
  contact::LinearParams platen_law;
  platen_law.effective_modulus = 10e9;
  platen_law.stiffness_ratio = 1.5;
  platen_law.normal_damping_ratio = 0.2;
  Sim sim(std::move(store), std::move(groups), {}, Platen(platen_law, "incident_platen"),
          Platen(platen_law, "transmitted_platen"));
  REQUIRE(sim.install_bonds(1e-9 * r) == 3 * 9 + 2 * (2 * 12));  // x, y and z neighbours
  SplitHopkinsonBarParams p;
  p.incident_bar = {210e9, 7850.0, 0.008, 0.8, 1.0};
  p.transmitted_bar = {210e9, 7850.0, 0.008, 0.5, 1.0};
  p.source.pulse = HalfSinePulse{2e-4, 60e-6, 0.0};
  p.specimen_area = 36 * r * r;
  SplitHopkinsonBar<Sim> shpb(p, std::move(sim));
  const double e0 = shpb.energy().residual();
  ShpbRunOptions opt;
  opt.print_warnings = false;
  double worst = 0.0;
  testing::EngineOnsetCount onsets;  // linear parts and platen contacts starting and ending: they bound E_transition
  onsets.observe_shpb<contact::Linear, contact::LinearParallelBond>(shpb);
  const SplitHopkinsonResult res = shpb.run(
      [&](const SplitHopkinsonBar<Sim>& s) {
        const ShpbEnergy e = s.energy();
        worst = std::max(worst, std::abs(e.residual()));
        onsets.observe_shpb<contact::Linear, contact::LinearParallelBond>(s);
      },
      opt);
  const ShpbEnergy e = shpb.energy();
  std::printf("bonded block: pulse %.6e J, bars %.4e, quiet end %.4e, specimen %.4e (dashpots %.3e); closure during "
              "the run %.2e, at the end %.2e of the pulse; DEM residual %.2e J; Courant %.5f; DEM %llu of %llu "
              "steps; peak three-wave %.4g MPa\n",
              e.input, e.bars, e.quiet_end, e.specimen, shpb.specimen().energy().dashpot, worst / e.input,
              e.residual() / e.input, e.specimen_residual, shpb.courant_number(),
              static_cast<unsigned long long>(shpb.dem_steps()), static_cast<unsigned long long>(shpb.bar_steps()),
              res.waves.three_wave.peak_stress / 1e6);
  CHECK(e0 == 0.0);
  CHECK(shpb.specimen().energy().dashpot > 0.0);
  CHECK(shpb.dem_steps() < shpb.bar_steps());  // bars alone until the wave arrives and after the window
  CHECK(worst <= 1e-3 * e.input);
  CHECK(std::abs(e.residual()) <= 1e-3 * e.input);
  // The term that closes the DEM ledger: each onset or release books at most 2κ|Δd|²
  // (tests/support/transition_bound.hpp).
  const double transition = shpb.specimen().energy().transition;
  std::printf("bonded block: transition %.3e J, bound %.3e J (%d onsets/releases, max |dd| %.3e m)\n", transition,
              onsets.bound(), onsets.events(), onsets.largest_increment());
  CHECK(std::abs(transition) <= onsets.bound());
  CHECK(shpb.platen_stiffness_usage() <= 1.0);
}
