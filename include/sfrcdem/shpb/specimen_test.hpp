#pragma once
// The SHPB test of an SFRC specimen as the shpb program, the W4 bench and the fuzz targets run
// it: the specimen Simulation (specimen/specimen.hpp) with two bar-interface platens as its only
// walls, inside SplitHopkinsonBar; and what the run writes: the gauge, history and specimen
// records as CSV and the test's results as JSON (docs/shpb.md §8). The program adds what only it
// knows (its config, where the specimen and f_cs came from, its wall times).
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "sfrcdem/shpb/bar_interface.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/integrator/velocity_verlet.hpp"
#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/shpb/split_hopkinson_bar.hpp"
#include "sfrcdem/specimen/specimen.hpp"

namespace sfrcdem::shpb {

using SpecimenPlaten = shpb::BarInterface<contact::Linear>;
using SpecimenTestSimulation = specimen::SpecimenSimulation<integrator::VelocityVerlet, SpecimenPlaten, SpecimenPlaten>;
using SpecimenTest = SplitHopkinsonBar<SpecimenTestSimulation>;

/// The specimen bonded with `groups` (make_simulation), the platens (`platen_law`) its walls.
inline SpecimenTestSimulation make_specimen_test_simulation(const specimen::Specimen& s, specimen::SpecimenGroups groups,
                                                            const contact::LinearParams& platen_law) {
  return specimen::make_simulation(s, std::move(groups), integrator::VelocityVerlet{},
                                   SpecimenPlaten(platen_law, "incident_platen"),
                                   SpecimenPlaten(platen_law, "transmitted_platen"));
}

namespace detail_outputs {
/// A record field at time t, linear between samples (the platen forces on the face clock).
inline double interpolate(const std::vector<SpecimenSample>& s, double t, double SpecimenSample::*field) {
  if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (t <= s.front().time) return s.front().*field;
  if (t >= s.back().time) return s.back().*field;
  std::size_t lo = 0, hi = s.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (s[mid].time <= t ? lo : hi) = mid;
  }
  const double w = (t - s[lo].time) / (s[hi].time - s[lo].time);
  return s[lo].*field + w * (s[hi].*field - s[lo].*field);
}
}  // namespace detail_outputs

/// gauges.csv: the two gauges' strains at every bar step.
template <class Test>
std::string gauges_csv(const Test& test) {
  std::ostringstream o;
  o.precision(10);
  o << "time_s,incident_gauge_strain,transmitted_gauge_strain\n";
  const auto& gi = test.incident_gauge().history();
  const auto& gt = test.transmitted_gauge().history();
  for (std::size_t k = 0; k < gi.size() && k < gt.size(); ++k)
    o << gi.time[k] << ',' << gi.strain[k] + 0.0 << ',' << gt.strain[k] + 0.0 << '\n';  // + 0.0: no "-0"
  return o.str();
}

/// history.csv: the wave analysis on the face clock, beside the platen forces at that instant.
template <class Test>
std::string history_csv(const Test& test, const WaveAnalysis& w) {
  using detail_outputs::interpolate;
  std::ostringstream o;
  o.precision(10);
  o << "time_s,face_time_s,stress_three_wave_pa,stress_two_wave_pa,strain_three_wave,strain_two_wave,"
       "strain_rate_three_wave_per_s,strain_rate_two_wave_per_s,force_incident_face_n,"
       "force_transmitted_face_n,equilibrium_r,platen_force_incident_n,platen_force_transmitted_n,"
       "platen_stress_pa,incident_strain,reflected_strain,transmitted_strain\n";
  const auto& samples = test.samples();
  for (std::size_t k = 0; k < w.time.size(); ++k) {
    const double t = w.face_arrival_time + w.time[k];
    const double f1 = interpolate(samples, t, &SpecimenSample::force_incident);
    const double f2 = interpolate(samples, t, &SpecimenSample::force_transmitted);
    o << t << ',' << w.time[k] << ',' << w.stress_three_wave[k] << ',' << w.stress_two_wave[k] << ','
      << w.strain_three_wave[k] << ',' << w.strain_two_wave[k] << ',' << w.strain_rate_three_wave[k] << ','
      << w.strain_rate_two_wave[k] << ',' << w.force_incident_face[k] << ',' << w.force_transmitted_face[k] << ',';
    if (std::isnan(w.equilibrium[k])) o << "nan";
    else o << w.equilibrium[k];
    o << ',' << f1 << ',' << f2 << ',' << 0.5 * (f1 + f2) / test.specimen_area() << ',' << w.incident[k] + 0.0 << ','
      << w.reflected[k] + 0.0 << ',' << w.transmitted[k] + 0.0 << '\n';  // the three waves at the bar ends
  }
  return o.str();
}

/// specimen.csv: per DEM step, the platens and the crack, bond and contact counts.
template <class Test>
std::string specimen_csv(const Test& test) {
  std::ostringstream o;
  o.precision(10);
  o << "time_s,platen_force_incident_n,platen_force_transmitted_n,platen_velocity_incident_m_s,"
       "platen_velocity_transmitted_m_s,platen_displacement_incident_m,platen_displacement_transmitted_m,"
       "cracks,bonds,contacts\n";
  for (const auto& s : test.samples())
    o << s.time << ',' << s.force_incident << ',' << s.force_transmitted << ',' << s.velocity_incident << ','
      << s.velocity_transmitted << ',' << s.displacement_incident << ',' << s.displacement_transmitted << ','
      << s.cracks << ',' << s.bonds << ',' << s.contacts << '\n';
  return o.str();
}

