#pragma once
// A built SFRC specimen (builder.hpp makes one): the particles with their clumps, the bonds to
// install, the body and fibre labels of every particle, where each aggregate is, the spec it was
// built from and its report. What it is for:
//   * make_simulation(specimen, groups, integrator, boundaries...) gives a ready
//     Simulation<ContactLaws<Linear, LinearParallelBond, SoftBond>, ...> with the bonds installed
//     (the lab tests add their own platens, bars or servo walls as boundaries);
//   * save_specimen / load_specimen store it as JSON metadata (spec, report, counts) next to a
//     binary state file (io/binary.hpp), reloadable bit for bit: load → save gives the same bytes;
//   * write_vtu writes the particles for ParaView.
//
// Layout of the particles (the builder's order, which a reader may rely on):
//   [aggregate pebbles: clump 0, clump 1, …][fibre balls: fibre 0, fibre 1, …][matrix balls]
// Aggregates are rigid clumps (clump k = aggregate k); fibres are free balls (flexible clusters,
// bonded link by link); matrix balls are free balls, each its own body.
// Phases: 0 matrix, 1 aggregate, 2 fiber (the study's group table, io/group_table_json.hpp).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sfrcdem/observe/specimen_history.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/contact/linear_parallel_bond.hpp"
#include "sfrcdem/contact/soft_bond.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/binary.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/io/sealed_file.hpp"
#include "sfrcdem/io/specimen_spec_json.hpp"
#include "sfrcdem/simulation.hpp"
#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/random.hpp"
#include "sfrcdem/specimen/report.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"
#include "sfrcdem/version.hpp"

namespace sfrcdem::specimen {

inline constexpr std::uint16_t kMatrixPhase = 0;
inline constexpr std::uint16_t kAggregatePhase = 1;
inline constexpr std::uint16_t kFiberPhase = 2;
inline const std::vector<std::string>& phase_names() {
  static const std::vector<std::string> names = {"matrix", "aggregate", "fiber"};
  return names;
}

/// Sub-seeds of the build (derive_seed(spec.seed, stream)); fixed, so one stage's draws never
/// shift another's.
enum SeedStream : std::uint64_t {
  kTemplateStream = 1,   ///< aggregate template shapes
  kAggregateStream = 2,  ///< aggregate sizes, templates and rotations
  kPositionStream = 3,   ///< aggregate positions
  kFiberStream = 4,      ///< fibre directions, rolls and positions
  kMatrixStream = 5,     ///< matrix radii and initial positions
  kBondStream = 6,       ///< per-bond draws of the bonded laws (strength scatter), make_simulation
};

/// The aggregate templates of a spec: the same shapes every time for the same seed.
inline AggregateTemplateSet make_templates(const SpecimenSpec& spec) {
  return AggregateTemplateSet(spec.aggregate.templates, derive_seed(spec.seed, kTemplateStream));
}

/// A pair of particles (a < b) that gets a bond.
struct BondPair {
  std::uint32_t a = 0, b = 0;
  bool operator==(const BondPair&) const = default;
};

/// Where aggregate k is: its template, sieve size and the placement of the template polyhedron
/// (body → world rotation q, centroid p), plus its clump index in the particle store.
struct AggregateRecord {
  std::uint32_t template_index = 0;
  std::uint32_t clump = 0;
  double sieve_size = 0.0;                ///< D [m]
  double orientation[4] = {1, 0, 0, 0};   ///< q (w, x, y, z)
  double position[3] = {0, 0, 0};         ///< p [m]

