// docs/targets.md §8 T8 with a DEM specimen: an elastic simple-cubic bonded lattice between the
// FD bars of shpb::SplitHopkinsonBar. Once the specimen is in equilibrium (R < 5 %), the
// three-wave stress from the gauges equals the mean platen force over A_s within 5 %, and R
// falls below 5 % after a few transits of the specimen.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <type_traits>

#include <sfrcdem/engine.hpp>
#include <sfrcdem/shpb/split_hopkinson_bar.hpp>

#include "support/approx.hpp"
#include "support/scenes.hpp"
#include "support/transition_bound.hpp"

using namespace sfrcdem;
using namespace sfrcdem::shpb;
using sfrcdem::testing::approx;
using Platen = shpb::BarInterface<contact::Linear>;
using Laws = ContactLaws<contact::Linear, contact::LinearParallelBond>;
using Sim = Simulation<Laws, integrator::VelocityVerlet, Platen, Platen>;

namespace {

struct Lattice {
  int nx = 10, ny = 6, nz = 6;  ///< balls along the bar axis (x) and across
  double radius = 1e-3;         ///< [m]
  double density = 3000.0;      ///< [kg/m³]
};

contact::LinearParallelBondParams elastic_bond() {
  contact::LinearParallelBondParams p;  // the matrix's moduli (docs/study.md §2), strengths that never fail
  p.effective_modulus = 10e9;
  p.stiffness_ratio = 1.5;
  p.friction = 0.5;
  p.bond_effective_modulus = 24e9;
  p.bond_stiffness_ratio = 1.5;
  p.bond_tensile_strength = 1e20;
  p.bond_cohesion = 1e20;
  p.bond_friction_angle = 45.0;
  return p;
}

Sim lattice_specimen(const Lattice& l) {
  core::ParticleStore store;
  const double s = 2.0 * l.radius;
  for (int i = 0; i < l.nx; ++i)
    for (int j = 0; j < l.ny; ++j)
      for (int k = 0; k < l.nz; ++k)
        store.add_ball(testing::ball({(i + 0.5) * s, (j + 0.5 - 0.5 * l.ny) * s, (k + 0.5 - 0.5 * l.nz) * s}, l.radius,
                                     l.density));
  const contact::LinearParallelBondParams bond = elastic_bond();
  core::GroupTable<contact::Linear, contact::LinearParallelBond> groups({"matrix"});
  groups.set_unbonded<contact::Linear>(0, 0, bond);
  groups.set_bonded<contact::LinearParallelBond>(0, 0, bond);
  contact::LinearParams platen;  // lubricated steel face on the matrix ball: E* 10 GPa, no friction
  platen.effective_modulus = 10e9;
  platen.stiffness_ratio = 1.5;
  Sim sim(std::move(store), std::move(groups), {}, Platen(platen, "incident_platen"),
          Platen(platen, "transmitted_platen"));
  const std::size_t bonds = sim.install_bonds(1e-9 * l.radius);
  REQUIRE(bonds == static_cast<std::size_t>((l.nx - 1) * l.ny * l.nz + l.nx * (l.ny - 1) * l.nz +
                                            l.nx * l.ny * (l.nz - 1)));
  return sim;
}

/// Linear interpolation of a sampled series at t.
double value_at(const std::vector<SpecimenSample>& s, double t, double SpecimenSample::*field) {
  if (t <= s.front().time) return s.front().*field;
  if (t >= s.back().time) return s.back().*field;
  const auto it = std::upper_bound(s.begin(), s.end(), t, [](double v, const SpecimenSample& x) { return v < x.time; });
  const SpecimenSample& b = *it;
  const SpecimenSample& a = *(it - 1);
  const double w = (t - a.time) / (b.time - a.time);
  return a.*field + w * (b.*field - a.*field);
}

}  // namespace

