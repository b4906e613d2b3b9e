#pragma once
// The critical time step of a simulation (docs/model.md §4.5), from its current contacts and
// boundaries: dt_crit = min over free bodies of √(m_i/k_tran) and √(I_i/k_rot), with each
// body's stiffnesses summed over its contacts (a clump over its pebbles' contacts). Apart from
// the driver (simulation.hpp) because it only reads what the simulation shows: particles,
// contact lists with their parameters, boundaries.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/simulation_options.hpp"

namespace sfrcdem {

/// dt_crit of `sim` (any Simulation) and the particle that limits it; sim.critical_time_step()
/// calls this.
template <class Sim>
TimeStepEstimate estimate_critical_time_step(const Sim& sim) {
  const core::ParticleStore& particles = sim.particles();
  const std::size_t n = particles.size();
  std::vector<double> kt(n, 0.0), kr(n, 0.0), ks(n, 0.0), kb(n, 0.0);
  sim.visit_contact_lists([&]<class L>(const auto& cl, const auto& params) {
    for (std::size_t c = 0; c < cl.size(); ++c) {
      const contact::ContactStiffness s = L::stiffness(params[cl.params[c]], cl.state[c]);
      const std::uint32_t a = cl.i[c], b = cl.j[c];
      kt[a] += s.translational, kt[b] += s.translational;
      ks[a] += s.shear, ks[b] += s.shear;
      kb[a] += s.rotational, kb[b] += s.rotational;
      kr[a] += s.rotational + s.shear * particles.radius[a] * particles.radius[a];
      kr[b] += s.rotational + s.shear * particles.radius[b] * particles.radius[b];
    }
  });
  sim.visit_boundaries([&](const auto& b) { b.add_stiffness(particles, kt, kr); });
  TimeStepEstimate e;
  // A clump sums its pebbles' stiffnesses. Rotation is bounded per principal axis a: a force
  // on a pebble's surface has a lever about a of at most the centre's distance from the axis
  // plus the radius. (One lever |d_p| + r_p for all axes would pair a long fibre's small
  // moment about its own axis with its half length: ~(L/r)² too small a step.)
  const core::ClumpStore& clumps = particles.clumps;
  for (std::size_t b = 0; b < clumps.size(); ++b) {
    if (clumps.fixed[b]) continue;
    double k_t = 0.0;
    Vec3 k_r = Vec3::Zero();
    for (std::uint32_t k = 0; k < clumps.pebble_count[b]; ++k) {
      const std::size_t i = clumps.first_pebble[b] + k;
      const Vec3& d = clumps.offset[clumps.first_offset[b] + k];  // body (principal) frame
      k_t += kt[i];
      for (int a = 0; a < 3; ++a) {
        const double lever = std::sqrt(std::max(0.0, d.squaredNorm() - d[a] * d[a])) + particles.radius[i];
        k_r[a] += kb[i] + (ks[i] + kt[i]) * lever * lever;
      }
    }
    const std::size_t first = clumps.first_pebble[b];
    if (k_t > 0) {
      const double t = std::sqrt(clumps.body[b].mass / k_t);
      if (t < e.critical) e = {t, first, false};
    }
    for (int a = 0; a < 3; ++a)
      if (k_r[a] > 0) {
        const double t = std::sqrt(clumps.body[b].principal_inertia[a] / k_r[a]);
        if (t < e.critical) e = {t, first, true};
      }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (particles.fixed[i] != core::kFree) continue;
    if (kt[i] > 0) {
      const double t = std::sqrt(particles.inertial_mass(i) / kt[i]);
      if (t < e.critical) e = {t, i, false};
    }
    if (kr[i] > 0) {
      const double t = std::sqrt(particles.density_scale[i] * particles.inertia[i] / kr[i]);
      if (t < e.critical) e = {t, i, true};
    }
  }
  return e;
}

}  // namespace sfrcdem
