#pragma once
// The derived measurements of a specimen at the end of a test, written beside its other outputs
// (docs/measurements.md §5): fiber_bonds.csv (axial force and stress of every intact fibre bond),
// fragments.csv (the size distribution), damage_section.csv (the middle section's damage map),
// and a JSON summary for results.json (residual-contact ratios of the specimen and its core, the
// fragment count, the fibre-stress summary by orientation and position). Every file is written
// atomically. The reference census ("before") is the history's first row.
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/observe/damage_section.hpp"
#include "sfrcdem/observe/specimen_history.hpp"

namespace sfrcdem::lab {

/// The middle section's slab is this fraction of the specimen's length, in kDamageCells² cells.
inline constexpr double kDamageSlabFraction = 0.1;
inline constexpr std::size_t kDamageCells = 24;

inline io::Json to_json(const observe::StressStats& s) {
  return {{"bonds", s.count}, {"mean_pa", s.mean}, {"mean_abs_pa", s.mean_abs}, {"min_pa", s.min}, {"max_pa", s.max}};
}

/// Writes the three files into `dir` and returns the summary. The history must have been
/// recorded with a probe (SpecimenHistory::set_probe) and hold at least one row.
template <class Sim>
io::Json write_specimen_outputs(const Sim& sim, const observe::SpecimenHistory& history, const std::filesystem::path& dir) {
  const observe::SpecimenProbe* probe = history.probe();
  if (!probe) throw SimulationError("specimen outputs: the history has no probe (SpecimenHistory::set_probe)");
  if (history.rows() == 0) throw SimulationError("specimen outputs: the history has no row to compare with");
  const observe::ContactCensus now = observe::contact_census(sim, probe->axes, probe->core);
  const double contacts0 = history.at(0, "contacts"), core0 = history.at(0, "contacts_core");
  auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };

  // Fragments, largest first.
  const observe::FragmentCensus f = observe::fragments(sim);
  std::ostringstream fr;
  fr.precision(10);
  fr << "rank,bodies,particles,mass_kg,mass_fraction\n";
  for (std::size_t k = 0; k < f.count(); ++k)
    fr << k << ',' << f.fragments[k].bodies << ',' << f.fragments[k].particles << ',' << f.fragments[k].mass << ','
       << (f.mass > 0 ? f.fragments[k].mass / f.mass : 0.0) << '\n';
  io::write_file_atomically(dir / "fragments.csv", fr.str());

  // Fibre bonds.
  const std::vector<observe::FiberBondStress> bonds = observe::fiber_bond_stresses(sim, probe->fibers);
  std::ostringstream fb;
  fb.precision(10);
  fb << "fiber,particle1,particle2,x_m,y_m,z_m,axial_force_n,axial_stress_pa,along,edge\n";
  for (const observe::FiberBondStress& b : bonds)
    fb << b.fiber << ',' << b.particle1 << ',' << b.particle2 << ',' << b.midpoint.x() << ',' << b.midpoint.y() << ','
       << b.midpoint.z() << ',' << b.axial_force << ',' << b.axial_stress << ',' << int(b.along) << ',' << int(b.edge) << '\n';
  io::write_file_atomically(dir / "fiber_bonds.csv", fb.str());
  const observe::FiberStressSummary s = observe::summarize(bonds);

  // The middle section, the ITZ's cracks apart.
  std::int64_t itz = -1;
  const auto& groups = sim.groups().groups();
  const auto& phases = sim.groups().phase_names();
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (observe::group_role(phases.at(groups[g].phase_a), phases.at(groups[g].phase_b)) == observe::GroupRole::itz)
      itz = static_cast<std::int64_t>(g);
  const observe::DamageSection d = observe::damage_section(sim, probe->axes, 0.0,
                                                           2.0 * kDamageSlabFraction * probe->axes.half_length, kDamageCells, itz);
  io::write_file_atomically(dir / "damage_section.csv", d.csv());
  std::size_t intact = 0, broken = 0;
  for (std::size_t k = 0; k < d.intact.size(); ++k) intact += d.intact[k], broken += d.broken[k];

  return {{"residual_contact_ratio", ratio(static_cast<double>(now.contacts), contacts0)},
          {"residual_contact_ratio_core", ratio(static_cast<double>(now.core_contacts), core0)},
          {"core", {{"radius_m", probe->core.radius_fraction * probe->axes.radius},
                    {"length_m", 2.0 * probe->core.length_fraction * probe->axes.half_length}}},
          {"fragments", f.count()},
          {"fragments_single_body", f.count_up_to(1)},
          {"largest_fragment_mass_fraction", f.largest_mass_fraction()},
          {"fiber_stress", {{"all", to_json(s.all)}, {"along", to_json(s.along)}, {"across", to_json(s.across)},
                            {"edge", to_json(s.edge)}, {"centre", to_json(s.centre)},
                            {"along_edge", to_json(s.along_edge)}, {"along_centre", to_json(s.along_centre)},
                            {"across_edge", to_json(s.across_edge)}, {"across_centre", to_json(s.across_centre)}}},
          {"damage_section", {{"thickness_m", d.thickness}, {"cells", d.cells}, {"cell_size_m", d.cell_size()},
                              {"bonds_intact", intact}, {"bonds_broken", broken},
                              {"damage", ratio(static_cast<double>(broken), static_cast<double>(broken + intact))}}},
          {"files", {"fragments.csv", "fiber_bonds.csv", "damage_section.csv"}}};
}

}  // namespace sfrcdem::lab
