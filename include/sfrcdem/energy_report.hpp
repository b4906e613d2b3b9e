#pragma once
// The energy ledger of a simulation (docs/model.md §6) assembled from what it shows: kinetic
// energy of the free bodies by phase, each contact group's stored strain and bond-strain energy
// and its dissipation tally, each wall group's, the work of the boundaries and body forces, and
// the integrator's damping and constraint work. Apart from the driver (simulation.hpp) because
// it only reads the public interface.
#include <cstdint>
#include <string>
#include <type_traits>

#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/observe/energy_ledger.hpp"

namespace sfrcdem {

template <class Sim>
observe::EnergyReport assemble_energy_report(const Sim& sim) {
  const auto& particles = sim.particles();
  const auto& groups = sim.groups();
  observe::EnergyReport r;
  r.initial = sim.initial_energy();
  r.kinetic_by_phase.assign(groups.phase_count(), 0.0);
  const core::ClumpStore& clumps = particles.clumps;
  for (std::size_t b = 0; b < clumps.size(); ++b) {
    const double e = clumps.kinetic_energy(b);
    r.kinetic += e;
    const std::uint16_t phase = particles.phase[clumps.first_pebble[b]];
    if (phase < r.kinetic_by_phase.size()) r.kinetic_by_phase[phase] += e;
  }
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (particles.fixed[i] == core::kPebble) continue;  // counted with its clump
    const double e = 0.5 * particles.mass[i] * particles.velocity(i).squaredNorm() +
                     0.5 * particles.inertia[i] * particles.angular_velocity(i).squaredNorm();
    r.kinetic += e;
    if (particles.phase[i] < r.kinetic_by_phase.size()) r.kinetic_by_phase[particles.phase[i]] += e;
  }
  r.groups.resize(groups.groups().size());
  for (std::size_t g = 0; g < r.groups.size(); ++g) {
    r.groups[g].name = groups.groups()[g].name;
    r.groups[g].dissipated = sim.dissipated_by_group()[g];
  }
  sim.visit_contact_lists([&]<class L>(const auto& cl, const auto& params) {
    for (std::size_t c = 0; c < cl.size(); ++c) {
      r.groups[cl.group[c]].strain += L::strain_energy(params[cl.params[c]], cl.state[c]);
      if constexpr (L::bonded) r.groups[cl.group[c]].bond_strain += L::bond_strain_energy(params[cl.params[c]], cl.state[c]);
    }
  });
  sim.visit_boundaries([&](const auto& b) {
    using B = std::remove_cvref_t<decltype(b)>;
    if constexpr (B::has_contacts)
      r.groups.push_back({std::string(b.name()), b.strain_energy(), 0.0, b.tally()});  // walls hold no bonds
    if constexpr (B::is_body_force) r.body_work += b.work();
    else r.boundary_work += b.work();
  });
  for (const observe::GroupEnergy& g : r.groups) {
    r.strain += g.strain;
    r.bond_strain += g.bond_strain;
    r.slip += g.dissipated.slip;
    r.dashpot += g.dissipated.dashpot;
    r.softening += g.dissipated.softening;
    r.broken += g.dissipated.broken;
    r.transition += g.dissipated.transition;
  }
  r.local_damping = sim.integrator().dissipated_energy();
  r.boundary_work += sim.integrator().constraint_work();
  // Before the first step the ledger starts from the state as it is now.
  if (!sim.ledger_started()) r.initial = r.kinetic + r.strain;
  return r;
}

}  // namespace sfrcdem
