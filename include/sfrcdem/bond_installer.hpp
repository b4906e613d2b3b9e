#pragma once
// Installing bonds on a simulation's particles (PFC `bond`): each pair gets the bonded law of
// its contact group, initialised at the current configuration (docs/contact_laws.md, stress-free
// bonding: SimulationOptions::bond_install), in place of any unbonded contact the pair has. A
// friend of Simulation: a bond is a contact the driver owns, placed in its contact set and on
// its neighbour-list slot.
#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/bond_geometry.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/neighbor/verlet_list.hpp"

namespace sfrcdem {

template <class Sim>
struct BondInstaller {
  /// A bond between particles a and b; the neighbour list must be current.
  static void install(Sim& s, std::uint32_t a, std::uint32_t b) {
    if (a == b || a >= s.particles_.size() || b >= s.particles_.size())
      throw InputError("install_bond: particles " + std::to_string(a) + " and " + std::to_string(b) +
                       " are not two particles of the simulation");
    if (a > b) std::swap(a, b);
    const std::uint32_t group = s.groups_.group(s.particles_.phase[a], s.particles_.phase[b]);
    const core::LawChoice choice = s.groups_.groups()[group].bonded;
    if (!choice.valid())
      throw InputError("contact group " + s.groups_.groups()[group].name + " has no bonded law: cannot bond particles " +
                       std::to_string(a) + " and " + std::to_string(b));
    const std::uint32_t slot = s.neighbors_.find(a, b);
    if (slot != neighbor::kNoSlot && !s.contacts_.slot_free(slot)) s.contacts_.remove_encoded(s.contacts_.at_slot(slot));
    else if (slot == neighbor::kNoSlot) s.contacts_.remove_pair_without_slot(a, b);
    const contact::ContactGeometry g = s.geometry(a, b, 0.0);
    Sim::dispatch_law(choice.law, [&]<std::size_t I>() {
      using L = typename Sim::Contacts::template Law<I>;
      if constexpr (L::bonded) {
        static_assert(BondedContactLaw<L>, "a law with bonded = true must satisfy sfrcdem::BondedContactLaw");
        typename L::State state;
        L::initialize(s.groups_.template params<I>()[choice.params], g, state,
                      contact::BondInstallation{s.options_.bond_install, contact::bond_key(s.options_.bond_seed, a, b)});
        s.contacts_.template add<I>(a, b, group, choice.params, slot, state);
      } else {
        throw InputError("the bonded law of group " + s.groups_.groups()[group].name + " is not a bonded law");
      }
    });
  }

  /// Bonds on every listed pair whose gap is ≤ `gap_tolerance` [m], whose group has a bonded
  /// law and passes `select(group_index)`, and that is not bonded yet. Returns the number.
  template <class Select>
  static std::size_t install_within(Sim& s, double gap_tolerance, Select&& select) {
    require_finite("install_bonds.gap_tolerance", gap_tolerance);
    if (s.options_.skin < gap_tolerance) s.options_.skin = 1.05 * gap_tolerance;
    s.neighbors_.invalidate();
    s.rebuild(0.0);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    const auto& offsets = s.neighbors_.offsets();
    const auto& nbr = s.neighbors_.neighbors();
    for (std::uint32_t a = 0; a < s.neighbors_.particle_count(); ++a)
      for (std::uint32_t k = offsets[a]; k < offsets[a + 1]; ++k) {
        const std::uint32_t b = nbr[k];
        const std::uint32_t group = s.groups_.group(s.particles_.phase[a], s.particles_.phase[b]);
        if (!s.groups_.groups()[group].bonded.valid() || !select(group)) continue;
        if (s.geometry(a, b, 0.0).gap > gap_tolerance) continue;
        if (!s.contacts_.slot_free(k) && s.contacts_.is_bonded(s.contacts_.at_slot(k))) continue;
        pairs.emplace_back(a, b);
      }
    // Room for every new bond at once, law by law: no reallocation while they go in (a bonded
    // specimen's bond states are its largest arrays) and no growth slack left after.
    std::vector<std::size_t> added(Sim::Contacts::law_count, 0);
    for (const auto& [a, b] : pairs)
      ++added[s.groups_.groups()[s.groups_.group(s.particles_.phase[a], s.particles_.phase[b])].bonded.law];
    Sim::Contacts::for_each_law([&]<std::size_t I>() {
      if (added[I] > 0) s.contacts_.template list<I>().reserve(s.contacts_.template list<I>().size() + added[I]);
    });
    for (const auto& [a, b] : pairs) install(s, a, b);
    return pairs.size();
  }
};

}  // namespace sfrcdem
