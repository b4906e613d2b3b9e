// Unit tests of the SHPB building blocks: bar geometry and time step, gauges, end conditions,
// pulses, strikers, bar lines, and rejected input naming the field.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <cmath>
#include <numbers>

#include "sfrcdem/shpb/bar.hpp"
#include "sfrcdem/shpb/bar_system.hpp"
#include "sfrcdem/shpb/pulse.hpp"
#include "sfrcdem/shpb/striker.hpp"

using namespace sfrcdem::shpb;
using sfrcdem::InputError;

namespace {
// Relative comparison (doctest's default Approx adds an absolute 1.2e-5, too loose for SI
// values like strains of 1e-4 or times of 1e-5 s).
using sfrcdem::testing::approx;  // purely relative (tests/support/approx.hpp)
}  // namespace

namespace {
BarParams steel(double length = 1.0, double cell = 1e-3) { return {210e9, 7850.0, 0.075, length, cell}; }
}  // namespace

TEST_CASE("bad bar input throws InputError naming the field") {
  BarParams p = steel();
  p.youngs_modulus = -2e11;
  CHECK_THROWS_WITH_AS(Bar(p, "incident"), doctest::Contains("incident.youngs_modulus"), InputError);
  p = steel();
  p.density = -1;
  CHECK_THROWS_WITH_AS(Bar(p, "incident"), doctest::Contains("incident.density"), InputError);
  p = steel();
  p.length = -1;
  CHECK_THROWS_WITH_AS(Bar(p, "incident"), doctest::Contains("incident.length"), InputError);
  p = steel();
  p.cell_size = 0;
  CHECK_THROWS_WITH_AS(Bar(p, "incident"), doctest::Contains("incident.cell_size"), InputError);
  p = steel(0.5, 0.6);  // cell larger than the bar
  CHECK_THROWS_WITH_AS(Bar(p, "incident"), doctest::Contains("incident.cell_size must be <= length"), InputError);
  p = steel();
  p.diameter = 0;  // no diameter and no area profile
  CHECK_THROWS_WITH_AS(Bar(p, "incident"), doctest::Contains("incident.diameter"), InputError);
  CHECK_NOTHROW(Bar(p, "incident", [](double) { return 1e-3; }));
  CHECK_THROWS_WITH_AS(Bar(p, "shaped", [](double x) { return x < 0.5 ? 1e-3 : -1.0; }),
                       doctest::Contains("shaped.area(x = "), InputError);

  Bar bar(steel(), "incident");
  // Above the CFL limit c0 Δt/Δx ≤ 1.
  CHECK_THROWS_WITH_AS(bar.set_time_step(1.01 * bar.stable_time_step()), doctest::Contains("incident.time_step"),
                       InputError);
  CHECK_THROWS_WITH_AS(bar.advance(3.5 * bar.stable_time_step(), 3), doctest::Contains("incident.time_step"), InputError);
  CHECK_THROWS_WITH_AS(bar.advance(1e-6, 0), doctest::Contains("incident.substeps"), InputError);
  CHECK_THROWS_WITH_AS(bar.set_dashpot(End::right, -1.0), doctest::Contains("incident.right_end.impedance"), InputError);
  CHECK_THROWS_WITH_AS(bar.set_force(End::left, NAN), doctest::Contains("incident.left_end.force"), InputError);
  CHECK_THROWS_WITH_AS(bar.add_gauge(1.5, "g"), doctest::Contains("gauge g: position"), InputError);
  CHECK_THROWS_WITH_AS(bar.set_time_step(-1.0), doctest::Contains("incident.time_step"), InputError);
}

