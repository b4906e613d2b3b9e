#pragma once
// The policy contracts. Every policy is a small type checked against one of these concepts
// where it is plugged in (simulation.hpp) and by static_asserts in tests/unit/test_concepts.cpp.
#include <concepts>
#include <string_view>

#include "sfrcdem/contact/bond_geometry.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"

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
  { L::strain_energy(p, cs) } -> std::convertible_to<double>;
  { L::stiffness(p, cs) } -> std::same_as<contact::ContactStiffness>;
  { L::elastic_force(p, cs) } -> std::same_as<contact::ContactForce>;
  { L::start_at_rest(p, g, s) };
};

/// A contact law that can carry a bond: installed by the engine (install_bond) in one of the
/// BondInstall modes (with the pair's key for per-bond draws), created unbonded when its group meets a new pair, and asked whether the
/// bond still holds (bond counts, residual-contact ratio).
template <class L>
concept BondedContactLaw = ContactLaw<L> && L::bonded &&
    requires(const typename L::Params& p, const contact::ContactGeometry& g, typename L::State& s,
             const typename L::State& cs, contact::BondInstallation how) {
      { L::initialize(p, g, s, how) };
      { L::initialize_unbonded(p, g, s) };
      { L::is_bonded(cs) } -> std::convertible_to<bool>;
    };

/// The integrator split of mesa_pd: kick/drift before the forces, kick after.
template <class I, class Store>
concept Integrator = requires(I& integrator, Store& store, double dt) {
  { integrator.pre_force(store, dt) };
  { integrator.post_force(store, dt) };
  { I::synchronized_velocities } -> std::convertible_to<bool>;
  { integrator.dissipated_energy() } -> std::convertible_to<double>;
  { integrator.constraint_work() } -> std::convertible_to<double>;
};

/// A boundary adds forces to particles after the contact forces and reports the work it did.
template <class B, class Store>
concept Boundary = requires(B& boundary, Store& store, double t, double dt) {
  { boundary.apply(store, t, dt) };
  { boundary.work() } -> std::convertible_to<double>;
};

}  // namespace sfrcdem
