#pragma once
// Single-fibre pull-out (docs/study.md §5.4; docs/targets.md §4 and §8 V8): a straight fibre
// embedded along the axis of a matrix cylinder, pulled out of the top face at constant velocity.
// The study's set-up is a 1 mm × 50 mm fibre in a 100 mm × 80 mm cylinder (~10⁶ matrix balls);
// here the geometry is a parameter (default: a 10 mm × 20 mm cylinder, a fibre of 10 balls of
// r = 0.5 mm, 6 embedded and 4 free).
//
// Set-up (what is built, in order):
//  1. The matrix: specimen::build_specimen with a cylinder mould of matrix_diameter ×
//     matrix_height (axis z, base at z = 0), no aggregates, no fibres; the builder packs,
//     equilibrates and lists the matrix–matrix bonds (docs/specimen.md §1). Aggregates are not
//     supported here (the builder cannot leave a channel for the fibre, and a rigid clump cannot
//     lose the pebbles the fibre would cross).
//  2. The fibre: the builder cannot place a fibre at a given position and orientation, so it is
//     inserted here: a straight chain of touching balls on the axis (x = y = 0), centres
//     z_k = H − L_e + r(2k + 1), k = 0 … N − 1, N = N_e + N_f; the N_e = L_e/(2r) embedded balls
//     lie below the top face (the top one, the "exit ball", touches the plane z = H from below),
//     the N_f = L_f/(2r) free balls above it, the last one the pulled ball. L_e and L_f are rounded
//     to whole balls (N_f ≥ 1).
//  3. Matrix balls are deleted where the fibre's swept volume is: every ball whose centre is
//     within r + r_j of the fibre's axis segment (a capsule). Deleting only the balls that overlap a
//     fibre ball would leave matrix balls in the grooves between fibre balls, which interlock with
//     the chain and resist pull-out even with every bond broken and no friction; with the capsule
//     the fibre slides freely once debonded, as a smooth straight fibre does.
//  4. Bonds (installed stress free by specimen::make_simulation with the group table given, e.g.
//     io::study_group_table()): the builder's matrix–matrix bonds between kept balls; the N − 1
//     fibre links (fiber-fiber group: the fibre's linear parallel bond); a fibre–matrix bond (the
//     fiber–matrix group's bonded law, the soft bond) for every fibre-ball–matrix-ball pair whose
//     gap is ≤ interface_gap_ratio·r. Why a gap tolerance this large (default 0.75, i.e. gaps up
//     to 0.375 mm for r = 0.5 mm): the matrix was packed without the fibre, so after the channel is
//     cut its lining balls sit at random distances (0 … ~r_j) from the fibre; with the builder's
//     0.05 only ~0.1 balls per fibre ball would be bonded, with 0.3 about 0.7, with 0.75 about 2.7
//     (10 mm × 20 mm block, seed 1) — close to the ~3 fibre–matrix bonds per fibre ball of the
//     builder's SFRC specimens, whose matrix is packed around the fibres. The bonds bridge the
//     gaps stress free (cement filling the void round the fibre); their stiffness is kn = E*/(R1 + R2)
//     whatever the gap. A builder that packs the matrix around a pre-placed fibre would remove
//     this workaround (see docs/fiber_tests.md, engine notes).
//  5. Holding the block: the matrix balls within hold_depth of the top face and at least
//     hold_hole_radius from the axis are fixed (velocity zero), as a bearing plate with a hole
//     holds the block in a lab pull-out; the rest of the matrix is free.
//  6. Loading: the pulled ball moves along +z (fixed, velocity imposed), its speed ramped from 0
//     to pull_speed over ramp_time (a velocity jump would send a shock down the fibre and blur the
//     initial slope); the centred-difference scheme with local damping (α = 0.7) keeps the run
//     quasi-static. Default 0.25 m/s: the peak comes after ~60–100 µs, i.e. dozens of wave
//     transits of the fibre (~1.6 µs for 10 mm) and the block; halving the speed moves the peak
//     by ~1 % (docs/fiber_tests.md).
//
// Measured per step: load P = the force the grip applies to the pulled ball along z (the
// opposite of the contact forces on it) [N]; end displacement δ_end of the pulled ball [m];
// slip s = δ_end − (elongation of the free length) = the axial displacement of the exit ball [m]
// (the loaded-end slip an LVDT on the top face measures); the fibre–matrix bond states.
// Results: peak load, slip (and end displacement) at the peak, initial slope dP/ds fitted over
// slope_low·P_peak ≤ P ≤ slope_high·P_peak before the peak (the interface stiffness), the
// post-peak curve (samples), soft-bond states (intact, softening, broken = removed, frictional =
// unbonded fibre–matrix contacts still touching), energies by contact group, and the fibre
// rupture flag (a fibre link broke).
//
// Physical checks (tests/physics/test_pullout.cpp):
//  - rupture cap: P_peak < σ̄c,fibre·Ā_fibre (= σ_u·πd²/4 for λ̄ = 1: 2.75 kN for 3500 MPa);
//  - interface capacity bound: P_peak ≤ Σ over the installed fibre–matrix bonds of their axial
//    capacity C_c, the axial force the bond carries when its pieces are displaced relative to each
//    other along the fibre axis until it fails: with θ the angle between the bond normal and the
//    axis, δ the relative axial displacement, σ = kn·δ·|cos θ| (opening if the matrix ball is
//    below the fibre ball's centre), τ = ks·δ·sin θ, failure at the first of σ = σc (opening) or
//    τ = c − tan φ·σ_avg (σ_avg = ±σ, tension positive), and C_c = A·(kn cos²θ + ks sin²θ)·δ*.
//    Moments are left out (they only lower the capacity) and so are unbonded contacts (no
//    confinement here: friction carries ~nothing). P_peak ≈ Σ C_c only when the interface is
//    compliant compared with the fibre (all bonds reach their strength together); with the
//    study's stiff interface the debonding is progressive and P_peak is well below the sum;
//  - with friction 0 and every bond broken the load returns to ~0;
//  - doubling the soft-bond strengths doubles the peak; a longer embedment raises it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "sfrcdem/contact/soft_bond.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/integrator/central_difference.hpp"
#include "sfrcdem/io/energy_report_json.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/lab/fiber_tension.hpp"
#include "sfrcdem/observe/progress.hpp"
#include "sfrcdem/specimen/builder.hpp"
#include "sfrcdem/specimen/specimen.hpp"

