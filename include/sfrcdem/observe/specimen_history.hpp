#pragma once
// A specimen's state through a test, one row per sample (docs/measurements.md §1): contacts and
// intact bonds by contact group, cracks by group and mode, the energy ledger by kind, and the
// study's "absorbed energy" by phase (docs/study.md §8). The tests (compression, SHPB) record a
// row at their own samples, with their own leading columns (strain, stress, platen forces), and
// write it as specimen_history.csv. Column names carry their SI unit.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sfrcdem/contact/bond_geometry.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/io/binary.hpp"
#include "sfrcdem/observe/contact_census.hpp"
#include "sfrcdem/observe/crack_log.hpp"
#include "sfrcdem/observe/energy_ledger.hpp"
#include "sfrcdem/observe/fiber_stress.hpp"
#include "sfrcdem/observe/fragments.hpp"

namespace sfrcdem::observe {

/// The study's absorbed energy by phase (docs/study.md §8) from one ledger report [J]. Each
/// contact group's share is what it stores and what it dissipated (strain + slip + dashpot +
/// softening + broken + transition); the matrix adds the kinetic energy of the matrix balls.
/// The parts partition `total`: itz + matrix + fiber_matrix + fiber + other = total, where
/// total = kinetic + strain + dissipated − local damping (the ledger's right side without the
/// numerical damping, which `local_damping` keeps apart).
struct AbsorbedEnergy {
  double total = 0.0;
  double itz = 0.0;           ///< matrix–aggregate contacts
  double matrix = 0.0;        ///< matrix–matrix contacts + kinetic energy of the matrix balls
  double fiber_matrix = 0.0;  ///< fibre–matrix interface
  double fiber = 0.0;         ///< fibre–fibre contacts: the bonds inside fibres (fibre strain) and fibre crossings
  double other = 0.0;         ///< every other contact group (fibre–aggregate, aggregate–aggregate, walls, platens) + kinetic energy of the other phases
};

/// Contact-group roles by the phase names of the SFRC model ("matrix", "aggregate", "fiber");
/// a group of other phases counts as `other`.
enum class GroupRole { itz, matrix, fiber_matrix, fiber, other };

inline GroupRole group_role(std::string_view phase_a, std::string_view phase_b) {
  auto is = [&](std::string_view a, std::string_view b) {
    return (phase_a == a && phase_b == b) || (phase_a == b && phase_b == a);
  };
  if (is("matrix", "aggregate")) return GroupRole::itz;
  if (is("matrix", "matrix")) return GroupRole::matrix;
  if (is("fiber", "matrix")) return GroupRole::fiber_matrix;
  if (is("fiber", "fiber")) return GroupRole::fiber;
  return GroupRole::other;
}

/// roles: one per contact group of the report (boundary groups after them count as other);
/// phase_names: the report's kinetic_by_phase order.
inline AbsorbedEnergy absorbed_energy(const EnergyReport& e, const std::vector<GroupRole>& roles,
                                      const std::vector<std::string>& phase_names) {
  AbsorbedEnergy a;
  a.total = e.kinetic + e.strain + (e.dissipated() - e.local_damping);
  for (std::size_t g = 0; g < e.groups.size(); ++g) {
    const double share = e.groups[g].strain + e.groups[g].dissipated.total();
    switch (g < roles.size() ? roles[g] : GroupRole::other) {
      case GroupRole::itz: a.itz += share; break;
      case GroupRole::matrix: a.matrix += share; break;
      case GroupRole::fiber_matrix: a.fiber_matrix += share; break;
      case GroupRole::fiber: a.fiber += share; break;
      case GroupRole::other: a.other += share; break;
    }
  }
  for (std::size_t p = 0; p < e.kinetic_by_phase.size(); ++p)
    (p < phase_names.size() && phase_names[p] == "matrix" ? a.matrix : a.other) += e.kinetic_by_phase[p];
  return a;
}

/// What the derived columns of a history are read against (docs/measurements.md §5): the
/// specimen's axes and its fibres, fixed before the test. A test sets it from the specimen in
/// its constructor, so a resumed run reads the same frame.
struct SpecimenProbe {
  SpecimenAxes axes;
  FiberClasses fibers;
  CoreShape core;
};

template <class Sim>
void specimen_columns(const Sim& sim, std::vector<std::pair<std::string, double>>& row);
template <class Sim>
void probe_columns(const Sim& sim, const SpecimenProbe& probe, std::vector<std::pair<std::string, double>>& row);

/// Rows of named columns, recorded during a test; saved in its checkpoint so a resumed run
/// writes the same file.
class SpecimenHistory {
 public:
  /// One row: time, the test's `leading` columns (name with unit, value), then the specimen's
  /// columns from `sim` (specimen_columns below). The first row fixes the names.
  template <class Sim>
  void record(const Sim& sim, double time_s, const std::vector<std::pair<std::string, double>>& leading = {}) {
    std::vector<std::pair<std::string, double>> row;
    row.reserve(leading.size() + 64);
    row.emplace_back("time_s", time_s);
    row.insert(row.end(), leading.begin(), leading.end());
    specimen_columns(sim, row);
    if (probe_) probe_columns(sim, *probe_, row);
    if (names_.empty()) {
      for (const auto& [name, value] : row) names_.push_back(name);
    } else if (row.size() != names_.size()) {
      throw SimulationError("specimen history: a row of " + std::to_string(row.size()) + " columns after rows of " +
                            std::to_string(names_.size()) +
                            " (a checkpoint written by an sfrcdem whose history had other columns?)");
    }
    for (const auto& [name, value] : row) data_.push_back(value);
  }