/// The four records into `out` (atomically): gauges.csv, history.csv, specimen.csv and
/// specimen_history.csv (observe/specimen_history.hpp).
template <class Test>
void write_records(const Test& test, const WaveAnalysis& w, const std::filesystem::path& out) {
  io::write_file_atomically(out / "gauges.csv", gauges_csv(test));
  io::write_file_atomically(out / "history.csv", history_csv(test, w));
  io::write_file_atomically(out / "specimen.csv", specimen_csv(test));
  io::write_file_atomically(out / "specimen_history.csv", test.history().csv());
}

inline io::Json summary_json(const SpecimenSummary& s) {
  return {{"peak_stress_pa", s.peak_stress},           {"time_at_peak_s", s.time_at_peak},
          {"strain_at_peak", s.strain_at_peak},         {"strain_rate_at_peak_per_s", s.strain_rate_at_peak},
          {"plateau_strain_rate_per_s", s.plateau_strain_rate}, {"plateau_start_time_s", s.plateau_start_time},
          {"max_equilibrium_r_before_peak", s.max_equilibrium_factor}, {"equilibrium_time_s", s.equilibrium_time},
          {"dif", s.dif}};
}

/// What the specimen's bonds were when the test began (the simulation is moved into the test).
struct BondsBefore {
  std::size_t total = 0;
  std::vector<std::size_t> by_group;
};

/// The test's results: the three-wave peak, strain rate, DIFs, both analyses, the platens,
/// the specimen's damage by group and mode, the numerics and the energy balance.
template <class Test>
io::Json results_json(const Test& test, const SplitHopkinsonResult& r, const BondsBefore& before) {
  const auto& sim = test.specimen();
  auto by_group = [&](const std::vector<std::size_t>& counts) {
    io::Json j = io::Json::object();
    for (std::size_t g = 0; g < counts.size(); ++g) j[sim.groups().groups()[g].name] = counts[g];
    return j;
  };
  std::size_t tension = 0, shear = 0, softened = 0;
  for (const auto& e : sim.cracks().events())
    (e.mode == contact::BreakMode::tension ? tension : e.mode == contact::BreakMode::shear ? shear : softened) += 1;
  std::vector<std::size_t> cracks_by_group(sim.groups().groups().size(), 0);
  for (std::uint32_t g = 0; g < cracks_by_group.size(); ++g) cracks_by_group[g] = sim.cracks().count(g);
  // Residual-contact ratio (docs/study.md §7): contacts at the end over those at the first DEM
  // step (bonds plus the touching unbonded pairs the first step detects).
  const auto& samples = test.samples();
  const double residual_contact_ratio =
      samples.empty() || samples.front().contacts == 0
          ? 0.0
          : static_cast<double>(samples.back().contacts) / static_cast<double>(samples.front().contacts);
  const SpecimenSummary& s3 = r.waves.three_wave;
  const ShpbEnergy energy = test.energy();
  const observe::EnergyReport dem = sim.energy();
  return {
      {"stress_measure", "three-wave (gauges); platen and two-wave values under their own keys"},
      {"peak_stress_pa", s3.peak_stress},
      {"strain_at_peak", s3.strain_at_peak},
      {"strain_rate_per_s", r.strain_rate},
      {"strain_rate_definition", "plateau: mean rate from 10 % of the peak stress to the peak (docs/shpb.md §5)"},
      {"strain_rate_at_peak_per_s", s3.strain_rate_at_peak},
      {"max_equilibrium_r_before_peak", s3.max_equilibrium_factor},
      {"equilibrium_time_s", s3.equilibrium_time},
      {"dif", r.dif},
      {"dif_ceb_fip_1990", r.dif_ceb_fip_1990},
      {"dif_fib_mc2010", r.dif_fib_mc2010},
      {"dif_tedesco_ross_1998", r.dif_tedesco_ross_1998},
      {"three_wave", summary_json(s3)},
      {"two_wave", summary_json(r.waves.two_wave)},
      {"platens", summary_json(r.platens.summary)},
      {"specimen",
       {{"length_m", test.specimen_length()},
        {"area_m2", test.specimen_area()},
        {"bonds_installed", before.total},
        {"bonds_intact_at_end", sim.bond_count()},
        {"cracks", sim.cracks().size()},
        {"cracks_tension", tension},
        {"cracks_shear", shear},
        {"cracks_softening_exhausted", softened},
        {"cracks_by_group", by_group(cracks_by_group)},
        {"bonds_by_group_before", by_group(before.by_group)},
        {"bonds_by_group_after", by_group(sim.bond_count_by_group())},
        {"contacts_by_group_at_end", by_group(sim.contact_count_by_group())},
        {"residual_contact_ratio", residual_contact_ratio}}},
      {"numerics",
       {{"time_step_s", test.time_step()},
        {"courant_number", test.courant_number()},
        {"incident_bar_cells", test.incident_bar().cell_count()},
        {"transmitted_bar_cells", test.transmitted_bar().cell_count()},
        {"bar_steps", test.bar_steps()},
        {"dem_steps", test.dem_steps()},
        {"dem_start_time_s", test.dem_start_time()},
        {"dem_end_time_s", test.dem_end_time()},
        {"pulse_duration_s", test.pulse_duration()},
        {"analysis_window_s", r.waves.duration},
        {"platen_stiffness_usage", test.platen_stiffness_usage()}}},
      {"energy_j",
       {{"pulse", energy.input},
        {"bars", energy.bars},
        {"quiet_end", energy.quiet_end},
        {"specimen", energy.specimen},
        {"specimen_dissipated", dem.dissipated()},
        {"specimen_broken_bonds", dem.broken},
        {"residual", energy.residual()}}},
      {"warnings", r.warnings},
  };
}

}  // namespace sfrcdem::shpb