TEST_CASE("T8: elastic bonded lattice in the SHPB: three-wave stress = mean platen force / A_s once R < 5 %") {
  const Lattice l;
  // Axial contact: bond k̄n·A = Ē*πr/2 plus the touching linear part πrE*/2 (L = 2r, R̄ = r).
  const contact::LinearParallelBondParams bond = elastic_bond();
  const double k_axial = std::numbers::pi * l.radius * (bond.bond_effective_modulus + bond.effective_modulus) / 2.0;
  const double m = l.density * 4.0 / 3.0 * std::numbers::pi * std::pow(l.radius, 3);
  const double c_lattice = 2.0 * l.radius * std::sqrt(k_axial / m);  // long-wave speed of the chains
  const double length = 2.0 * l.radius * l.nx;
  const double transit = length / c_lattice;

  SplitHopkinsonBarParams p;
  p.incident_bar = {210e9, 7850.0, 0.020, 1.0, 1.0};
  p.transmitted_bar = {210e9, 7850.0, 0.020, 0.6, 1.0};
  p.source.pulse = HalfSinePulse{1e-4, 100e-6, 0.0};
  p.specimen_area = std::pow(2.0 * l.radius, 2) * l.ny * l.nz;
  p.static_strength = 40e6;
  SplitHopkinsonBar<Sim> shpb(p, lattice_specimen(l));
  CHECK(shpb.specimen_length() == approx(length).epsilon(1e-12));
  CHECK(shpb.courant_number() < 1.0);
  CHECK(shpb.courant_number() > 0.99);
  CHECK(pulse_overlap_warnings(shpb.layout(), shpb.pulse_duration()).empty());
  ShpbRunOptions opt;
  opt.print_warnings = false;
  double last_residual = 0.0, max_residual = 0.0;
  testing::EngineOnsetCount onsets;  // linear parts and platen contacts starting and ending: they bound E_transition
  onsets.observe_shpb<contact::Linear, contact::LinearParallelBond>(shpb);
  const SplitHopkinsonResult r = shpb.run(
      [&](const SplitHopkinsonBar<Sim>& x) {
        last_residual = x.energy().residual();
        max_residual = std::max(max_residual, std::abs(last_residual));
        onsets.observe_shpb<contact::Linear, contact::LinearParallelBond>(x);
      },
      opt);

  const WaveAnalysis& w = r.waves;
  const SpecimenSummary& s3 = w.three_wave;
  const auto& samples = shpb.samples();
  // Three-wave stress against the platens' (F1 + F2)/(2 A_s), on the face clock.
  double worst_eq = 0.0, worst_loaded = 0.0, worst_f1 = 0.0, worst_f2 = 0.0, peak_platen = 0.0;
  for (const SpecimenSample& x : samples)
    peak_platen = std::max(peak_platen, 0.5 * (x.force_incident + x.force_transmitted) / p.specimen_area);
  const double f_peak = 2.0 * peak_platen * p.specimen_area;
  std::size_t compared = 0;
  for (std::size_t k = 0; k < w.time.size(); ++k) {
    const double t = w.face_arrival_time + w.time[k];
    if (t > samples.back().time) break;
    const double f1 = value_at(samples, t, &SpecimenSample::force_incident);
    const double f2 = value_at(samples, t, &SpecimenSample::force_transmitted);
    const double platen = 0.5 * (f1 + f2) / p.specimen_area;
    worst_f1 = std::max(worst_f1, std::abs(w.force_incident_face[k] - f1) / f_peak);
    worst_f2 = std::max(worst_f2, std::abs(w.force_transmitted_face[k] - f2) / f_peak);
    if (platen < 0.1 * peak_platen) continue;
    worst_loaded = std::max(worst_loaded, std::abs(w.stress_three_wave[k] - platen) / peak_platen);
    if (!(w.equilibrium[k] < 0.05) || w.time[k] < s3.equilibrium_time) continue;
    worst_eq = std::max(worst_eq, std::abs(w.stress_three_wave[k] - platen) / platen);
    ++compared;
  }
  const double eq_transits = s3.equilibrium_time / transit;
  std::printf("T8 lattice %dx%dx%d (%zu balls, %zu bonds), L_s %.1f mm, transit %.2f us (c %.0f m/s); dt %.3g s, "
              "Courant %.5f; DEM %llu of %llu steps, wall %.2f s\n",
              l.nx, l.ny, l.nz, shpb.specimen().particles().size(), shpb.specimen().bond_count(), length * 1e3,
              transit * 1e6, c_lattice, shpb.time_step(), shpb.courant_number(),
              static_cast<unsigned long long>(shpb.dem_steps()), static_cast<unsigned long long>(shpb.bar_steps()),
              shpb.wall_seconds());
  std::printf("T8: peak three-wave %.4g MPa, platens %.4g MPa, two-wave %.4g MPa; R <= 5 %% from %.2f us (%.1f "
              "transits) to the peak, max R from 50 %% of peak %.3f; |three-wave - platen| <= %.2f %% of platen "
              "(%zu samples in equilibrium), %.2f %% of peak while loaded; F1 %.2e, F2 %.2e of peak force; "
              "plateau rate %.4g 1/s (platens %.4g)\n",
              s3.peak_stress / 1e6, r.platens.summary.peak_stress / 1e6, w.two_wave.peak_stress / 1e6,
              s3.equilibrium_time * 1e6, eq_transits, s3.max_equilibrium_factor, 100 * worst_eq, compared,
              100 * worst_loaded, worst_f1, worst_f2, r.strain_rate, r.platens.summary.plateau_strain_rate);
  const ShpbEnergy e = shpb.energy();
  std::printf("T8 energy: pulse %.5e J; residual while coupled <= %.2e of it, after the platens' release %.2e "
              "(the release step, docs/shpb.md §8); DEM ledger %.2e\n",
              e.input, max_residual / e.input, e.residual() / e.input, e.specimen_residual / e.input);
  CHECK(compared > 100);
  CHECK(worst_eq <= 0.05);
  CHECK(eq_transits <= 6.0);
  CHECK(s3.max_equilibrium_factor <= 0.05);
  CHECK(r.platens.summary.peak_stress == approx(s3.peak_stress).epsilon(0.05));
  CHECK(max_residual <= 1e-6 * e.input);
  CHECK(std::abs(e.residual()) <= 1e-3 * e.input);
  // The term that closes the DEM ledger: each onset or release books at most 2κ|Δd|²
  // (tests/support/transition_bound.hpp).
  const double transition = shpb.specimen().energy().transition;
  std::printf("T8: transition %.3e J, bound %.3e J (%d onsets/releases, max |dd| %.3e m)\n", transition,
              onsets.bound(), onsets.events(), onsets.largest_increment());
  CHECK(std::abs(transition) <= onsets.bound());
  CHECK(shpb.specimen().cracks().size() == 0);
  CHECK(shpb.platen_stiffness_usage() <= 1.0);
  static_assert(std::is_move_constructible_v<SplitHopkinsonBar<Sim>>);
}