TEST_CASE("bar geometry, masses and the Courant-1 default step") {
  Bar bar(steel(1.0, 0.3), "bar");  // ⌈1/0.3⌉ = 4 cells of 0.25 m
  CHECK(bar.cell_count() == 4);
  CHECK(bar.cell_size() == approx(0.25));
  CHECK(bar.mass() == approx(7850.0 * std::numbers::pi * 0.075 * 0.075 / 4));
  CHECK(bar.node_mass(0) == approx(0.5 * bar.node_mass(1)));
  CHECK(bar.wave_speed() == approx(std::sqrt(210e9 / 7850.0)));
  CHECK(bar.impedance(End::left) == approx(7850.0 * bar.wave_speed() * std::numbers::pi * 0.075 * 0.075 / 4));
  CHECK(bar.stable_time_step() == approx(0.25 / bar.wave_speed()).epsilon(1e-14));
  CHECK(bar.courant_number() == approx(1.0).epsilon(1e-14));
  // The exact cell count when the length is a multiple of the cell.
  CHECK(Bar(steel(2.0, 1e-3)).cell_count() == 2000);
  // Any area profile keeps Δt = Δx/c0.
  Bar tapered(steel(0.4, 1e-3), "tapered", [](double x) { return 1e-3 * (1 + 4 * x); });
  CHECK(tapered.stable_time_step() == approx(tapered.cell_size() / tapered.wave_speed()).epsilon(1e-12));
  CHECK(tapered.cell_area(0) == approx(1e-3 * (1 + 4 * 0.5e-3)));
  // Matched to a DEM step: Courant 1 at dt_dem/n.
  const double dt_dem = 1e-7;
  const BarParams m = with_courant_one(steel(1.0), dt_dem / 2);
  Bar matched(m);
  CHECK(matched.stable_time_step() == approx(dt_dem / 2).epsilon(1e-12));
  CHECK(matched.length() == approx(1.0).epsilon(m.cell_size));
  CHECK(matched.substeps_for(dt_dem) == 2);
  CHECK(bar.substeps_for(2.5 * bar.stable_time_step()) == 3);
  CHECK(bar.substeps_for(bar.stable_time_step()) == 1);
}

TEST_CASE("gauges read compression-positive strain, interpolated between cell centres") {
  Bar bar(steel(1.0, 0.1), "bar");
  std::vector<double> u(bar.node_count()), v(bar.node_count(), 0.0);
  // u = −ε0 x²: strain ε = 2 ε0 x, linear, so interpolated gauges read it exactly inside.
  for (int i = 0; i < bar.node_count(); ++i) {
    const double x = i * bar.cell_size();
    u[i] = -1e-3 * x * x;
  }
  bar.set_state(u, v);
  CHECK(bar.cell_strain(0) == approx(2e-3 * 0.05));
  CHECK(bar.strain_at(0.37) == approx(2e-3 * 0.37).epsilon(1e-12));
  CHECK(bar.strain_at(0.0) == approx(2e-3 * 0.05));   // end cell within half a cell of the end
  CHECK(bar.strain_at(1.0) == approx(2e-3 * 0.95));
  const int g = bar.add_gauge(0.5, "mid");
  CHECK(bar.gauge(g).name() == "mid");
  CHECK(bar.gauge(g).history().size() == 1);  // records on creation
  CHECK(bar.gauge(g).history().strain[0] == approx(1e-3));
  // Uniform compression: strain energy ½ E A ε² L.
  for (int i = 0; i < bar.node_count(); ++i) u[i] = -1e-4 * i * bar.cell_size();
  bar.set_state(u, v);
  const double a = std::numbers::pi * 0.075 * 0.075 / 4;
  CHECK(bar.strain_energy() == approx(0.5 * 210e9 * a * 1e-8 * 1.0));
  CHECK(bar.end_stress(End::left) == approx(210e9 * 1e-4));
}

TEST_CASE("end conditions report force, velocity and displacement along +x") {
  Bar bar(steel(1.0), "bar");
  bar.set_force(End::right, -2e4);  // a platen pushing the right end in −x
  CHECK(bar.end_kind(End::right) == EndKind::force);
  bar.advance(10 * bar.time_step(), 10);
  CHECK(bar.end_force(End::right) == approx(-2e4));
  CHECK(bar.end_velocity(End::right) == approx(-2e4 / bar.impedance(End::right)).epsilon(1e-12));
  CHECK(bar.end_displacement(End::right) == approx(-2e4 / bar.impedance(End::right) * bar.time()).epsilon(1e-12));
  CHECK(bar.end_position(End::right) == approx(1.0 + bar.end_displacement(End::right)));
  CHECK(bar.energy() == approx(bar.external_work()).epsilon(1e-12));
  bar.set_quiet(End::left);
  CHECK(bar.end_kind(End::left) == EndKind::dashpot);
  CHECK(bar.end_impedance(End::left) == approx(bar.impedance(End::left)));
  bar.set_free(End::right);
  CHECK(bar.end_kind(End::right) == EndKind::free);
  bar.set_velocity(End::right, [](double) { return 0.0; });
  CHECK(bar.end_kind(End::right) == EndKind::velocity);
}

