#pragma once
// The policy contracts. Every hook the engine (simulation.hpp) calls is named here with its
// signature, and the engine calls each one unconditionally: a policy that lacks a hook, or
// spells one differently (`on_neighbour_rebuild`), is not a model of its concept and fails
// to compile where it is plugged in, instead of being silently skipped. Compile-time choices
// are traits read by value (`Integ::clears_forces`, `B::is_body_force`, `B::has_contacts`).
// Checked by static_asserts in simulation.hpp and in tests/unit/test_concepts.cpp.
#include <concepts>
#include <cstddef>
#include <string_view>
#include <vector>

#include "sfrcdem/contact/bond_geometry.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/io/binary.hpp"

namespace sfrcdem {

/// A contact law: parameters per contact group, history per contact, one force function.
/// Laws are stateless types; everything that changes lives in State.
template <class L>
concept ContactLaw = requires(const typename L::Params& p, const contact::ContactGeometry& g,
                              typename L::State& s, const typename L::State& cs, double dt,
                              contact::EnergyTally& tally) {
  { L::name } -> std::convertible_to<std::string_view>;
  { L::bonded } -> std::convertible_to<bool>;
  { p.validate(std::string_view{}) };
  { L::initialize(p, g, s) };
  { L::force(p, g, s, dt, tally) } -> std::same_as<contact::ContactForce>;
  { L::keeps_contact(p, g, cs) } -> std::convertible_to<bool>;
  /// The contact's last half step when the engine ends it (keeps_contact was false).
  { L::release(p, g, cs, tally) };
  { L::strain_energy(p, cs) } -> std::convertible_to<double>;
  { L::stiffness(p, cs) } -> std::same_as<contact::ContactStiffness>;
  { L::elastic_force(p, cs) } -> std::same_as<contact::ContactForce>;
  { L::start_at_rest(p, g, s) };
  /// g_r [m]: the law engages at gap ≤ g_r, so the neighbour search reaches that far.
  { L::reference_gap(p) } -> std::convertible_to<double>;
};

/// A contact law that can carry a bond: installed by the engine (install_bond) in one of the
/// BondInstall modes (with the pair's key for per-bond draws), created unbonded when its group
/// meets a new pair, asked whether the bond still holds (bond counts, residual-contact ratio),
/// and asked for its force with a break record, which on the step it breaks goes with the bond
/// radius to the crack log.
template <class L>
concept BondedContactLaw = ContactLaw<L> && L::bonded &&
    requires(const typename L::Params& p, const contact::ContactGeometry& g, typename L::State& s,
             const typename L::State& cs, contact::BondInstallation how, double dt, contact::EnergyTally& tally,
             contact::BondBreak& broken) {
      { L::initialize(p, g, s, how) };
      { L::initialize_unbonded(p, g, s) };
      { L::is_bonded(cs) } -> std::convertible_to<bool>;
      /// The step's force that also fills `broken` (pending true) on the step the bond breaks.
      { L::force(p, g, s, dt, tally, broken) } -> std::same_as<contact::ContactForce>;
      { L::bond_radius(cs) } -> std::convertible_to<double>;
      /// The part of strain_energy held by the intact bond (PFC's pbstrain) [J]; the ledger
      /// reports it as bond strain energy beside the linear springs' strain energy.
      { L::bond_strain_energy(p, cs) } -> std::convertible_to<double>;
    };

/// The integrator split of mesa_pd: kick/drift before the forces, kick after; `start` once
/// before the first step; the fastest particle's speed² of the last drift (the engine's cheap
/// neighbour-list staleness bound); `clears_forces`: whether pre_force zeroes the particle forces
/// (then the engine clears only the clumps' direct loads).
template <class I, class Store>
concept Integrator = requires(I& integrator, const I& ci, Store& store, double dt, io::BinaryWriter& w,
                              io::BinaryReader& r) {
  { I::synchronized_velocities } -> std::convertible_to<bool>;
  { I::clears_forces } -> std::convertible_to<bool>;
  { integrator.start(store, dt) };
  { integrator.set_threads(1) };  // threads of its particle passes; results must not depend on it
  { integrator.pre_force(store, dt) };
  { integrator.post_force(store, dt) };
  { ci.max_speed_squared() } -> std::convertible_to<double>;
  { ci.dissipated_energy() } -> std::convertible_to<double>;
  { ci.constraint_work() } -> std::convertible_to<double>;
  { ci.save(w) };
  { integrator.load(r) };
};

/// A boundary that holds contacts of its own (walls, bar ends): the ledger lists it as a group.
/// `check_loaded`: after a checkpoint is read, its contacts name only particles that exist.
template <class B>
concept ContactBoundary = requires(const B& cb, std::size_t particles, io::BinaryReader& r) {
  { cb.name() } -> std::convertible_to<std::string_view>;
  { cb.tally() } -> std::convertible_to<contact::EnergyTally>;
  { cb.strain_energy() } -> std::convertible_to<double>;
  { cb.check_loaded(particles, r) };
};

/// A boundary adds forces to particles after the contact forces and reports the work it did.
/// `prime` sets its forces before the first step; `on_neighbor_rebuild` refreshes its contact
/// candidates; `add_stiffness` adds its contacts to the time-step estimate; `is_body_force`
/// books its work as E_body (else E_boundary); `has_contacts` requires ContactBoundary too;
/// `set_threads`: threads of its per-particle passes (results must not depend on it).
template <class B, class Store>
concept Boundary = requires(B& b, const B& cb, Store& store, const Store& cstore, double t, double dt,
                            double skin, std::vector<double>& k, io::BinaryWriter& w, io::BinaryReader& r) {
  { B::is_body_force } -> std::convertible_to<bool>;
  { B::has_contacts } -> std::convertible_to<bool>;
  { b.set_threads(1) };
  { b.prime(store, dt) };
  { b.apply(store, t, dt) };
  { cb.work() } -> std::convertible_to<double>;
  { b.on_neighbor_rebuild(cstore, skin) };
  { cb.add_stiffness(cstore, k, k) };
  { cb.save(w) };
  { b.load(r) };
  { cb.bytes() } -> std::convertible_to<std::size_t>;
} && (!B::has_contacts || ContactBoundary<B>);

}  // namespace sfrcdem
