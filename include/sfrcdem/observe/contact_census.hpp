#pragma once
// Contacts and intact bonds of the whole specimen and of its central core (docs/measurements.md
// §5). The study's residual-contact ratio is the census after failure over the census before
// it; the core's ratio shows the intact core that a ring of damage leaves (its Figs 17, 21).
// A contact lies where the midpoint of its two centres is; the core is the central cylinder of
// half the specimen's radius and half its length (core_radius_fraction, core_length_fraction).
#include <cstddef>

#include "sfrcdem/observe/specimen_axes.hpp"

namespace sfrcdem::observe {

struct ContactCensus {
  std::size_t contacts = 0, bonds = 0;            ///< particle–particle, whole specimen
  std::size_t core_contacts = 0, core_bonds = 0;  ///< those in the core
};

struct CoreShape {
  double radius_fraction = 0.5;  ///< core radius over the specimen's radius
  double length_fraction = 0.5;  ///< core length over the specimen's length
};

template <class Sim>
ContactCensus contact_census(const Sim& sim, const SpecimenAxes& axes, const CoreShape& core = {}) {
  const core::ParticleStore& p = sim.particles();
  const double r_core = core.radius_fraction * axes.radius, h_core = core.length_fraction * axes.half_length;
  ContactCensus n;
  sim.visit_contact_lists([&]<class L>(const auto& list, const auto&) {
    for (std::size_t c = 0; c < list.size(); ++c) {
      bool bonded = false;
      if constexpr (L::bonded) bonded = L::is_bonded(list.state[c]);
      const Vec3 m = 0.5 * (p.position(list.i[c]) + p.position(list.j[c]));
      const bool in_core = axes.radial_distance(m) <= r_core && std::abs(axes.axial_coordinate(m)) <= h_core;
      ++n.contacts, n.bonds += bonded;
      if (in_core) ++n.core_contacts, n.core_bonds += bonded;
    }
  });
  return n;
}

/// after / before, or 0 where `before` has none.
inline double ratio(std::size_t after, std::size_t before) {
  return before == 0 ? 0.0 : static_cast<double>(after) / static_cast<double>(before);
}

}  // namespace sfrcdem::observe
