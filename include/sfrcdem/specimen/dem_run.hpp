#pragma once
// The DEM runs of the build (builder.hpp, step 3 settling and step 4 equilibration): the engine's
// own Simulation (linear contacts, damped central difference, the mould's fixed walls), not a
// private loop, run until the caller's test on the unbalanced-force ratio holds; their first time
// step, the fibre-overlap test of step 3, and the store they run on (the inclusions as clumps, then
// the matrix balls) with the poses read back from it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "sfrcdem/boundary/wall.hpp"
#include "sfrcdem/boundary/wall_shapes.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/law_set.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/integrator/central_difference.hpp"
#include "sfrcdem/simulation.hpp"
#include "sfrcdem/specimen/domain.hpp"
#include "sfrcdem/specimen/inclusions.hpp"
#include "sfrcdem/specimen/specimen.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"

namespace sfrcdem::specimen::builder_detail {

using PlaneWall = boundary::PlaneWall<contact::Linear>;
using SideWall = boundary::CylinderWall<contact::Linear>;

/// Calls f(walls...) with the fixed walls of the mould.
template <class F>
decltype(auto) with_walls(const Domain& d, const contact::LinearParams& p, F&& f) {
  if (d.is_cylinder()) {
    return f(PlaneWall(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, p, "bottom"),
             PlaneWall(boundary::Plane{Vec3(0, 0, d.height()), -Vec3::UnitZ()}, p, "top"),
             SideWall(boundary::CylinderInside{Vec3::Zero(), Vec3::UnitZ(), d.radius()}, p, "side"));
  }
  const Vec3 s = d.size();
  return f(PlaneWall(boundary::Plane{Vec3::Zero(), Vec3::UnitX()}, p, "x0"),
           PlaneWall(boundary::Plane{Vec3(s.x(), 0, 0), -Vec3::UnitX()}, p, "x1"),
           PlaneWall(boundary::Plane{Vec3::Zero(), Vec3::UnitY()}, p, "y0"),
           PlaneWall(boundary::Plane{Vec3(0, s.y(), 0), -Vec3::UnitY()}, p, "y1"),
           PlaneWall(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, p, "z0"),
           PlaneWall(boundary::Plane{Vec3(0, 0, s.z()), -Vec3::UnitZ()}, p, "z1"));
}

struct ForceBalance {
  double ratio = 0.0;        ///< mean |ΣF| over free bodies / mean |F| over contacts
  double mean_stress = 0.0;  ///< [Pa], compression positive
  std::size_t contacts = 0;
};

/// The unbalanced-force ratio (header comment) and the Love–Weber mean stress after a step.
template <class Sim>
ForceBalance force_balance(const Sim& sim, double volume) {
  const core::ParticleStore& p = sim.particles();
  double unbalanced = 0.0;
  std::size_t bodies = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i] != core::kFree) continue;
    unbalanced += p.force(i).norm();
    ++bodies;
  }
  for (std::size_t b = 0; b < p.clumps.size(); ++b) {
    if (p.clumps.fixed[b]) continue;
    unbalanced += p.clumps.force[b].norm();
    ++bodies;
  }
  const auto& cl = sim.template contacts<contact::Linear>();
  double total = 0.0, virial = 0.0;
  ForceBalance out;
  for (std::size_t c = 0; c < cl.size(); ++c) {
    const contact::LinearState& s = cl.state[c];
    if (!s.active) continue;
    const Vec3 f = s.normal_force * s.normal + s.shear_force;  // on piece 2
    total += f.norm();
    virial += f.dot(p.position(cl.j[c]) - p.position(cl.i[c]));
    ++out.contacts;
  }
  const double mean_unbalanced = bodies ? unbalanced / static_cast<double>(bodies) : 0.0;
  const double mean_contact = out.contacts ? total / static_cast<double>(out.contacts) : 0.0;
  out.ratio = mean_contact > 0 ? mean_unbalanced / mean_contact : (mean_unbalanced > 0 ? 1.0 : 0.0);
  out.mean_stress = virial / (3.0 * volume);
  return out;
}

struct DemOutcome {
  core::ParticleStore store;
  std::uint64_t steps = 0;
  double dt = 0.0;
  ForceBalance balance;
};

/// Runs the store with fixed walls until done(sim, balance) or max_steps, checking every
/// `interval` steps, with dt = safety·estimate (first step: `dt0`).
template <class Done>
DemOutcome run_dem(core::ParticleStore store, const Domain& domain, const EquilibrationSpec& e, std::uint64_t max_steps,
                   double dt0, Done&& done) {
  contact::LinearParams lp;
  lp.effective_modulus = e.effective_modulus;
  lp.stiffness_ratio = e.stiffness_ratio;
  lp.friction = e.friction;
  lp.normal_damping_ratio = e.damping_ratio;
  lp.shear_damping_ratio = e.damping_ratio;
  core::GroupTable<contact::Linear> table(phase_names());
  for (std::uint16_t a = 0; a < 3; ++a)
    for (std::uint16_t b = a; b < 3; ++b) table.set_unbonded<contact::Linear>(a, b, lp);
  double r_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < store.size(); ++i) r_min = std::min(r_min, store.radius[i]);
  return with_walls(domain, lp, [&](auto... walls) {
    using Sim = Simulation<ContactLaws<contact::Linear>, integrator::CentralDifference, decltype(walls)...>;
    Sim sim(std::move(store), table, integrator::CentralDifference{e.local_damping}, std::move(walls)...);
    sim.options().check_time_step = false;  // the random start overlaps: dt0 is set above (header comment)
    sim.options().skin = 0.25 * r_min;
    DemOutcome out;
    double dt = dt0;
    out.dt = dt;
    sim.step(dt);
    ++out.steps;
    for (;;) {
      const double crit = sim.critical_time_step().critical;
      if (std::isfinite(crit)) dt = e.time_step_safety * crit;
      out.dt = dt;
      out.balance = force_balance(sim, domain.volume());
      if (out.steps >= max_steps || done(sim, out.balance)) break;
      const std::uint64_t chunk = std::min<std::uint64_t>(static_cast<std::uint64_t>(e.check_interval), max_steps - out.steps);
      for (std::uint64_t k = 0; k < chunk; ++k) sim.step(dt);
      out.steps += chunk;
    }
    out.store = std::move(sim.particles());
    return out;
  });
}

