#pragma once
// The simulation's contacts: one ContactList per law (core/contact_list.hpp), and per slot of
// the neighbour list the contact that pair has, if any, encoded as (law, index) in 32 bits
// (4 bits of law, 28 of index). Adding, removing and re-sorting keep the two in step, so the
// driver (simulation.hpp) never edits one without the other.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/core/contact_list.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/neighbor/verlet_list.hpp"

namespace sfrcdem {

template <ContactLaw... Laws>
class ContactSet {
 public:
  static constexpr std::size_t law_count = sizeof...(Laws);
  static_assert(law_count >= 1 && law_count < 16, "between 1 and 15 contact laws");
  static constexpr std::uint32_t kNoContact = std::numeric_limits<std::uint32_t>::max();
  template <std::size_t I>
  using Law = std::tuple_element_t<I, std::tuple<Laws...>>;

  static constexpr std::uint32_t encode(std::size_t law, std::size_t c) {
    return static_cast<std::uint32_t>(law << 28 | c);
  }
  /// Calls f.template operator()<I>() for every law index, in order.
  template <class F>
  static void for_each_law(F&& f) {
    [&]<std::size_t... I>(std::index_sequence<I...>) { (f.template operator()<I>(), ...); }(
        std::make_index_sequence<law_count>{});
  }
  /// Calls f.template operator()<I>() for the runtime law index `law`.
  template <class F>
  static void dispatch_law(std::size_t law, F&& f) {
    core::GroupTable<Laws...>::visit_law(law, std::forward<F>(f));
  }

  template <std::size_t I>
  core::ContactList<Law<I>>& list() { return std::get<I>(lists_); }
  template <std::size_t I>
  const core::ContactList<Law<I>>& list() const { return std::get<I>(lists_); }

  std::size_t size() const {
    std::size_t n = 0;
    for_each_law([&]<std::size_t I>() { n += list<I>().size(); });
    return n;
  }

  // ---- neighbour-list slots --------------------------------------------------------------
  /// After a neighbour-list build: every slot empty, then attach() each contact to its slot.
  void reset_slots(std::size_t slots) { slot_contact_.assign(slots, kNoContact); }
  /// Contact c of law I has pair slot `slot` (neighbor::kNoSlot: not listed). Distinct contacts
  /// have distinct slots, so contacts may be attached from several threads.
  template <std::size_t I>
  void attach(std::size_t c, std::uint32_t slot) {
    list<I>().pair[c] = slot;
    if (slot != neighbor::kNoSlot) slot_contact_[slot] = encode(I, c);
  }
  /// The encoded contact of slot k, or kNoContact.
  std::uint32_t at_slot(std::uint32_t k) const { return slot_contact_[k]; }
  bool slot_free(std::uint32_t k) const { return slot_contact_[k] == kNoContact; }

  // ---- adding and removing ---------------------------------------------------------------
  template <std::size_t I>
  std::size_t add(std::uint32_t a, std::uint32_t b, std::uint32_t group, std::uint32_t params, std::uint32_t slot,
                  const typename Law<I>::State& s) {
    const std::size_t c = list<I>().add(a, b, group, params, slot, s);
    if (slot != neighbor::kNoSlot) slot_contact_[slot] = encode(I, c);
    return c;
  }
  template <std::size_t I>
  void remove(std::size_t c) {
    auto& cl = list<I>();
    if (cl.pair[c] != neighbor::kNoSlot) slot_contact_[cl.pair[c]] = kNoContact;
    const std::size_t moved = cl.swap_remove(c);
    if (moved != c && cl.pair[c] != neighbor::kNoSlot) slot_contact_[cl.pair[c]] = encode(I, c);
  }
  void remove_encoded(std::uint32_t code) {
    dispatch_law(code >> 28, [&]<std::size_t I>() { remove<I>(code & 0x0FFFFFFFu); });
  }
  /// Removes the contact of pair (a, b), a < b, that is not in the neighbour list (a bonded
  /// pair far apart), if there is one.
  void remove_pair_without_slot(std::uint32_t a, std::uint32_t b) {
    for_each_law([&]<std::size_t I>() {
      auto& cl = list<I>();
      for (std::size_t c = 0; c < cl.size(); ++c)
        if (cl.i[c] == a && cl.j[c] == b) {
          remove<I>(c);
          return;
        }
    });
  }
  /// Puts law I's list back in particle order (ContactList::sort_by_pair), slots following.
  template <std::size_t I>
  void sort_by_pair() {
    auto& cl = list<I>();
    cl.sort_by_pair([&](std::size_t c) {
      if (cl.pair[c] != neighbor::kNoSlot) slot_contact_[cl.pair[c]] = encode(I, c);
    });
  }

