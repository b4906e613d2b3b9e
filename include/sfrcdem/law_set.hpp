#pragma once
// A compile-time set of contact laws: the first template argument of a Simulation, and the
// group table type that goes with it. A model's law set is defined once (the study's:
// sfrc_laws.hpp) and everything else — engine, io, lab tests, specimen, examples, tests —
// names that set, so adding a law is one header, one test and one line in a type list.
#include <cstddef>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/core/group_table.hpp"

namespace sfrcdem {

/// The compile-time set of contact laws of a simulation.
template <ContactLaw... Laws>
struct ContactLaws {
  static constexpr std::size_t size = sizeof...(Laws);
  /// The contact-group table over these laws.
  using Groups = core::GroupTable<Laws...>;
  /// Index of law L in the set (size if L is not in it).
  template <class L>
  static constexpr std::size_t index_of = core::law_index<L, Laws...>();
};

}  // namespace sfrcdem
