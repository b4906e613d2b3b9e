#pragma once
// The specimen report: what the builder achieved against what the spec asked for, with the
// counts and statistics a user needs to judge a specimen before testing it. It is the body of
// examples/build_specimen's results.json and is stored with a saved specimen.
//
// Definitions (docs/specimen.md §4):
//   aggregate volume fraction  Σ V_union(clump) / V_domain  (pebble unions, i.e. the DEM bodies)
//   fibre volume fraction      N_fibres · V_fibre / V_domain, V_fibre on the spec's basis
//   matrix porosity            1 − Σ V_ball / (V_domain − V_aggregates − V_fibre balls)
//   contacts                   pairs of particles of different bodies whose surfaces touch (gap ≤ 0)
//   bonds                      pairs the specimen bonds (Simulation::install_bond), per contact group
//   coordination number        2·(touching or bonded pairs) / (particles), pebbles counted as particles;
//                              matrix coordination: those pairs per matrix ball (each end counts)
//   fibre orientation tensor   A = ⟨u ⊗ u⟩ over fibre axes u; eigenvalues ascending
//   unbalanced-force ratio     mean over free bodies of |ΣF| / mean over contacts of |F| at the
//                              end of the equilibration run (walls count in ΣF, not as contacts)
//   mean stress                p = (1/3V) Σ_c F_c · l_c over ball–ball contacts (Love–Weber,
//                              l from centre to centre), compression positive
//   overlaps                   max and mean of (r_i + r_j − d)/min(r_i, r_j) over touching pairs of
//                              balls (matrix, fibre) of different bodies; with an aggregate pebble,
//                              the max of (r_i + r_j − d)/r_ball (pebble–pebble: the smaller pebble)
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/io/json_params.hpp"

