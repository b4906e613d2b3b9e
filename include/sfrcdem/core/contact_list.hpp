#pragma once
// The contacts of one law, as structure of arrays: the two particles, the group and the
// parameter set, the slot of the pair in the neighbour list, and the law's history state.
// Each law's force loop runs over its own list, so every loop is homogeneous.
#include <cstdint>
#include <vector>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/neighbor/verlet_list.hpp"

namespace sfrcdem::core {

template <ContactLaw Law>
struct ContactList {
  std::vector<std::uint32_t> i, j;       ///< pieces 1 and 2 (i < j)
  std::vector<std::uint32_t> group;      ///< contact group (energy tallies)
  std::vector<std::uint32_t> params;     ///< index into the law's parameter array
  std::vector<std::uint32_t> pair;       ///< neighbour-list slot, or neighbor::kNoSlot
  std::vector<typename Law::State> state;

  std::size_t size() const { return i.size(); }

  std::size_t add(std::uint32_t a, std::uint32_t b, std::uint32_t g, std::uint32_t p, std::uint32_t slot,
                  const typename Law::State& s) {
    i.push_back(a), j.push_back(b), group.push_back(g), params.push_back(p), pair.push_back(slot);
    state.push_back(s);
    return i.size() - 1;
  }

  /// Removes contact c by moving the last one into its place; returns the old index of the
  /// moved contact (== c when c was last), so the caller can update its back-references.
  std::size_t swap_remove(std::size_t c) {
    const std::size_t last = size() - 1;
    if (c != last) {
      i[c] = i[last], j[c] = j[last], group[c] = group[last], params[c] = params[last], pair[c] = pair[last];
      state[c] = state[last];
    }
    i.pop_back(), j.pop_back(), group.pop_back(), params.pop_back(), pair.pop_back(), state.pop_back();
    return last;
  }

  std::size_t bytes() const {
    return (i.capacity() + j.capacity() + group.capacity() + params.capacity() + pair.capacity()) *
               sizeof(std::uint32_t) +
           state.capacity() * sizeof(typename Law::State);
  }
};

}  // namespace sfrcdem::core
