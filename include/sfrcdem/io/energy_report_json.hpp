#pragma once
// The energy ledger (observe/energy_ledger.hpp) as results.json writes it: every term in joules,
// the balance's residual, and the contact terms by group, so every program reports the same keys.
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/observe/energy_ledger.hpp"

namespace sfrcdem::io {

/// One group's contact terms [J]: its stored strain energy and what its contacts dissipated.
inline Json energy_terms_json(const observe::GroupEnergy& g) {
  return {{"strain", g.strain},
          {"bond_strain", g.bond_strain},
          {"slip", g.dissipated.slip},
          {"dashpot", g.dissipated.dashpot},
          {"softening", g.dissipated.softening},
          {"broken", g.dissipated.broken},
          {"transition", g.dissipated.transition}};
}

/// The ledger's terms [J] with `residual` (input − stored − dissipated) and `by_group`.
inline Json energy_report_json(const observe::EnergyReport& e) {
  Json groups = Json::object();
  for (const observe::GroupEnergy& g : e.groups) groups[g.name] = energy_terms_json(g);
  return {{"kinetic", e.kinetic},
          {"strain", e.strain},
          {"bond_strain", e.bond_strain},
          {"slip", e.slip},
          {"dashpot", e.dashpot},
          {"softening", e.softening},
          {"broken", e.broken},
          {"transition", e.transition},
          {"local_damping", e.local_damping},
          {"boundary_work", e.boundary_work},
          {"body_work", e.body_work},
          {"initial", e.initial},
          {"residual", e.residual()},
          {"by_group", groups}};
}

}  // namespace sfrcdem::io