namespace sfrcdem::lab {

struct PullOutParams {
  // Geometry.
  double matrix_diameter = 0.010;     ///< D [m] (study: 0.1)
  double matrix_height = 0.020;       ///< H [m] (study: 0.08)
  double embedded_length = 0.006;     ///< L_e [m], rounded to whole balls (study: 0.025 if half embedded)
  double free_length = 0.004;         ///< L_f [m] above the top face, rounded to whole balls, ≥ one ball
  double fiber_ball_radius = 0.5e-3;  ///< r [m] (study: 0.5 mm)
  double fiber_density = 7800.0;      ///< ρ_f [kg/m³]
  // Matrix (the builder's spec: docs/specimen.md §2).
  double matrix_min_radius = 0.45e-3;  ///< [m]
  double matrix_max_radius = 0.72e-3;  ///< [m]
  double matrix_porosity = 0.42;       ///< target porosity [-] (near jamming for balls alone in a 10 mm mould)
  double matrix_density = 3000.0;      ///< [kg/m³]
  int seed = 1;                        ///< builder seed [-]
  // Interface and holding.
  double interface_gap_ratio = 0.75;   ///< fibre–matrix pairs with gap ≤ ratio·r are bonded [-] (header comment)
  double hold_depth = 1.5e-3;          ///< matrix balls with centre z > H − depth … [m]
  double hold_hole_radius = 2.5e-3;    ///< … and at least this far from the axis are fixed [m]
  // Loading and analysis.
  double pull_speed = 0.25;            ///< v [m/s] of the pulled ball
  double relax_speed_ratio = 1e-3;     ///< the block relaxes (grip at rest) until every ball is slower than ratio·v [-] …
  double max_relax_time = 2e-3;        ///< … or for at most this long [s]
  double ramp_time = 10e-6;            ///< the grip speed rises linearly from 0 to v over this time [s] (no shock)
  double max_displacement = 0.2e-3;    ///< stop at this end displacement [m]
  double stop_load_ratio = 0.01;       ///< stop once every interface bond is gone (or the fibre broke) and P < ratio·P_peak [-]
  double local_damping = 0.7;          ///< α [-]
  double time_step_safety = 0.5;       ///< f [-]
  double slope_low = 0.1;              ///< initial slope fitted from P ≥ slope_low·P_peak [-]
  double slope_high = 0.4;             ///< … to P ≤ slope_high·P_peak [-]
  int record_stride = 1;               ///< keep every k-th step in the samples [-]

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = PullOutParams;
    return std::tuple{field("matrix_diameter", &P::matrix_diameter, Bound::positive, "m"),
                      field("matrix_height", &P::matrix_height, Bound::positive, "m"),
                      field("embedded_length", &P::embedded_length, Bound::positive, "m"),
                      field("free_length", &P::free_length, Bound::positive, "m"),
                      field("fiber_ball_radius", &P::fiber_ball_radius, Bound::positive, "m"),
                      field("fiber_density", &P::fiber_density, Bound::positive, "kg/m3"),
                      field("matrix_min_radius", &P::matrix_min_radius, Bound::positive, "m"),
                      field("matrix_max_radius", &P::matrix_max_radius, Bound::positive, "m"),
                      field("matrix_porosity", &P::matrix_porosity, Bound::unit_interval, "-"),
                      field("matrix_density", &P::matrix_density, Bound::positive, "kg/m3"),
                      field("seed", &P::seed, Bound::non_negative, "-"),
                      field("interface_gap_ratio", &P::interface_gap_ratio, Bound::non_negative, "-"),
                      field("hold_depth", &P::hold_depth, Bound::positive, "m"),
                      field("hold_hole_radius", &P::hold_hole_radius, Bound::non_negative, "m"),
                      field("pull_speed", &P::pull_speed, Bound::positive, "m/s"),
                      field("relax_speed_ratio", &P::relax_speed_ratio, Bound::positive, "-"),
                      field("max_relax_time", &P::max_relax_time, Bound::non_negative, "s"),
                      field("ramp_time", &P::ramp_time, Bound::non_negative, "s"),
                      field("max_displacement", &P::max_displacement, Bound::positive, "m"),
                      field("stop_load_ratio", &P::stop_load_ratio, Bound::unit_interval, "-"),
                      field("local_damping", &P::local_damping, Bound::unit_interval, "-"),
                      field("time_step_safety", &P::time_step_safety, Bound::positive, "-"),
                      field("slope_low", &P::slope_low, Bound::unit_interval, "-"),
                      field("slope_high", &P::slope_high, Bound::unit_interval, "-"),
                      field("record_stride", &P::record_stride, Bound::positive, "-")};
  }
  int embedded_balls() const { return static_cast<int>(std::lround(embedded_length / (2.0 * fiber_ball_radius))); }
  int free_balls() const { return std::max(1, static_cast<int>(std::lround(free_length / (2.0 * fiber_ball_radius)))); }

