#pragma once
// Mean (Love–Weber) stress of an assembly from its contact forces:
//   σ = (1/V) Σ_c sym(f_c ⊗ l_c),  compression positive,
// f_c the spring force on piece 2 that contact c holds (ContactLaw::elastic_force: dashpots
// left out, so a packing at rest reads the same as one that just came to rest) and l_c the
// branch vector from the centre of body 1 to the centre of body 2 (a clump's centre of mass
// for a pebble). Exact for an assembly in equilibrium with no external loads on it; with walls
// add their forces (they are not contacts here). It is what "locked-in stress" means for a
// specimen just out of its mould.
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::observe {

/// Centre of the body particle i belongs to: its own centre for a ball, the clump's centre of mass for a pebble [m].
inline Vec3 body_centre(const core::ParticleStore& p, std::size_t i) {
  const std::int32_t b = p.body[i];
  return b == core::kNoBody ? p.position(i) : p.clumps.body[static_cast<std::size_t>(b)].position;
}

/// σ [Pa] over the volume `volume` [m³] (compression positive), from every contact of `sim`.
template <class Sim>
Mat3 mean_stress(const Sim& sim, double volume) {
  const core::ParticleStore& p = sim.particles();
  Mat3 sum = Mat3::Zero();
  sim.visit_contact_lists([&]<class L>(const auto& list, const auto& params) {
    for (std::size_t c = 0; c < list.size(); ++c) {
      const Vec3 f = L::elastic_force(params[list.params[c]], list.state[c]).force;
      sum += f * (body_centre(p, list.j[c]) - body_centre(p, list.i[c])).transpose();
    }
  });
  return 0.5 * (sum + sum.transpose()) / volume;
}

/// Its mean normal stress p = tr(σ)/3 [Pa], compression positive.
template <class Sim>
double mean_pressure(const Sim& sim, double volume) {
  return mean_stress(sim, volume).trace() / 3.0;
}

}  // namespace sfrcdem::observe