  /// Adds the derived columns (probe_columns) to every row; set before the first row.
  void set_probe(SpecimenProbe probe) {
    if (!names_.empty()) throw SimulationError("specimen history: the probe is set before the first row");
    probe_ = std::make_shared<const SpecimenProbe>(std::move(probe));
  }
  const SpecimenProbe* probe() const { return probe_.get(); }
  /// Takes the probe of `other` (a test that reads its history back from a checkpoint).
  void share_probe(const SpecimenHistory& other) { probe_ = other.probe_; }

  const std::vector<std::string>& names() const { return names_; }
  std::size_t rows() const { return names_.empty() ? 0 : data_.size() / names_.size(); }
  std::span<const double> row(std::size_t i) const {
    if (i >= rows()) throw InputError("specimen history: row " + std::to_string(i) + " of " + std::to_string(rows()));
    return {data_.data() + i * names_.size(), names_.size()};
  }
  std::size_t column(std::string_view name) const {
    for (std::size_t k = 0; k < names_.size(); ++k)
      if (names_[k] == name) return k;
    throw InputError("specimen history: no column '" + std::string(name) + "'");
  }
  double at(std::size_t i, std::string_view name) const { return row(i)[column(name)]; }

  /// CSV with a header of the names; full precision so a reader recovers every value.
  std::string csv() const {
    std::ostringstream o;
    o.precision(17);
    for (std::size_t k = 0; k < names_.size(); ++k) o << (k ? "," : "") << names_[k];
    o << "\n";
    for (std::size_t i = 0; i < rows(); ++i) {
      const auto r = row(i);
      for (std::size_t k = 0; k < r.size(); ++k) o << (k ? "," : "") << r[k];
      o << "\n";
    }
    return o.str();
  }

  void save(io::BinaryWriter& w) const {
    w.string(std::string(kSection));
    w.value(static_cast<std::uint64_t>(names_.size()));
    for (const std::string& n : names_) w.string(n);
    w.vector(data_);
  }
  void load(io::BinaryReader& r) {
    r.expect(std::string(kSection));
    std::uint64_t n = 0;
    r.value(n);
    if (n > 100000) r.fail("specimen history: corrupt column count " + std::to_string(n));
    std::vector<std::string> names(n);
    for (std::string& s : names) r.string(s);
    std::vector<double> data;
    r.vector(data);
    if ((n == 0 && !data.empty()) || (n > 0 && data.size() % n != 0))
      r.fail("specimen history: " + std::to_string(data.size()) + " values do not fill rows of " + std::to_string(n));
    names_ = std::move(names);
    data_ = std::move(data);
  }

