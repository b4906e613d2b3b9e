#pragma once
// What a Simulation writes to resume bit for bit, and the checks on reading it back
// (io/checkpoint.hpp puts it in a sealed, atomically written file): the clock and the ledger's
// start, each group's dissipation tally, the particles, every contact with its state, the
// integrator, the boundaries and the crack log. A friend of Simulation: the state it saves is
// the driver's private state, and no one else writes it.
#include <cstddef>
#include <string>
#include <tuple>
#include <type_traits>

#include "sfrcdem/core/error.hpp"

namespace sfrcdem {

template <class Sim>
struct SimulationCheckpoint {
  /// The reader must be a Simulation of the same type, group table and boundaries.
  template <class Writer>
  static void save(const Sim& s, Writer& w) {
    w.string(Sim::checkpoint_signature());
    w.value(s.time_), w.value(s.steps_), w.value(s.ledger_started_), w.value(s.initial_energy_), w.value(s.options_.skin);
    w.vector(s.tallies_);
    s.particles_.save(w);
    s.contacts_.save(w);
    s.integrator_.save(w);
    std::apply([&](const auto&... b) { (b.save(w), ...); }, s.boundaries_);
    s.cracks_.save(w);
  }

  template <class Reader>
  static void load(Sim& s, Reader& r) {
    r.expect(Sim::checkpoint_signature());
    r.value(s.time_), r.value(s.steps_), r.value(s.ledger_started_), r.value(s.initial_energy_), r.value(s.options_.skin);
    r.vector(s.tallies_);
    if (s.tallies_.size() != s.groups_.groups().size()) r.fail("its contact groups differ from this simulation's");
    s.particles_.load(r);
    // Indices read from the file are checked before anything uses them (io/binary.hpp).
    for (std::size_t i = 0; i < s.particles_.size(); ++i)
      if (s.particles_.phase[i] >= s.groups_.phase_count())
        r.fail("particle " + std::to_string(i) + " has a phase this simulation's group table does not have");
    s.contacts_.load(r, s.particles_.size(), s.tallies_.size(),
                     [&]<std::size_t I>() { return s.groups_.template params<I>().size(); });
    s.integrator_.load(r);
    std::apply([&](auto&... b) { (b.load(r), ...); }, s.boundaries_);
    std::apply([&](auto&... b) {  // boundaries that hold contacts check their particle indices
      ([&](auto& x) {
        if constexpr (std::remove_cvref_t<decltype(x)>::has_contacts) x.check_loaded(s.particles_.size(), r);
      }(b), ...);
    }, s.boundaries_);
    s.cracks_.load(r);
    s.neighbors_.invalidate();  // rebuilt (and contacts re-attached) at the next step
  }
};

}  // namespace sfrcdem