TEST_CASE("pulses: shapes, end times and validation") {
  const HalfSinePulse hs{1e-3, 100e-6, 10e-6};
  CHECK(hs.strain(60e-6) == approx(1e-3));
  CHECK(hs.strain(5e-6) == 0.0);
  CHECK(hs.end_time() == approx(110e-6));
  const TrapezoidPulse tz{2e-4, 10e-6, 20e-6, 10e-6, 0.0};
  CHECK(tz.strain(5e-6) == approx(1e-4));
  CHECK(tz.strain(20e-6) == approx(2e-4));
  CHECK(tz.strain(35e-6) == approx(1e-4));
  CHECK(tz.strain(41e-6) == 0.0);
  const TablePulse tb{{0.0, 1e-5, 2e-5}, {0.0, 1e-3, 0.0}};
  CHECK(tb.strain(5e-6) == approx(5e-4));
  CHECK(pulse_end_time(StrainPulse{tb}) == approx(2e-5));
  CHECK_THROWS_WITH_AS(validate_pulse(StrainPulse{HalfSinePulse{1e-3, -1.0, 0.0}}), doctest::Contains("pulse.duration"),
                       InputError);
  CHECK_THROWS_WITH_AS(validate_pulse(StrainPulse{TablePulse{{0.0, 0.0}, {0.0, 1.0}}}), doctest::Contains("pulse.times[1]"),
                       InputError);
  CHECK_THROWS_WITH_AS(validate_pulse(StrainPulse{TrapezoidPulse{1e-3, 0, 0, 0, 0}}), doctest::Contains("plateau_time"),
                       InputError);
  Bar bar(steel(1.0), "incident");
  CHECK_THROWS_WITH_AS(apply_pulse(bar, End::left, HalfSinePulse{1e-3, 0.0, 0.0}),
                       doctest::Contains("incident.pulse.duration"), InputError);
}

TEST_CASE("strikers: analytic pulses and bad input") {
  const FlatStrikerPulse p = flat_striker_pulse(steel(0.5), steel(2.0), 10.0);
  CHECK(p.strain == approx(10.0 / (2 * std::sqrt(210e9 / 7850.0))));
  CHECK(p.duration == approx(2 * 0.5 / std::sqrt(210e9 / 7850.0)));
  const RigidStrikerResponse under(5.0, 10.0, 5e9, 1.794e5);
  CHECK(under.damping_ratio() < 1);
  CHECK(under.force(0.5 * under.contact_duration()) > 0);
  CHECK(under.force(1.01 * under.contact_duration()) == 0.0);
  CHECK(under.impulse() > 5.0 * 10.0);
  const RigidStrikerResponse over(5.0, 10.0, 1e11, 1.794e5);
  CHECK(over.damping_ratio() > 1);
  CHECK(std::isinf(over.contact_duration()));
  CHECK(over.impulse() == approx(50.0));
  CHECK(std::abs(over.rebound_velocity()) < 1e-12);
  // Numerical check of the impulse integral for the under-damped case.
  double j = 0.0;
  const int n = 200000;
  const double t_end = under.contact_duration(), h = t_end / n;
  for (int k = 0; k < n; ++k) j += h * under.force((k + 0.5) * h);
  CHECK(j == approx(under.impulse()).epsilon(1e-6));
  CHECK_THROWS_WITH_AS(RigidStrikerResponse(-1, 1, 1, 1), doctest::Contains("rigid_striker.mass"), InputError);
  BarSystem line;
  line.add_bar(Bar(steel(1.0), "incident"));
  CHECK_THROWS_WITH_AS(line.set_rigid_striker({1.0, 5.0, -1.0, 0.0}), doctest::Contains("rigid_striker.contact_stiffness"),
                       InputError);
  CHECK_THROWS_WITH_AS(line.add_bar(Bar(steel(1.0), "transmitted"), {InterfaceKind::spring, 0.0, 0.0}),
                       doctest::Contains("interface0.stiffness"), InputError);
  CHECK_THROWS_WITH_AS(make_striker(steel(0.5), NAN), doctest::Contains("striker.impact_velocity"), InputError);
}

TEST_CASE("bar line: placement, stable step with a stiff contact, gap closing") {
  BarSystem line;
  line.add_bar(make_striker(steel(0.2), 5.0));
  line.add_bar(Bar(steel(1.0), "incident"), {InterfaceKind::contact, 0.0, 1e-4});
  CHECK(line.bar(1).origin() == approx(0.2 + 1e-4));
  CHECK(!line.in_contact(0));
  CHECK(line.stable_time_step() == approx(line.bar(1).stable_time_step()));
  // The striker closes the 0.1 mm gap in 20 µs at 5 m/s.
  line.run_until(19e-6);
  CHECK(!line.in_contact(0));
  line.run_until(22e-6);
  CHECK(line.in_contact(0));
  // A rigid striker's stiff spring lowers the step below Δx/c0.
  BarSystem rigid;
  rigid.set_rigid_striker({5.0, 10.0, 1e11, 0.0});
  rigid.add_bar(Bar(steel(1.0), "incident"));
  CHECK(rigid.stable_time_step() < rigid.bar(0).stable_time_step());
  CHECK(rigid.bar(0).end_kind(End::left) == EndKind::coupled);
}
