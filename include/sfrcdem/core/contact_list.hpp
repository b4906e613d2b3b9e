#pragma once
// The contacts of one law, as structure of arrays: the two particles, the group and the
// parameter set, the slot of the pair in the neighbour list, and the law's history state.
// Each law's force loop runs over its own list, so every loop is homogeneous.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include "sfrcdem/core/neighbor_slot.hpp"

namespace sfrcdem::core {

/// A number no contact list has had since the program started (ContactList::revision).
inline std::uint64_t next_contact_list_revision() {
  static std::atomic<std::uint64_t> last{0};
  return last.fetch_add(1, std::memory_order_relaxed) + 1;
}

/// `Law` is a ContactLaw (concepts.hpp); the engine that composes the lists checks it, so core
/// stays below the contact laws.
template <class Law>
struct ContactList {
  std::vector<std::uint32_t> i, j;       ///< pieces 1 and 2 (i < j)
  std::vector<std::uint32_t> group;      ///< contact group (energy tallies)
  std::vector<std::uint32_t> params;     ///< index into the law's parameter array
  std::vector<std::uint32_t> pair;       ///< neighbour-list slot, or kNoSlot
  std::vector<typename Law::State> state;

  std::size_t size() const { return i.size(); }

  std::size_t add(std::uint32_t a, std::uint32_t b, std::uint32_t g, std::uint32_t p, std::uint32_t slot,
                  const typename Law::State& s) {
    // Grow by a quarter, not the library's doubling: a bonded specimen's lists are filled once
    // and then hardly grow, and doubling would leave up to half the state (the largest array of
    // a bonded run) allocated and unused.
    if (i.size() == i.capacity()) reserve(i.size() + i.size() / 4 + 64);
    i.push_back(a), j.push_back(b), group.push_back(g), params.push_back(p), pair.push_back(slot);
    state.push_back(s);
    out_of_order_ += descends(size() - 1) ? 1 : 0;
    revision_ = next_contact_list_revision();
    return i.size() - 1;
  }

  /// Room for `n` contacts in every column.
  void reserve(std::size_t n) {
    i.reserve(n), j.reserve(n), group.reserve(n), params.reserve(n), pair.reserve(n), state.reserve(n);
  }

  /// Removes contact c by moving the last one into its place; returns the old index of the
  /// moved contact (== c when c was last), so the caller can update its back-references.
  std::size_t swap_remove(std::size_t c) {
    const std::size_t last = size() - 1;
    // The count of out-of-order contacts changes only at c, c + 1 and the end.
    const std::size_t before = descends(c) + (c + 1 < last && descends(c + 1)) + (c != last && descends(last));
    if (c != last) {
      i[c] = i[last], j[c] = j[last], group[c] = group[last], params[c] = params[last], pair[c] = pair[last];
      state[c] = state[last];
    }
    i.pop_back(), j.pop_back(), group.pop_back(), params.pop_back(), pair.pop_back(), state.pop_back();
    out_of_order_ = out_of_order_ - before + descends(c) + descends(c + 1);
    revision_ = next_contact_list_revision();
    return last;
  }

  /// Contacts whose pair (i, j) comes before their predecessor's: 0 for a list in particle
  /// order. Kept up to date by add and swap_remove; recount() after writing the arrays directly.
  std::size_t out_of_order() const { return out_of_order_; }
  void recount() {
    out_of_order_ = 0;
    for (std::size_t c = 1; c < size(); ++c) out_of_order_ += descends(c) ? 1 : 0;
    revision_ = next_contact_list_revision();
  }

  /// Changes whenever the pairs (i, j) may have changed: add, swap_remove, sort_by_pair and
  /// recount (which a caller writing the arrays directly must call) take a value no list has had,
  /// so what is derived from the pairs can be kept while it stays the same.
  std::uint64_t revision() const { return revision_; }

  /// Puts the contacts in (i, j) order, the order of the particles (pairs are unique, so the
  /// order is one whatever the sort); calls moved(new index) for every contact that moved.
  template <class Moved>
  void sort_by_pair(Moved&& moved) {
    const std::size_t m = size();
    std::vector<std::uint32_t> order(m);
    for (std::size_t c = 0; c < m; ++c) order[c] = static_cast<std::uint32_t>(c);
    std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
      return i[x] != i[y] ? i[x] < i[y] : j[x] < j[y];
    });
    auto permute = [&](auto& v) {
      auto copy = v;
      for (std::size_t c = 0; c < m; ++c) v[c] = copy[order[c]];
    };
    permute(i), permute(j), permute(group), permute(params), permute(pair), permute(state);
    out_of_order_ = 0;
    revision_ = next_contact_list_revision();
    for (std::size_t c = 0; c < m; ++c)
      if (order[c] != c) moved(c);
  }

  /// Whether contact c's pair comes before contact c − 1's (false for c = 0 or past the end).
  bool descends(std::size_t c) const {
    return c > 0 && c < size() && (i[c] < i[c - 1] || (i[c] == i[c - 1] && j[c] < j[c - 1]));
  }

  std::size_t bytes() const {
    return (i.capacity() + j.capacity() + group.capacity() + params.capacity() + pair.capacity()) *
               sizeof(std::uint32_t) +
           state.capacity() * sizeof(typename Law::State);
  }

 private:
  std::size_t out_of_order_ = 0;
  std::uint64_t revision_ = next_contact_list_revision();
};

}  // namespace sfrcdem::core