  Quat rotation() const { return Quat(orientation[0], orientation[1], orientation[2], orientation[3]); }
  Vec3 centroid() const { return {position[0], position[1], position[2]}; }
  AggregatePlacement placement() const { return {template_index, sieve_size, rotation(), centroid()}; }
};

/// Fibre k: balls [first, first + count) of the particle store, in chain order.
struct FiberRecord {
  std::uint32_t first = 0, count = 0;
};

struct Specimen {
  SpecimenSpec spec;
  core::ParticleStore particles;
  std::vector<BondPair> bonds;          ///< sorted by (a, b)
  std::vector<std::int32_t> body;       ///< body label per particle: aggregates 0 … A−1, fibres A …, then each matrix ball
  std::vector<std::int32_t> fiber;      ///< fibre index per particle, −1 for others
  std::vector<AggregateRecord> aggregates;
  std::vector<FiberRecord> fibers;
  SpecimenReport report;

  std::size_t matrix_begin() const {
    return fibers.empty() ? fiber_begin() : static_cast<std::size_t>(fibers.back().first + fibers.back().count);
  }
  std::size_t fiber_begin() const {
    const auto& c = particles.clumps;
    return c.size() ? static_cast<std::size_t>(c.first_pebble.back() + c.pebble_count.back()) : 0;
  }
  /// Unit axis of fibre k (end ball minus first ball: for straight and hooked fibres alike).
  Vec3 fiber_direction(std::size_t k) const {
    const FiberRecord& f = fibers.at(k);
    return (particles.position(f.first + f.count - 1) - particles.position(f.first)).normalized();
  }
};

/// The frame the derived measurements of a test on `s` are read in (observe/specimen_history.hpp):
/// its axes for a load along `axis`, and its fibres classed along/across and edge/centre.
inline observe::SpecimenProbe specimen_probe(const Specimen& s, const Vec3& axis = Vec3::UnitZ()) {
  observe::SpecimenProbe probe;
  probe.axes = observe::specimen_axes(s.particles, axis);
  if (!s.fibers.empty()) probe.fibers = observe::classify_fibers(s.particles, s.fiber, probe.axes);
  return probe;
}

/// World polyhedra of the aggregates (templates regenerated from the spec's seed).
inline std::vector<Polyhedron> aggregate_polyhedra(const Specimen& s) {
  std::vector<Polyhedron> out;
  if (s.aggregates.empty()) return out;
  const AggregateTemplateSet templates = make_templates(s.spec);
  out.reserve(s.aggregates.size());
  for (const AggregateRecord& a : s.aggregates) out.push_back(templates.placed(a.placement()));
  return out;
}

// ---- a ready simulation -------------------------------------------------------------------------

/// A specimen's simulations use the study's law set (sfrc_laws.hpp).
using SpecimenLaws = SfrcLaws;
using SpecimenGroups = SfrcGroups;
template <class Integ, class... Boundaries>
using SpecimenSimulation = Simulation<SpecimenLaws, Integ, Boundaries...>;

/// A Simulation of the specimen with `groups` (phases matrix, aggregate, fiber; e.g.
/// io::study_group_table()), the integrator and boundaries given, and every bond of the specimen
/// installed with the bonded law of its group (stress free at the stored configuration). The
/// neighbour skin is set to cover the widest bond gap, so each bond finds its list slot.
template <class Integ, class... Boundaries>
SpecimenSimulation<Integ, Boundaries...> make_simulation(const Specimen& s, SpecimenGroups groups,
                                                         contact::BondInstall install, Integ integrator,
                                                         Boundaries... boundaries) {
  const std::vector<std::string>& want = phase_names();
  if (groups.phase_names() != want)
    throw InputError("make_simulation: the group table's phases must be [matrix, aggregate, fiber] in this order");
  groups.require_complete();
  SpecimenSimulation<Integ, Boundaries...> sim(s.particles, std::move(groups), std::move(integrator),
                                               std::move(boundaries)...);
  const core::ParticleStore& p = s.particles;
  double widest = 0.0, r_min = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) r_min = std::min(r_min, p.radius[i]);
  for (const BondPair& b : s.bonds)
    widest = std::max(widest, (p.position(b.a) - p.position(b.b)).norm() - p.radius[b.a] - p.radius[b.b]);
  sim.options().skin = std::max({sim.options().skin, 1.1 * widest, 0.1 * r_min});
  sim.options().bond_install = install;
  sim.options().bond_seed = derive_seed(s.spec.seed, kBondStream);
  // The stability guard's domain: the specimen's box grown by its largest size on every side
  // (a particle beyond it was thrown out, not loaded; observe/stability_guard.hpp).
  if (p.size() > 0) {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (std::size_t i = 0; i < p.size(); ++i) {
      lo = lo.cwiseMin(p.position(i) - Vec3::Constant(p.radius[i]));
      hi = hi.cwiseMax(p.position(i) + Vec3::Constant(p.radius[i]));
    }
    const double grow = (hi - lo).maxCoeff();
    sim.options().guards.domain_min = lo - Vec3::Constant(grow);
    sim.options().guards.domain_max = hi + Vec3::Constant(grow);
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  pairs.reserve(s.bonds.size());
  for (const BondPair& b : s.bonds) pairs.emplace_back(b.a, b.b);
  sim.install_bonds(pairs);
  return sim;
}

/// make_simulation with every bond installed stress free (contact::BondInstall::stress_free):
/// the forces the packing's overlaps hold are not carried into the bonded specimen, which is
/// what a lab test of the built specimen needs (docs/contact_laws.md, "Installing bonds").
template <class Integ, class... Boundaries>
  requires(!std::same_as<Integ, contact::BondInstall>)
SpecimenSimulation<Integ, Boundaries...> make_simulation(const Specimen& s, SpecimenGroups groups, Integ integrator,
                                                         Boundaries... boundaries) {
  return make_simulation(s, std::move(groups), contact::BondInstall::stress_free, std::move(integrator),
                         std::move(boundaries)...);
}

/// The same with the study's contact groups (docs/study.md §1 Table 1, §2 Tables 2–3; io/group_table_json.hpp).
template <class Integ, class... Boundaries>
SpecimenSimulation<Integ, Boundaries...> make_study_simulation(const Specimen& s, Integ integrator,
                                                               Boundaries... boundaries) {
  return make_simulation(s, io::study_group_table(), std::move(integrator), std::move(boundaries)...);
}

// ---- report from JSON (for a loaded specimen) -----------------------------------------------------

namespace specimen_detail {
/// A count of the report, j[key]: a JSON integer >= 0 (nlohmann's get<std::size_t> would cast a
/// float such as 1e300 out of range, which is undefined behaviour, and wrap a negative one).
template <class Key>
std::size_t count_of(const io::Json& j, const Key& key) {
  const io::Json& v = j.at(key);
  if (v.is_number_unsigned()) return v.get<std::size_t>();
  std::string text = v.dump();
  if (text.size() > 40) text = text.substr(0, 40) + "...";
  std::string name;
  if constexpr (std::is_integral_v<Key>) name = "[" + std::to_string(key) + "]";
  else name = key;
  throw InputError("specimen report: " + name + " must be a whole number >= 0, got " + text);
}
inline Mat3 mat3_from(const io::Json& j) {
  Mat3 m = Mat3::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = j.at(r).at(c).get<double>();
  return m;
}
}  // namespace specimen_detail

inline SpecimenReport report_from_json(const io::Json& j) {
  using specimen_detail::count_of;
  using specimen_detail::mat3_from;
  SpecimenReport r;
  try {
    r.description = j.at("description").get<std::string>();
    r.seed = count_of(j, "seed");
    r.domain_volume = j.at("domain_volume_m3").get<double>();
    auto ta = [&](const char* k) {
      return TargetAchieved{j.at(k).at("target").get<double>(), j.at(k).at("achieved").get<double>()};
    };
    r.aggregate_volume_fraction = ta("aggregate_volume_fraction");
    r.fiber_volume_fraction = ta("fiber_volume_fraction");
    r.matrix_porosity = ta("matrix_porosity");
    r.aggregate_polyhedron_volume_fraction = j.at("aggregate_polyhedron_volume_fraction").get<double>();
    r.matrix_volume_fraction = j.at("matrix_volume_fraction").get<double>();
    for (const auto& p : j.at("phases"))
      r.phases.push_back({p.at("name").get<std::string>(), count_of(p, "particles"),
                          count_of(p, "bodies"), p.at("volume_m3").get<double>()});
    for (const auto& g : j.at("groups"))
      r.groups.push_back({g.at("name").get<std::string>(), g.at("law").get<std::string>(),
                          g.at("bonded_law").get<std::string>(), count_of(g, "contacts"),
                          count_of(g, "bonds")});
    r.particle_count = count_of(j, "particle_count");
    r.body_count = count_of(j, "body_count");
    r.contact_count = count_of(j, "contact_count");
    r.bond_count = count_of(j, "bond_count");
    r.coordination_number = j.at("coordination_number").get<double>();
    r.matrix_coordination_number = j.at("matrix_coordination_number").get<double>();
    r.fiber_orientation_tensor = mat3_from(j.at("fiber_orientation_tensor"));
    for (int k = 0; k < 3; ++k) r.fiber_orientation_eigenvalues[k] = j.at("fiber_orientation_eigenvalues").at(k).get<double>();
    r.fibers_deleted = count_of(j, "fibers_deleted");
    r.fibers_replaced = count_of(j, "fibers_replaced");
    r.matrix_balls_deleted = count_of(j, "matrix_balls_deleted");
    const io::Json& a = j.at("aggregate_shape");
    AggregateShapeReport& s = r.aggregate_shape;
    s.count = count_of(a, "count");
    s.elongation_mean = a.at("elongation").at("mean").get<double>();
    s.elongation_min = a.at("elongation").at("min").get<double>();
    s.elongation_max = a.at("elongation").at("max").get<double>();
    s.flatness_mean = a.at("flatness").at("mean").get<double>();
    s.flatness_min = a.at("flatness").at("min").get<double>();
    s.flatness_max = a.at("flatness").at("max").get<double>();
    s.sphericity_mean = a.at("sphericity_mean").get<double>();
    s.sieve_size_mean = a.at("sieve_size_m").at("mean").get<double>();
    s.sieve_size_min = a.at("sieve_size_m").at("min").get<double>();
    s.sieve_size_max = a.at("sieve_size_m").at("max").get<double>();
    for (std::size_t k = 0; k < a.at("per_template").size(); ++k) s.per_template.push_back(count_of(a.at("per_template"), k));
    s.template_pebbles = a.at("template_pebbles").get<std::vector<double>>();
    s.template_volume_ratio = a.at("template_volume_ratio").get<std::vector<double>>();
    for (const auto& g : a.at("gradation"))
      s.gradation.push_back({g.at("size_m").get<double>(), g.at("target_percent_passing").get<double>(),
                             g.at("achieved_percent_passing").get<double>()});
    r.unbalanced_force_ratio = j.at("unbalanced_force_ratio").get<double>();
    r.unbalanced_force_ratio_target = j.at("unbalanced_force_ratio_target").get<double>();
    r.equilibrium_reached = j.at("equilibrium_reached").get<bool>();
    r.settle_steps = count_of(j, "settle_steps");
    r.equilibration_steps = count_of(j, "equilibration_steps");
    r.equilibration_time_step = j.at("equilibration_time_step_s").get<double>();
    r.packing_iterations = count_of(j, "packing_iterations");
    // Absent in specimens saved before the aggregate growth existed.
    r.aggregate_growth_iterations = (j.contains("aggregate_growth_iterations") ? count_of(j, "aggregate_growth_iterations") : 0);
    r.aggregate_growth_contacts = (j.contains("aggregate_growth_contacts") ? count_of(j, "aggregate_growth_contacts") : 0);
    r.packing_max_overlap = j.at("packing_max_overlap_ratio").get<double>();
    r.packing_pressure = j.at("packing_pressure_pa").get<double>();
    r.packing_force_ratio = j.at("packing_force_ratio").get<double>();
    r.radius_scale = j.at("radius_scale").get<double>();
    r.porosity_window_reached = j.at("porosity_window_reached").get<bool>();
    r.mean_stress = j.at("mean_stress_pa").get<double>();
    r.max_overlap_ratio = j.at("max_overlap_ratio").get<double>();
    r.mean_overlap_ratio = j.at("mean_overlap_ratio").get<double>();
    r.max_pebble_overlap_ratio = j.at("max_pebble_overlap_ratio").get<double>();
    r.overlap_tolerance = j.at("overlap_tolerance").get<double>();
    r.aggregate_overlaps = count_of(j, "aggregate_overlaps");
    r.max_aggregate_penetration = j.at("max_aggregate_penetration_m").get<double>();
    r.fiber_balls_inside_aggregates = count_of(j, "fiber_balls_inside_aggregates");
    r.matrix_balls_inside_aggregates = count_of(j, "matrix_balls_inside_aggregates");
    r.build_time_s = j.at("build_time_s").get<double>();
    for (const auto& t : j.at("stage_times")) r.stage_times.push_back({t.at("stage").get<std::string>(), t.at("seconds").get<double>()});
  } catch (const io::Json::exception& e) {
    throw InputError(std::string("specimen report: ") + e.what());
  }
  return r;
}

// ---- save and load --------------------------------------------------------------------------------

namespace specimen_detail {
/// Names the layout and the type sizes, so a state file from another build is refused.
inline std::string state_signature() {
  return "sfrcdem-specimen-state-1:" + std::to_string(sizeof(core::RigidBody)) + ":" +
         std::to_string(sizeof(AggregateRecord)) + ":" + std::to_string(sizeof(BondPair)) + ":" +
         std::to_string(sizeof(Vec3));
}
}  // namespace specimen_detail

/// The binary state: particles (with clumps), bonds, labels, aggregate and fibre records.
inline std::string specimen_state_bytes(const Specimen& s) {
  std::ostringstream buffer(std::ios::binary);
  io::BinaryWriter w(buffer);
  w.string(specimen_detail::state_signature());
  s.particles.save(w);
  w.vector(s.bonds), w.vector(s.body), w.vector(s.fiber), w.vector(s.aggregates), w.vector(s.fibers);
  if (!w.ok()) throw SimulationError("cannot serialise the specimen state");
  return buffer.str();
}

/// The JSON metadata written next to the state file.
inline io::Json specimen_metadata(const Specimen& s, const std::string& state_file) {
  return io::Json{{"format", "sfrcdem-specimen"},
                  {"format_version", 1},
                  {"sfrcdem_version", version_string},
                  {"state_file", state_file},
                  {"phases", phase_names()},
                  {"particle_layout", "aggregate pebbles by clump, then fibre balls by fibre, then matrix balls"},
                  {"counts",
                   {{"particles", s.particles.size()},
                    {"aggregates", s.aggregates.size()},
                    {"fibers", s.fibers.size()},
                    {"bonds", s.bonds.size()}}},
                  {"spec", to_json(s.spec)},
                  {"report", to_json(s.report)}};
}

/// Writes `json_path` (metadata) and, next to it, the state file `<stem>.bin`, both atomically.
inline void save_specimen(const Specimen& s, const std::filesystem::path& json_path) {
  std::filesystem::path bin = json_path;
  bin.replace_extension(".bin");
  io::write_file_atomically(bin, io::seal(io::kSpecimenState, specimen_state_bytes(s)));
  io::write_file_atomically(json_path, specimen_metadata(s, bin.filename().string()).dump(2) + "\n");
}

/// Reads a specimen written by save_specimen; the particles, bonds and labels are bit for bit
/// those that were saved.
inline Specimen load_specimen(const std::filesystem::path& json_path) {
  std::ifstream in(json_path);
  if (!in) throw InputError("cannot open specimen " + json_path.string());
  io::Json meta;
  try {
    meta = io::Json::parse(in);
  } catch (const io::Json::exception& e) {  // parse_error, or out_of_range for a number like 1e400
    throw InputError("specimen " + json_path.string() + " is not valid JSON: " + e.what());
  }
  const std::string what = "specimen " + json_path.string() + ": ";
  // Every member is checked before it is used (a member of another type must not escape as a
  // nlohmann exception); a missing one is named.
  auto member = [&](const char* key) -> const io::Json& {
    const auto it = meta.find(key);  // end() for a non-object too
    if (it == meta.end()) throw InputError(what + key + " is missing (not an sfrcdem specimen file?)");
    return *it;
  };
  if (!meta.is_object() || member("format") != "sfrcdem-specimen") throw InputError(what + "not an sfrcdem specimen file");
  if (member("format_version") != 1) throw InputError(what + "unsupported format_version");
  const io::Json& state_file = member("state_file");
  // The state is the file next to the metadata that save_specimen names: a plain file name.
  if (!state_file.is_string() || state_file.get<std::string>().empty() ||
      std::filesystem::path(state_file.get<std::string>()).filename() != state_file.get<std::string>() ||
      state_file.get<std::string>() == "." || state_file.get<std::string>() == "..")
    throw InputError(what + "state_file must be the name of the state file next to it");
  Specimen s;
  s.spec = spec_from_json(member("spec"), what + "spec");
  try {
    s.report = report_from_json(member("report"));
  } catch (const InputError& e) {
    throw InputError(what + e.what());
  }
  const std::filesystem::path bin = json_path.parent_path() / state_file.get<std::string>();
  std::istringstream bin_in(io::read_sealed_file(io::kSpecimenState, bin), std::ios::binary);
  io::BinaryReader r(bin_in, bin.string());
  r.expect(specimen_detail::state_signature());
  s.particles.load(r);
  r.vector(s.bonds), r.vector(s.body), r.vector(s.fiber), r.vector(s.aggregates), r.vector(s.fibers);
  const std::size_t n = s.particles.size();
  if (s.body.size() != n || s.fiber.size() != n) r.fail("labels do not match the particle count");
  if (s.aggregates.size() != s.particles.clumps.size()) r.fail("aggregate records do not match the clumps");
  for (const BondPair& b : s.bonds)
    if (b.a >= n || b.b >= n || b.a >= b.b) r.fail("a bond names particles that are not in the specimen");
  return s;
}

// ---- VTK ----------------------------------------------------------------------------------------

/// The particles as a VTK XML UnstructuredGrid (ASCII, one vertex cell per particle) with point
/// data radius [m], phase, body (label) and fiber (index or −1), for ParaView (Glyph → Sphere,
/// scale by radius).
inline void write_vtu(const Specimen& s, const std::filesystem::path& path) {
  const core::ParticleStore& p = s.particles;
  const std::size_t n = p.size();
  std::ostringstream o;
  o.precision(9);
  o << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "  <UnstructuredGrid>\n"
    << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
    << "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "          " << p.x[i] << ' ' << p.y[i] << ' ' << p.z[i] << '\n';
  o << "        </DataArray>\n      </Points>\n"
    << "      <Cells>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "          " << i << '\n';
  o << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "          " << i + 1 << '\n';
  o << "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "          1\n";  // VTK_VERTEX
  o << "        </DataArray>\n      </Cells>\n"
    << "      <PointData Scalars=\"radius\">\n"
    << "        <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "          " << p.radius[i] << '\n';
  o << "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"phase\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "          " << p.phase[i] << '\n';
  o << "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "          " << (i < s.body.size() ? s.body[i] : -1) << '\n';
  o << "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"fiber\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "          " << (i < s.fiber.size() ? s.fiber[i] : -1) << '\n';
  o << "        </DataArray>\n      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  io::write_file_atomically(path, o.str());
}

}  // namespace sfrcdem::specimen