namespace sfrcdem::specimen {

struct TargetAchieved {
  double target = 0.0;
  double achieved = 0.0;
};

struct PhaseCount {
  std::string name;
  std::size_t particles = 0;  ///< balls, or pebbles for aggregates
  std::size_t bodies = 0;     ///< rigid or free bodies (aggregates: clumps; fibres: fibres; matrix: balls)
  double volume = 0.0;        ///< [m³] (aggregates: union volume; fibres and matrix: ball volume)
};

struct GroupCount {
  std::string name;          ///< contact group, e.g. "fiber-matrix"
  std::string law;           ///< law of contacts that form by touching
  std::string bonded_law;    ///< law of installed bonds ("" if none)
  std::size_t contacts = 0;  ///< touching pairs
  std::size_t bonds = 0;     ///< bonded pairs
};

struct SieveCheck {
  double size = 0.0;             ///< d [m]
  double target_passing = 0.0;   ///< P [%] of the spec's curve, renormalised to the generated range
  double achieved_passing = 0.0; ///< mass % of the placed aggregates finer than d
};

struct AggregateShapeReport {
  std::size_t count = 0;
  double elongation_mean = 0, elongation_min = 0, elongation_max = 0;  ///< I/L [-]
  double flatness_mean = 0, flatness_min = 0, flatness_max = 0;        ///< S/I [-]
  double sphericity_mean = 0;                                           ///< Ψ [-]
  double sieve_size_min = 0, sieve_size_max = 0, sieve_size_mean = 0;   ///< D [m]
  std::vector<std::size_t> per_template;     ///< aggregates drawn from each template
  std::vector<double> template_pebbles;      ///< pebbles of each template's clump
  std::vector<double> template_volume_ratio; ///< V_union / V_polyhedron of each template
  std::vector<SieveCheck> gradation;
};

struct StageTime {
  std::string name;
  double seconds = 0.0;
};

struct SpecimenReport {
  std::string description;
  std::uint64_t seed = 0;
  double domain_volume = 0.0;  ///< [m³]
  TargetAchieved aggregate_volume_fraction, fiber_volume_fraction, matrix_porosity;
  double aggregate_polyhedron_volume_fraction = 0.0;  ///< Σ V_polyhedron / V_domain [-]
  double matrix_volume_fraction = 0.0;                ///< Σ V_ball(matrix) / V_domain [-]
  std::vector<PhaseCount> phases;
  std::vector<GroupCount> groups;
  std::size_t particle_count = 0, body_count = 0, contact_count = 0, bond_count = 0;
  double coordination_number = 0.0;
  double matrix_coordination_number = 0.0;
  Mat3 fiber_orientation_tensor = Mat3::Zero();
  Vec3 fiber_orientation_eigenvalues = Vec3::Zero();
  std::size_t fibers_deleted = 0;        ///< step 3: fibres that still overlapped an aggregate
  std::size_t fibers_replaced = 0;       ///< fibres placed again after the deletion
  std::size_t matrix_balls_deleted = 0;  ///< step 4: balls inside an aggregate or a fibre
  AggregateShapeReport aggregate_shape;
  double unbalanced_force_ratio = 0.0;
  double unbalanced_force_ratio_target = 0.0;
  bool equilibrium_reached = false;
  std::uint64_t settle_steps = 0, equilibration_steps = 0;
  double equilibration_time_step = 0.0;  ///< last dt of the equilibration run [s]
  std::size_t packing_iterations = 0;        ///< minimiser iterations of the geometric packing
  /// Aggregate growth (aggregate.placement_scale < 1): minimiser iterations, and the contacts
  /// (within the aggregates' margins) left at its end — 0 when the growth relaxed completely.
  std::size_t aggregate_growth_iterations = 0, aggregate_growth_contacts = 0;
  double packing_max_overlap = 0.0;      ///< max overlap / r after the geometric packing [-]
  double packing_pressure = 0.0;         ///< mean stress of the packing, inclusions held [Pa]
  double packing_force_ratio = 0.0;      ///< unbalanced-force ratio of the packing [-]
  double radius_scale = 1.0;             ///< factor on the drawn matrix radii that set the locked-in stress [-]
  /// False when the porosity window (matrix.porosity_tolerance) stopped the radius scaling
  /// before the target stress was reached.
  bool porosity_window_reached = false;
  double mean_stress = 0.0;              ///< [Pa]
  double max_overlap_ratio = 0.0, mean_overlap_ratio = 0.0, overlap_tolerance = 0.0;  ///< ball–ball
  double max_pebble_overlap_ratio = 0.0;  ///< contacts with aggregate pebbles, relative to the ball
  std::size_t aggregate_overlaps = 0;    ///< aggregate pairs whose polyhedra intersect
  double max_aggregate_penetration = 0.0;  ///< deepest such intersection [m]
  std::size_t fiber_balls_inside_aggregates = 0, matrix_balls_inside_aggregates = 0;
  double build_time_s = 0.0;
  std::vector<StageTime> stage_times;
};

namespace report_detail {
inline io::Json mat3_json(const Mat3& m) {
  io::Json j = io::Json::array();
  for (int r = 0; r < 3; ++r) j.push_back(io::Json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return j;
}
inline io::Json target_json(const TargetAchieved& t) { return {{"target", t.target}, {"achieved", t.achieved}}; }
}  // namespace report_detail

/// The report as JSON (SI units, snake_case keys; volume fractions as {"target", "achieved"}).
inline io::Json to_json(const SpecimenReport& r) {
  using io::Json;
  using namespace report_detail;
  Json phases = Json::array(), groups = Json::array(), stages = Json::array(), grad = Json::array();
  for (const PhaseCount& p : r.phases)
    phases.push_back({{"name", p.name}, {"particles", p.particles}, {"bodies", p.bodies}, {"volume_m3", p.volume}});
  for (const GroupCount& g : r.groups)
    groups.push_back({{"name", g.name}, {"law", g.law}, {"bonded_law", g.bonded_law}, {"contacts", g.contacts},
                      {"bonds", g.bonds}});
  for (const StageTime& s : r.stage_times) stages.push_back({{"stage", s.name}, {"seconds", s.seconds}});
  const AggregateShapeReport& a = r.aggregate_shape;
  for (const SieveCheck& s : a.gradation)
    grad.push_back({{"size_m", s.size}, {"target_percent_passing", s.target_passing},
                    {"achieved_percent_passing", s.achieved_passing}});
  return Json{
      {"description", r.description},
      {"seed", r.seed},
      {"domain_volume_m3", r.domain_volume},
      {"aggregate_volume_fraction", target_json(r.aggregate_volume_fraction)},
      {"fiber_volume_fraction", target_json(r.fiber_volume_fraction)},
      {"matrix_porosity", target_json(r.matrix_porosity)},
      {"aggregate_polyhedron_volume_fraction", r.aggregate_polyhedron_volume_fraction},
      {"matrix_volume_fraction", r.matrix_volume_fraction},
      {"phases", phases},
      {"groups", groups},
      {"particle_count", r.particle_count},
      {"body_count", r.body_count},
      {"contact_count", r.contact_count},
      {"bond_count", r.bond_count},
      {"coordination_number", r.coordination_number},
      {"matrix_coordination_number", r.matrix_coordination_number},
      {"fiber_orientation_tensor", mat3_json(r.fiber_orientation_tensor)},
      {"fiber_orientation_eigenvalues",
       Json::array({r.fiber_orientation_eigenvalues[0], r.fiber_orientation_eigenvalues[1],
                    r.fiber_orientation_eigenvalues[2]})},
      {"fibers_deleted", r.fibers_deleted},
      {"fibers_replaced", r.fibers_replaced},
      {"matrix_balls_deleted", r.matrix_balls_deleted},
      {"aggregate_shape",
       {{"count", a.count},
        {"elongation", {{"mean", a.elongation_mean}, {"min", a.elongation_min}, {"max", a.elongation_max}}},
        {"flatness", {{"mean", a.flatness_mean}, {"min", a.flatness_min}, {"max", a.flatness_max}}},
        {"sphericity_mean", a.sphericity_mean},
        {"sieve_size_m", {{"mean", a.sieve_size_mean}, {"min", a.sieve_size_min}, {"max", a.sieve_size_max}}},
        {"per_template", a.per_template},
        {"template_pebbles", a.template_pebbles},
        {"template_volume_ratio", a.template_volume_ratio},
        {"gradation", grad}}},
      {"unbalanced_force_ratio", r.unbalanced_force_ratio},
      {"unbalanced_force_ratio_target", r.unbalanced_force_ratio_target},
      {"equilibrium_reached", r.equilibrium_reached},
      {"settle_steps", r.settle_steps},
      {"equilibration_steps", r.equilibration_steps},
      {"equilibration_time_step_s", r.equilibration_time_step},
      {"packing_iterations", r.packing_iterations},
      {"aggregate_growth_iterations", r.aggregate_growth_iterations},
      {"aggregate_growth_contacts", r.aggregate_growth_contacts},
      {"packing_max_overlap_ratio", r.packing_max_overlap},
      {"packing_pressure_pa", r.packing_pressure},
      {"packing_force_ratio", r.packing_force_ratio},
      {"radius_scale", r.radius_scale},
      {"porosity_window_reached", r.porosity_window_reached},
      {"mean_stress_pa", r.mean_stress},
      {"max_overlap_ratio", r.max_overlap_ratio},
      {"mean_overlap_ratio", r.mean_overlap_ratio},
      {"max_pebble_overlap_ratio", r.max_pebble_overlap_ratio},
      {"overlap_tolerance", r.overlap_tolerance},
      {"aggregate_overlaps", r.aggregate_overlaps},
      {"max_aggregate_penetration_m", r.max_aggregate_penetration},
      {"fiber_balls_inside_aggregates", r.fiber_balls_inside_aggregates},
      {"matrix_balls_inside_aggregates", r.matrix_balls_inside_aggregates},
      {"build_time_s", r.build_time_s},
      {"stage_times", stages},
  };
}

/// A few lines for a terminal.
inline std::string summary(const SpecimenReport& r) {
  char b[2048];
  std::snprintf(
      b, sizeof b,
      "specimen (seed %llu): %zu particles, %zu bodies, %zu contacts, %zu bonds\n"
      "  aggregate fraction %.4f (target %.4f), fibre fraction %.4f (target %.4f), porosity %.4f (target %.4f)\n"
      "  coordination %.2f (matrix %.2f); fibre orientation eigenvalues %.3f %.3f %.3f\n"
      "  unbalanced-force ratio %.3g (target %.3g, %s), mean stress %.3g Pa, max overlap %.3g of r\n"
      "  built in %.1f s\n",
      static_cast<unsigned long long>(r.seed), r.particle_count, r.body_count, r.contact_count, r.bond_count,
      r.aggregate_volume_fraction.achieved, r.aggregate_volume_fraction.target, r.fiber_volume_fraction.achieved,
      r.fiber_volume_fraction.target, r.matrix_porosity.achieved, r.matrix_porosity.target, r.coordination_number,
      r.matrix_coordination_number, r.fiber_orientation_eigenvalues[0], r.fiber_orientation_eigenvalues[1],
      r.fiber_orientation_eigenvalues[2], r.unbalanced_force_ratio, r.unbalanced_force_ratio_target,
      r.equilibrium_reached ? "reached" : "NOT reached", r.mean_stress, r.max_overlap_ratio, r.build_time_s);
  return b;
}

}  // namespace sfrcdem::specimen