/// A safe first step before any contact exists: a tenth of a matrix ball's estimate with 14
/// contacts of the stiffest kind (its rotation limits).
inline double first_time_step(const SpecimenSpec& spec) {
  const EquilibrationSpec& e = spec.equilibration;
  const double r = std::min(spec.matrix.min_radius, spec.fiber.volume_fraction > 0 ? spec.fiber.ball_radius : 1e300);
  const double rho = std::min(spec.matrix.density, spec.fiber.density);
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double d = std::sqrt(1.0 + e.damping_ratio * e.damping_ratio) - e.damping_ratio;
  const double k = std::numbers::pi * r * e.effective_modulus / (d * d);  // ball on a wall: the stiffest contact
  return 0.1 * e.time_step_safety * std::sqrt(0.4 * m / (14.0 * k));
}

/// Largest overlap of a fibre ball with anything in a DEM run's contacts [m].
template <class Sim>
double max_fiber_contact_overlap(const Sim& sim) {
  const core::ParticleStore& p = sim.particles();
  const auto& cl = sim.template contacts<contact::Linear>();
  double worst = 0.0;
  for (std::size_t c = 0; c < cl.size(); ++c) {
    const std::uint32_t i = cl.i[c], j = cl.j[c];
    if (p.phase[i] != kFiberPhase && p.phase[j] != kFiberPhase) continue;
    worst = std::max(worst, p.radius[i] + p.radius[j] - (p.position(i) - p.position(j)).norm());
  }
  return worst;
}

/// A matrix ball of the store [m, kg/m³].
inline core::BallSpec matrix_ball(const Sphere& m, double density) {
  core::BallSpec b;
  b.position = m.center;
  b.radius = m.radius;
  b.density = density;
  b.phase = kMatrixPhase;
  return b;
}

/// Aggregates and fibres as clumps (in list order), then the matrix balls if given (null: none).
inline core::ParticleStore inclusion_store(const std::vector<Aggregate>& aggregates, const std::vector<UnitAggregate>& units,
                                           const std::vector<Fiber>& fibers, const core::ClumpTemplate& fiber_template,
                                           const SpecimenSpec& spec, const std::vector<Sphere>* matrix) {
  core::ParticleStore p;
  for (const Aggregate& g : aggregates) {
    const UnitAggregate& u = units[g.placement.template_index];
    p.add_clump(aggregate_clump_template(u, g.placement.sieve_size, spec.aggregate.density), clump_position(u, g.placement),
                clump_orientation(u, g.placement), kAggregatePhase);
  }
  for (const Fiber& f : fibers) p.add_clump(fiber_template, f.position, f.rotation, kFiberPhase);
  if (matrix)
    for (const Sphere& m : *matrix) p.add_ball(matrix_ball(m, spec.matrix.density));
  return p;
}

/// Poses of the clumps (and matrix positions, if given) back from a store made by inclusion_store.
inline void read_inclusion_store(const core::ParticleStore& p, const std::vector<UnitAggregate>& units,
                                 const core::ClumpTemplate& fiber_template, std::vector<Aggregate>& aggregates,
                                 std::vector<Fiber>& fibers, std::vector<Sphere>* matrix) {
  const core::ClumpStore& c = p.clumps;
  for (std::size_t k = 0; k < aggregates.size(); ++k) {
    const UnitAggregate& u = units[aggregates[k].placement.template_index];
    aggregates[k] = make_aggregate(u, placement_from_clump(u, aggregates[k].placement, c.body[k].position, c.body[k].orientation));
  }
  for (std::size_t k = 0; k < fibers.size(); ++k) {
    const core::RigidBody& rb = c.body[aggregates.size() + k];
    Fiber& f = fibers[k];
    f.position = rb.position;
    f.rotation = (rb.orientation * fiber_template.principal.orientation.conjugate()).normalized();
    f.balls.clear();
    const std::size_t first = c.first_pebble[aggregates.size() + k];
    for (std::uint32_t b = 0; b < c.pebble_count[aggregates.size() + k]; ++b) f.balls.push_back(p.position(first + b));
  }
  if (matrix) {
    const std::size_t first = p.size() - matrix->size();
    for (std::size_t i = 0; i < matrix->size(); ++i) (*matrix)[i].center = p.position(first + i);
  }
}

}  // namespace sfrcdem::specimen::builder_detail