  void validate(const std::string& c = "pullout.") const {
    detail::check_fields(*this, c);
    require(embedded_balls() >= 1, c + "embedded_length", ">= one fibre ball diameter (2 fiber_ball_radius)",
            embedded_length);
    require(embedded_length < matrix_height - 2.0 * matrix_max_radius, c + "embedded_length",
            "< matrix_height - 2 matrix_max_radius (the fibre must end inside the block)", embedded_length);
    require(matrix_diameter > 2.0 * (fiber_ball_radius + 3.0 * matrix_max_radius), c + "matrix_diameter",
            "> 2 (fiber_ball_radius + 3 matrix_max_radius) (room for the matrix around the fibre)", matrix_diameter);
    require(hold_hole_radius < 0.5 * matrix_diameter, c + "hold_hole_radius", "< matrix_diameter / 2",
            hold_hole_radius);
    require(hold_depth < matrix_height, c + "hold_depth", "< matrix_height", hold_depth);
    require(local_damping < 1, c + "local_damping", "< 1", local_damping);
    require(time_step_safety <= 0.8, c + "time_step_safety", "<= 0.8 (the engine's own check)", time_step_safety);
    require(slope_high > slope_low, c + "slope_high", "> slope_low", slope_high);
    require(matrix_porosity >= 0.25 && matrix_porosity <= 0.6, c + "matrix_porosity", "in [0.25, 0.6]", matrix_porosity);
    require(matrix_max_radius >= matrix_min_radius, c + "matrix_max_radius", ">= matrix_min_radius", matrix_max_radius);
  }
};

/// The builder's spec for the matrix block of a pull-out (no aggregates, no fibres).
inline specimen::SpecimenSpec pullout_matrix_spec(const PullOutParams& p) {
  specimen::SpecimenSpec s;
  s.description = "pull-out matrix block";
  s.seed = static_cast<std::uint64_t>(p.seed);
  s.domain.shape = specimen::DomainShape::cylinder;
  s.domain.diameter = p.matrix_diameter;
  s.domain.height = p.matrix_height;
  s.aggregate.volume_fraction = 0.0;
  s.fiber.volume_fraction = 0.0;
  s.matrix.min_radius = p.matrix_min_radius;
  s.matrix.max_radius = p.matrix_max_radius;
  s.matrix.target_porosity = p.matrix_porosity;
  s.matrix.density = p.matrix_density;
  return s;
}