 private:
  static constexpr std::string_view kSection = "specimen-history-1";
  std::vector<std::string> names_;
  std::vector<double> data_;  // row-major
  std::shared_ptr<const SpecimenProbe> probe_;  // not saved: the test sets it again from its specimen
};

/// The specimen's columns of a history row, appended to `row`:
///   contacts, contacts_<group>, bonds_<group> (intact), cracks_<group> and
///   cracks_<group>_<mode> (cumulative, mode tension / shear / softening_exhausted);
///   the ledger [J]: kinetic_j, strain_j (linear springs), bond_strain_j, total_strain_j,
///   slip_j, dashpot_j, softening_j, broken_j, transition_j, local_damping_j, boundary_work_j,
///   body_work_j, initial_j, residual_j, kinetic_<phase>_j;
///   absorbed energy [J]: absorbed_total_j, absorbed_itz_j, absorbed_matrix_j,
///   absorbed_fiber_matrix_j, absorbed_fiber_j, absorbed_other_j.
/// Costs one pass over the contacts and particles (a few steps' worth): record it every few
/// dozen steps, not every step.
template <class Sim>
void specimen_columns(const Sim& sim, std::vector<std::pair<std::string, double>>& row) {
  const auto& groups = sim.groups().groups();
  const std::vector<std::size_t> contacts = sim.contact_count_by_group();
  const std::vector<std::size_t> bonds = sim.bond_count_by_group();
  const CrackLog& cracks = sim.cracks();
  std::size_t all = 0;
  for (std::size_t n : contacts) all += n;
  row.emplace_back("contacts", static_cast<double>(all));
  for (std::size_t g = 0; g < groups.size(); ++g) row.emplace_back("contacts_" + groups[g].name, static_cast<double>(contacts[g]));
  for (std::size_t g = 0; g < groups.size(); ++g) row.emplace_back("bonds_" + groups[g].name, static_cast<double>(bonds[g]));
  static constexpr contact::BreakMode kModes[] = {contact::BreakMode::tension, contact::BreakMode::shear,
                                                  contact::BreakMode::softening_exhausted};
  static constexpr const char* kModeNames[] = {"tension", "shear", "softening_exhausted"};
  for (std::uint32_t g = 0; g < groups.size(); ++g) {
    row.emplace_back("cracks_" + groups[g].name, static_cast<double>(cracks.count(g)));
    for (int m = 0; m < 3; ++m)
      row.emplace_back("cracks_" + groups[g].name + "_" + kModeNames[m], static_cast<double>(cracks.count(g, kModes[m])));
  }
  const EnergyReport e = sim.energy();
  row.emplace_back("kinetic_j", e.kinetic);
  row.emplace_back("strain_j", e.strain - e.bond_strain);
  row.emplace_back("bond_strain_j", e.bond_strain);
  row.emplace_back("total_strain_j", e.strain);
  row.emplace_back("slip_j", e.slip);
  row.emplace_back("dashpot_j", e.dashpot);
  row.emplace_back("softening_j", e.softening);
  row.emplace_back("broken_j", e.broken);
  row.emplace_back("transition_j", e.transition);
  row.emplace_back("local_damping_j", e.local_damping);
  row.emplace_back("boundary_work_j", e.boundary_work);
  row.emplace_back("body_work_j", e.body_work);
  row.emplace_back("initial_j", e.initial);
  row.emplace_back("residual_j", e.residual());
  const std::vector<std::string>& phases = sim.groups().phase_names();
  for (std::size_t p = 0; p < phases.size(); ++p)
    row.emplace_back("kinetic_" + phases[p] + "_j", p < e.kinetic_by_phase.size() ? e.kinetic_by_phase[p] : 0.0);
  std::vector<GroupRole> roles;
  for (const auto& g : groups) roles.push_back(group_role(phases.at(g.phase_a), phases.at(g.phase_b)));
  const AbsorbedEnergy a = absorbed_energy(e, roles, phases);
  row.emplace_back("absorbed_total_j", a.total);
  row.emplace_back("absorbed_itz_j", a.itz);
  row.emplace_back("absorbed_matrix_j", a.matrix);
  row.emplace_back("absorbed_fiber_matrix_j", a.fiber_matrix);
  row.emplace_back("absorbed_fiber_j", a.fiber);
  row.emplace_back("absorbed_other_j", a.other);
}

/// The derived columns, appended after the specimen's: contacts_core and bonds_core (the central
/// core, contact_census.hpp), fragments, fragments_single_body and
/// largest_fragment_mass_fraction (fragments.hpp); with fibres, fiber_bonds and the mean axial
/// stress of the fibre bonds [Pa, tension positive] in all, along and across the load axis, at
/// the edge and in the centre, and the extreme ones (fiber_stress.hpp). Empty classes read 0.
template <class Sim>
void probe_columns(const Sim& sim, const SpecimenProbe& probe, std::vector<std::pair<std::string, double>>& row) {
  const ContactCensus n = contact_census(sim, probe.axes, probe.core);
  row.emplace_back("contacts_core", static_cast<double>(n.core_contacts));
  row.emplace_back("bonds_core", static_cast<double>(n.core_bonds));
  const FragmentCensus f = fragments(sim);
  row.emplace_back("fragments", static_cast<double>(f.count()));
  row.emplace_back("fragments_single_body", static_cast<double>(f.count_up_to(1)));
  row.emplace_back("largest_fragment_mass_fraction", f.largest_mass_fraction());
  if (probe.fibers.fibers() == 0) return;
  const std::vector<FiberBondStress> bonds = fiber_bond_stresses(sim, probe.fibers);
  const FiberStressSummary s = summarize(bonds);
  row.emplace_back("fiber_bonds", static_cast<double>(s.all.count));
  row.emplace_back("fiber_stress_mean_pa", s.all.mean);
  row.emplace_back("fiber_stress_along_mean_pa", s.along.mean);
  row.emplace_back("fiber_stress_across_mean_pa", s.across.mean);
  row.emplace_back("fiber_stress_edge_mean_abs_pa", s.edge.mean_abs);
  row.emplace_back("fiber_stress_centre_mean_abs_pa", s.centre.mean_abs);
  row.emplace_back("fiber_stress_min_pa", s.all.min);
  row.emplace_back("fiber_stress_max_pa", s.all.max);
}

}  // namespace sfrcdem::observe