  // ---- counts ----------------------------------------------------------------------------
  /// Is the encoded contact an intact bond?
  bool is_bonded(std::uint32_t code) const {
    bool bonded = false;
    dispatch_law(code >> 28, [&]<std::size_t I>() {
      if constexpr (Law<I>::bonded) bonded = Law<I>::is_bonded(list<I>().state[code & 0x0FFFFFFFu]);
    });
    return bonded;
  }
  /// Intact bonds per contact group (of `groups` groups).
  std::vector<std::size_t> bond_count_by_group(std::size_t groups) const {
    std::vector<std::size_t> n(groups, 0);
    for_each_law([&]<std::size_t I>() {
      if constexpr (Law<I>::bonded) {
        const auto& cl = list<I>();
        for (std::size_t c = 0; c < cl.size(); ++c) n[cl.group[c]] += Law<I>::is_bonded(cl.state[c]) ? 1 : 0;
      }
    });
    return n;
  }
  /// Contacts per contact group, bonded or not.
  std::vector<std::size_t> contact_count_by_group(std::size_t groups) const {
    std::vector<std::size_t> n(groups, 0);
    for_each_law([&]<std::size_t I>() {
      for (std::uint32_t g : list<I>().group) ++n[g];
    });
    return n;
  }
  std::size_t bond_count() const {
    std::size_t n = 0;
    for_each_law([&]<std::size_t I>() {
      if constexpr (Law<I>::bonded) {
        const auto& cl = list<I>();
        for (std::size_t c = 0; c < cl.size(); ++c) n += Law<I>::is_bonded(cl.state[c]) ? 1 : 0;
      }
    });
    return n;
  }

  // ---- checkpoint ------------------------------------------------------------------------
  template <class Writer>
  void save(Writer& w) const {
    for_each_law([&]<std::size_t I>() {
      const auto& cl = list<I>();
      w.vector(cl.i), w.vector(cl.j), w.vector(cl.group), w.vector(cl.params), w.vector(cl.state);
    });
  }
  /// Reads what save wrote and checks every index against the simulation it goes into:
  /// `particles`, `groups`, and `param_count(I)` parameter sets of law I. Slots are left
  /// detached (the next neighbour build re-attaches them).
  template <class Reader, class ParamCount>
  void load(Reader& r, std::size_t particles, std::size_t groups, ParamCount&& param_count) {
    for_each_law([&]<std::size_t I>() {
      auto& cl = list<I>();
      r.vector(cl.i), r.vector(cl.j), r.vector(cl.group), r.vector(cl.params), r.vector(cl.state);
      const std::size_t m = cl.i.size(), n_params = param_count.template operator()<I>();
      if (cl.j.size() != m || cl.group.size() != m || cl.params.size() != m || cl.state.size() != m)
        r.fail("contacts: arrays of different lengths");
      for (std::size_t c = 0; c < m; ++c)
        if (cl.i[c] >= cl.j[c] || cl.j[c] >= particles || cl.group[c] >= groups || cl.params[c] >= n_params)
          r.fail("contact " + std::to_string(c) + " names particles, a group or parameters that do not exist");
      cl.pair.assign(cl.i.size(), neighbor::kNoSlot);
      cl.recount();
    });
  }

  std::size_t bytes() const {
    std::size_t b = slot_contact_.capacity() * sizeof(std::uint32_t);
    for_each_law([&]<std::size_t I>() { b += list<I>().bytes(); });
    return b;
  }

 private:
  std::tuple<core::ContactList<Laws>...> lists_;
  std::vector<std::uint32_t> slot_contact_;  ///< per neighbour-list slot: encoded (law, contact)
};

}  // namespace sfrcdem