/// The block with the fibre inserted (header comment, steps 1–5), ready for make_simulation.
struct PullOutSpecimen {
  specimen::Specimen specimen;        ///< particles (matrix first, then the fibre bottom to top) and bonds
  std::size_t fiber_first = 0;        ///< index of the bottom fibre ball
  std::size_t fiber_count = 0;        ///< N
  std::size_t embedded_balls = 0;     ///< N_e
  std::size_t exit_ball = 0;          ///< the top embedded ball (slip)
  std::size_t pulled_ball = 0;        ///< the top free ball (load, end displacement)
  double embedded_length = 0.0;       ///< N_e·2r [m]
  double free_length = 0.0;           ///< N_f·2r [m]
  std::size_t matrix_built = 0;       ///< matrix balls the builder made
  std::size_t matrix_deleted = 0;     ///< deleted for the fibre's channel
  std::size_t matrix_fixed = 0;       ///< held
  std::size_t matrix_bonds = 0, fiber_links = 0, interface_bonds = 0;
  double build_seconds = 0.0;
};

inline PullOutSpecimen make_pullout_specimen(const PullOutParams& params, bool progress = false) {
  params.validate();
  const auto start = std::chrono::steady_clock::now();
  specimen::BuildOptions options;
  options.progress = progress;
  const specimen::Specimen block = specimen::build_specimen(pullout_matrix_spec(params), options);
  const core::ParticleStore& m = block.particles;

  PullOutSpecimen out;
  const double r = params.fiber_ball_radius, h = params.matrix_height;
  const int n_e = params.embedded_balls(), n_f = params.free_balls(), n = n_e + n_f;
  out.embedded_balls = static_cast<std::size_t>(n_e);
  out.embedded_length = 2.0 * r * n_e;
  out.free_length = 2.0 * r * n_f;
  const double z_bottom = h - out.embedded_length + r, z_top = z_bottom + 2.0 * r * (n - 1);
  auto capsule_distance = [&](const Vec3& x) {
    const double z = std::clamp(x.z(), z_bottom, z_top);
    return std::sqrt(x.x() * x.x() + x.y() * x.y() + (x.z() - z) * (x.z() - z));
  };

  // Kept matrix balls, renumbered; bonds between kept balls.
  std::vector<std::int64_t> new_index(m.size(), -1);
  specimen::Specimen& s = out.specimen;
  s.spec = block.spec;
  s.report = block.report;
  core::ParticleStore& p = s.particles;
  out.matrix_built = m.size();
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Vec3 x = m.position(i);
    if (capsule_distance(x) < r + m.radius[i]) {
      ++out.matrix_deleted;
      continue;
    }
    core::BallSpec b;
    b.position = x;
    b.radius = m.radius[i];
    b.density = m.mass[i] / (4.0 / 3.0 * std::numbers::pi * std::pow(m.radius[i], 3));
    b.phase = m.phase[i];
    const double radial = std::hypot(x.x(), x.y());
    b.fixed = x.z() > h - params.hold_depth && radial >= params.hold_hole_radius;
    out.matrix_fixed += b.fixed ? 1 : 0;
    new_index[i] = static_cast<std::int64_t>(p.add_ball(b));
  }
  for (const specimen::BondPair& bp : block.bonds)
    if (new_index[bp.a] >= 0 && new_index[bp.b] >= 0)
      s.bonds.push_back({static_cast<std::uint32_t>(new_index[bp.a]), static_cast<std::uint32_t>(new_index[bp.b])});
  out.matrix_bonds = s.bonds.size();
  const std::size_t matrix_count = p.size();

  // The fibre, bottom to top; the pulled ball is fixed and moved by run_pullout.
  out.fiber_first = matrix_count;
  out.fiber_count = static_cast<std::size_t>(n);
  for (int k = 0; k < n; ++k) {
    core::BallSpec b;
    b.position = Vec3(0.0, 0.0, z_bottom + 2.0 * r * k);
    b.radius = r;
    b.density = params.fiber_density;
    b.phase = specimen::kFiberPhase;
    b.fixed = k == n - 1;
    p.add_ball(b);
  }
  out.exit_ball = out.fiber_first + static_cast<std::size_t>(n_e - 1);
  out.pulled_ball = out.fiber_first + static_cast<std::size_t>(n - 1);
  for (const auto& [a, b] : specimen::fiber_links(out.fiber_first, out.fiber_count)) s.bonds.push_back({a, b});
  out.fiber_links = out.fiber_count - 1;
  const double gap_limit = params.interface_gap_ratio * r;
  for (std::size_t j = 0; j < matrix_count; ++j)
    for (std::size_t k = out.fiber_first; k < out.fiber_first + out.fiber_count; ++k) {
      const double gap = (p.position(j) - p.position(k)).norm() - p.radius[j] - p.radius[k];
      if (gap <= gap_limit) {
        s.bonds.push_back({static_cast<std::uint32_t>(j), static_cast<std::uint32_t>(k)});
        ++out.interface_bonds;
      }
    }
  std::sort(s.bonds.begin(), s.bonds.end(), [](const specimen::BondPair& x, const specimen::BondPair& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  s.body.assign(p.size(), -1);
  s.fiber.assign(p.size(), -1);
  for (std::size_t k = out.fiber_first; k < p.size(); ++k) s.fiber[k] = 0;
  s.fibers.push_back({static_cast<std::uint32_t>(out.fiber_first), static_cast<std::uint32_t>(out.fiber_count)});
  out.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

/// The axial capacity C_c of a bonded fibre–matrix contact (header comment) [N]; +inf when the
/// bond cannot fail under axial relative displacement (closing, φ large: τc grows faster than τ).
/// `cos_theta` = n·ẑ with n from the fibre ball to the matrix ball.
inline double interface_axial_capacity(const contact::SoftBondParams& prm, const contact::SoftBondState& s,
                                       double cos_theta) {
  const double c = std::abs(cos_theta), sn = std::sqrt(std::max(0.0, 1.0 - c * c));
  // Pulling the fibre up moves it away from a matrix ball below its centre (n·ẑ < 0): opening.
  const bool opening = cos_theta < 0;
  const double tan_phi = std::tan(prm.bond_friction_angle * std::numbers::pi / 180.0);
  const double inf = std::numeric_limits<double>::infinity();
  const double delta_t = opening && c > 0 ? prm.bond_tensile_strength / (s.kn * c) : inf;
  const double denominator = s.ks * sn + (opening ? 1.0 : -1.0) * tan_phi * s.kn * c;
  const double delta_s = denominator > 0 ? prm.bond_cohesion / denominator : inf;
  const double delta = std::min(delta_t, delta_s);
  return std::isfinite(delta) ? s.section.area() * (s.kn * c * c + s.ks * sn * sn) * delta : inf;
}

struct PullOutSample {
  double time = 0.0;              ///< [s]
  double end_displacement = 0.0;  ///< δ_end of the pulled ball along z [m]
  double slip = 0.0;              ///< axial displacement of the exit ball [m]
  double load = 0.0;              ///< P [N]
  std::size_t intact = 0, softening = 0, broken = 0, frictional = 0;  ///< fibre–matrix soft bonds
  std::size_t fiber_links = 0;    ///< intact fibre links
};

struct PullOutResult {
  PullOutParams params;
  double peak_load = 0.0;                    ///< P_peak [N]
  double slip_at_peak = 0.0;                 ///< [m]
  double end_displacement_at_peak = 0.0;     ///< [m]
  double initial_slope = 0.0;                ///< dP/ds [N/m] (interface stiffness)
  double initial_slope_end = 0.0;            ///< dP/dδ_end [N/m]
  double final_load = 0.0;                   ///< P at the last step [N]
  double final_slip = 0.0;                   ///< [m]
  double pullout_work = 0.0;                 ///< ∫P dδ_end [J]
  double fiber_rupture_load = 0.0;           ///< σ̄c·Ā of the fibre's bond [N]
  double interface_capacity = 0.0;           ///< Σ C_c over the finite capacities [N]
  std::size_t interface_unbounded = 0;       ///< bonds with infinite C_c (left out of the sum)
  bool fiber_ruptured = false;
  double kinetic_to_work_at_peak = 0.0;      ///< E_kin/(grip work) at the peak: quasi-static check [-]
  std::size_t interface_bonds = 0;           ///< installed
  std::size_t intact = 0, softening = 0, broken = 0, frictional = 0;  ///< at the end
  std::size_t broken_shear = 0, broken_tension = 0, broken_softening = 0;
  std::size_t fiber_link_breaks_tension = 0, fiber_link_breaks_shear = 0;  ///< how the fibre ruptured
  std::size_t particles = 0, matrix_deleted = 0, matrix_fixed = 0, fiber_balls = 0, embedded_balls = 0;
  double embedded_length = 0.0, free_length = 0.0;
  double time_step = 0.0;
  std::uint64_t steps = 0;                   ///< all steps, relaxation included
  std::size_t relax_steps = 0;
  double kinetic_after_relax = 0.0;          ///< [J]
  double max_speed_after_relax = 0.0;        ///< [m/s]
  double load_after_relax = 0.0;             ///< grip force at rest, before pulling [N]
  double build_seconds = 0.0, run_seconds = 0.0;
  io::Json energy_by_group = io::Json::object();
  io::Json energy = io::Json::object();
  std::vector<PullOutSample> samples;

  io::Json to_json(bool with_samples = false) const {
    io::Json j = {
        {"test", "single_fiber_pullout"},
        {"params", io::params_to_json(params)},
        {"peak_load_n", peak_load},
        {"slip_at_peak_m", slip_at_peak},
        {"end_displacement_at_peak_m", end_displacement_at_peak},
        {"slip_definition", "end displacement minus the elongation of the free length = axial displacement of the exit ball"},
        {"initial_slope_n_per_m", initial_slope},
        {"initial_slope_end_displacement_n_per_m", initial_slope_end},
        {"final_load_n", final_load},
        {"final_slip_m", final_slip},
        {"pullout_work_j", pullout_work},
        {"fiber_rupture_load_n", fiber_rupture_load},
        {"fiber_ruptured", fiber_ruptured},
        {"fiber_link_breaks", {{"tension", fiber_link_breaks_tension}, {"shear", fiber_link_breaks_shear}}},
        {"interface_capacity_n", interface_capacity},
        {"interface_unbounded_bonds", interface_unbounded},
        {"kinetic_to_work_at_peak", kinetic_to_work_at_peak},
        {"interface_bonds", {{"installed", interface_bonds}, {"intact", intact}, {"softening", softening},
                             {"broken", broken}, {"frictional", frictional}, {"broken_shear", broken_shear},
                             {"broken_tension", broken_tension}, {"broken_softening_exhausted", broken_softening}}},
        {"geometry", {{"particles", particles}, {"matrix_deleted", matrix_deleted}, {"matrix_fixed", matrix_fixed},
                      {"fiber_balls", fiber_balls}, {"embedded_balls", embedded_balls},
                      {"embedded_length_m", embedded_length}, {"free_length_m", free_length}}},
        {"energy_j", energy},
        {"energy_by_group_j", energy_by_group},
        {"time_step_s", time_step},
        {"steps", steps},
        {"relaxation", {{"steps", relax_steps}, {"kinetic_energy_j", kinetic_after_relax},
                        {"max_speed_m_s", max_speed_after_relax}, {"grip_load_n", load_after_relax}}},
        {"wall_time_s", {{"build", build_seconds}, {"run", run_seconds}}}};
    if (with_samples) {
      io::Json s = io::Json::array();
      for (const PullOutSample& x : samples) s.push_back({x.time, x.end_displacement, x.slip, x.load});
      j["samples"] = s;
      j["samples_columns"] = {"time_s", "end_displacement_m", "slip_m", "load_n"};
    }
    return j;
  }
  std::string csv() const {
    std::string out =
        "time_s,end_displacement_m,slip_m,load_n,bonds_intact,bonds_softening,bonds_broken,contacts_frictional,"
        "fiber_links_intact\n";
    char line[256];
    for (const PullOutSample& x : samples) {
      std::snprintf(line, sizeof line, "%.10g,%.10g,%.10g,%.10g,%zu,%zu,%zu,%zu,%zu\n", x.time, x.end_displacement,
                    x.slip, x.load, x.intact, x.softening, x.broken, x.frictional, x.fiber_links);
      out += line;
    }
    return out;
  }
};

/// Sets `key` = `value` in the `which` ("bonded" or "unbonded") parameters of the group joining
/// phases `a` and `b` (either order) of a group table in JSON form (io/group_table_json.hpp).
inline void set_group_param(io::Json& table, const std::string& a, const std::string& b, const std::string& which,
                            const std::string& key, double value) {
  for (io::Json& g : table.at("groups")) {
    const auto ph = g.at("phases");
    if ((ph[0] == a && ph[1] == b) || (ph[0] == b && ph[1] == a)) {
      if (!g.contains(which)) throw InputError("groups." + a + "-" + b + "." + which + " is missing");
      g[which]["params"][key] = value;
      return;
    }
  }
  throw InputError("groups: no group of phases (" + a + ", " + b + ")");
}

using PullOutSimulation = specimen::SpecimenSimulation<integrator::CentralDifference>;

/// Runs the pull-out on a prepared specimen with `groups` (phases matrix, aggregate, fiber).
inline PullOutResult run_pullout(const PullOutSpecimen& ps, const PullOutParams& params, specimen::SpecimenGroups groups,
                                 bool progress = false) {
  params.validate();
  const auto start = std::chrono::steady_clock::now();
  const std::uint32_t g_fm = groups.group(specimen::kFiberPhase, specimen::kMatrixPhase);
  const std::uint32_t g_ff = groups.group(specimen::kFiberPhase, specimen::kFiberPhase);
  if (groups.groups()[g_fm].bonded.law != specimen::SpecimenLaws::index_of<contact::SoftBond>)
    throw InputError("groups." + groups.groups()[g_fm].name + ".bonded must be a soft_bond (the fibre-matrix interface)");
  const contact::LinearParallelBondParams fiber_bond = group_bond_params(groups, groups.groups()[g_ff].name);

  PullOutResult r;
  r.params = params;
  PullOutSimulation sim =
      specimen::make_simulation(ps.specimen, std::move(groups), integrator::CentralDifference{params.local_damping});
  auto& p = sim.particles();
  const std::size_t pulled = ps.pulled_ball, exit = ps.exit_ball;
  const double lam = fiber_bond.bond_radius_multiplier;
  r.fiber_rupture_load = fiber_bond.bond_tensile_strength * std::numbers::pi * std::pow(lam * params.fiber_ball_radius, 2);

  // The interface capacity bound, from the installed bonds.
  {
    const auto& cl = sim.contacts<contact::SoftBond>();
    for (std::size_t c = 0; c < cl.size(); ++c) {
      if (cl.group[c] != g_fm || !contact::SoftBond::is_bonded(cl.state[c])) continue;
      const std::uint32_t a = cl.i[c], b = cl.j[c];
      const bool a_fiber = p.phase[a] == specimen::kFiberPhase;
      const Vec3 n = (p.position(a_fiber ? b : a) - p.position(a_fiber ? a : b)).normalized();
      const double cap = interface_axial_capacity(sim.params_of<contact::SoftBond>(c), cl.state[c], n.z());
      if (std::isfinite(cap)) r.interface_capacity += cap;
      else ++r.interface_unbounded;
      ++r.interface_bonds;
    }
  }

  r.time_step = params.time_step_safety * sim.critical_time_step().critical;
  const double dt = r.time_step;
  sim.check_time_step(dt);
  const std::size_t max_steps =
      static_cast<std::size_t>(std::ceil((params.max_displacement / params.pull_speed + 0.5 * params.ramp_time) / dt)) + 1;
  // Relaxation: the builder's packing is in equilibrium with its mould walls and its linear
  // contacts; here the walls are gone and bonds have joined the contacts, so the block moves by a
  // fraction of its ~1e-2 r overlaps (µm) before it is at rest again: the same order as the slip
  // at the peak. The grip waits until that is over; displacements are measured from then on.
  // Local damping makes this a slow creep (tens of µs to ~0.2 ms here); a pull that starts too
  // early measures the creep too (the peak then depends on the speed by ~10 %). The fibre end is
  // free meanwhile, so the fibre settles with the block and the grip starts from zero load.
  const std::size_t max_relax_steps = static_cast<std::size_t>(std::ceil(params.max_relax_time / dt));
  const double settled = params.relax_speed_ratio * params.pull_speed;
  auto max_speed = [&] {
    double v2 = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.fixed[i] == core::kFree) v2 = std::max(v2, p.velocity(i).squaredNorm());
    return std::sqrt(v2);
  };
  p.set_fixed(pulled, false);
  std::size_t relax_steps = 0;
  while (relax_steps < max_relax_steps) {
    for (int k = 0; k < 100; ++k) sim.step(dt);
    relax_steps += 100;
    if (max_speed() < settled) break;
  }
  r.max_speed_after_relax = max_speed();
  p.set_fixed(pulled, true);
  auto kinetic_energy = [&] {  // ½mv² + ½Iω² of the free balls (no clumps here)
    double e = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.fixed[i] == core::kFree)
        e += 0.5 * p.mass[i] * p.velocity(i).squaredNorm() + 0.5 * p.inertia[i] * p.angular_velocity(i).squaredNorm();
    return e;
  };
  r.relax_steps = relax_steps;
  r.kinetic_after_relax = kinetic_energy();
  r.load_after_relax = -p.fz[pulled];
  const double z_pulled0 = p.z[pulled], z_exit0 = p.z[exit], t0 = sim.time();

  observe::Progress bar(progress);
  bar.start(max_steps);
  std::vector<PullOutSample> all;
  all.reserve(std::min<std::size_t>(max_steps, 1u << 22));
  std::size_t peak = 0;
  double p_max = 0.0, work = 0.0, last_end = 0.0, last_load = r.load_after_relax;
  auto states = [&](PullOutSample& x) {
    const auto& cl = sim.contacts<contact::SoftBond>();
    for (std::size_t c = 0; c < cl.size(); ++c) {
      if (cl.group[c] != g_fm) continue;
      const contact::BondStatus st = cl.state[c].status;
      if (st == contact::BondStatus::bonded) ++x.intact;
      else if (st == contact::BondStatus::softening) ++x.softening;
      else ++x.frictional;
    }
    x.broken = sim.cracks().count(g_fm);
    x.fiber_links = ps.fiber_links - sim.cracks().count(g_ff);
  };
  for (std::size_t s = 0; s < max_steps; ++s) {
    // The velocity held during this step's drift (centred difference: at the half step).
    const double t_mid = sim.time() - t0 + 0.5 * dt;
    const double ramp = params.ramp_time > 0 ? std::min(1.0, t_mid / params.ramp_time) : 1.0;
    p.set_velocity(pulled, Vec3(0.0, 0.0, ramp * params.pull_speed));
    sim.step(dt);
    PullOutSample x;
    x.time = sim.time() - t0;
    x.end_displacement = p.z[pulled] - z_pulled0;
    x.slip = p.z[exit] - z_exit0;
    x.load = -p.fz[pulled];  // the grip balances the contact forces on the pulled ball
    states(x);
    work += 0.5 * (x.load + last_load) * (x.end_displacement - last_end);
    last_end = x.end_displacement, last_load = x.load;
    if (x.load > p_max) {
      p_max = x.load, peak = all.size();
      r.kinetic_to_work_at_peak = work > 0 ? kinetic_energy() / work : 0.0;
    }
    all.push_back(x);
    bar.update(s + 1, sim.time());
    const bool interface_gone = x.intact + x.softening == 0;
    const bool ruptured = x.fiber_links < ps.fiber_links;
    if ((interface_gone || ruptured) && std::abs(x.load) < params.stop_load_ratio * p_max) break;
  }
  r.steps = sim.step_count();
  r.pullout_work = work;
  r.peak_load = p_max;
  if (!all.empty()) {
    r.slip_at_peak = all[peak].slip;
    r.end_displacement_at_peak = all[peak].end_displacement;
    r.final_load = all.back().load;
    r.final_slip = all.back().slip;
    r.intact = all.back().intact, r.softening = all.back().softening;
    r.broken = all.back().broken, r.frictional = all.back().frictional;
    r.fiber_ruptured = all.back().fiber_links < ps.fiber_links;
  }
  std::vector<double> s1, e1, l1;
  for (std::size_t k = 0; k <= peak && k < all.size(); ++k)
    if (all[k].load >= params.slope_low * p_max && all[k].load <= params.slope_high * p_max)
      s1.push_back(all[k].slip), e1.push_back(all[k].end_displacement), l1.push_back(all[k].load);
  r.initial_slope = fit_slope(s1, l1).first;
  r.initial_slope_end = fit_slope(e1, l1).first;
  r.broken_shear = sim.cracks().count(g_fm, contact::BreakMode::shear);
  r.broken_tension = sim.cracks().count(g_fm, contact::BreakMode::tension);
  r.broken_softening = sim.cracks().count(g_fm, contact::BreakMode::softening_exhausted);
  r.fiber_link_breaks_tension = sim.cracks().count(g_ff, contact::BreakMode::tension);
  r.fiber_link_breaks_shear = sim.cracks().count(g_ff, contact::BreakMode::shear);
  const observe::EnergyReport e = sim.energy();
  // The ledger's terms by kind, with the grip's work beside them; by group in its own object.
  r.energy = io::energy_report_json(e);
  r.energy_by_group = r.energy.at("by_group");
  r.energy.erase("by_group");
  r.energy["grip_work"] = work;
  r.particles = p.size();
  r.matrix_deleted = ps.matrix_deleted, r.matrix_fixed = ps.matrix_fixed;
  r.fiber_balls = ps.fiber_count, r.embedded_balls = ps.embedded_balls;
  r.embedded_length = ps.embedded_length, r.free_length = ps.free_length;
  r.build_seconds = ps.build_seconds;
  for (std::size_t k = 0; k < all.size(); k += static_cast<std::size_t>(params.record_stride)) r.samples.push_back(all[k]);
  if (!all.empty() && (all.size() - 1) % static_cast<std::size_t>(params.record_stride) != 0) r.samples.push_back(all.back());
  r.run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

/// Builds the specimen (make_pullout_specimen) and runs the test.
inline PullOutResult run_pullout(const PullOutParams& params, specimen::SpecimenGroups groups, bool progress = false) {
  const PullOutSpecimen ps = make_pullout_specimen(params, progress);
  return run_pullout(ps, params, std::move(groups), progress);
}

}  // namespace sfrcdem::lab
