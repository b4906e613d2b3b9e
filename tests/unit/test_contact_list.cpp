// ContactList keeps count of the contacts that are out of particle order (add, swap_remove),
// and sort_by_pair puts them back in (i, j) order with every back-reference told.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/core/contact_list.hpp"

using namespace sfrcdem;

namespace {
using List = core::ContactList<contact::Linear>;

/// The definition, counted afresh: contacts whose pair comes before their predecessor's.
std::size_t descents(const List& l) {
  std::size_t n = 0;
  for (std::size_t c = 1; c < l.size(); ++c)
    n += std::make_pair(l.i[c], l.j[c]) < std::make_pair(l.i[c - 1], l.j[c - 1]) ? 1 : 0;
  return n;
}
}  // namespace

TEST_CASE("contact list: the out-of-order count follows every add and swap-remove, on random sequences") {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    List l;
    std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (int k = 0; k < 4000; ++k) {
      const bool add = l.size() == 0 || rng() % 3 != 0;
      if (add) {
        const std::uint32_t a = static_cast<std::uint32_t>(rng() % 200), b = a + 1 + static_cast<std::uint32_t>(rng() % 50);
        if (!pairs.insert({a, b}).second) continue;
        l.add(a, b, 0, 0, static_cast<std::uint32_t>(k), contact::Linear::State{});
      } else {
        const std::size_t c = rng() % l.size();
        pairs.erase({l.i[c], l.j[c]});
        l.swap_remove(c);
      }
      REQUIRE(l.out_of_order() == descents(l));
    }
    CHECK(l.out_of_order() > 0);  // a random sequence does scramble the list
    // Sorting: (i, j) order, the same contacts with their own data, count back to zero.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> before;
    std::map<std::uint32_t, std::pair<std::uint32_t, std::uint32_t>> pair_of_slot;  // slots are unique here
    for (std::size_t c = 0; c < l.size(); ++c) {
      before.push_back({l.i[c], l.j[c]});
      pair_of_slot[l.pair[c]] = {l.i[c], l.j[c]};
    }
    std::size_t moved = 0;
    l.sort_by_pair([&](std::size_t) { ++moved; });
    CHECK(l.out_of_order() == 0);
    CHECK(descents(l) == 0);
    CHECK(moved > 0);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> after;
    for (std::size_t c = 0; c < l.size(); ++c) after.push_back({l.i[c], l.j[c]});
    std::sort(before.begin(), before.end());
    CHECK(after == before);
    // Each contact's other columns travelled with it (its slot still names its pair).
    for (std::size_t c = 0; c < l.size(); ++c) CHECK(pair_of_slot.at(l.pair[c]) == std::make_pair(l.i[c], l.j[c]));
    // recount() on a list written directly gives the same count.
    std::swap(l.i[0], l.i[l.size() - 1]);
    std::swap(l.j[0], l.j[l.size() - 1]);
    l.recount();
    CHECK(l.out_of_order() == descents(l));
  }
}

TEST_CASE("contact list: the state arrays hold at most a quarter more than their contacts (no doubling slack)") {
  // Every size up to 20,000 contacts: the capacity never exceeds size + size/4 + 64. Doubling
  // (the standard library's growth) breaks the bound just after each power of two.
  List l;
  const contact::LinearState s;
  std::size_t worst = 0, over = 0;
  for (std::uint32_t k = 0; k < 20000; ++k) {
    l.add(k, k + 1, 0, 0, core::kNoSlot, s);
    const std::size_t n = l.size();
    for (std::size_t cap : {l.i.capacity(), l.j.capacity(), l.group.capacity(), l.params.capacity(), l.pair.capacity(),
                            l.state.capacity()}) {
      over += cap > n + n / 4 + 64 ? 1 : 0;
      worst = std::max(worst, cap - n);
    }
  }
  MESSAGE("largest unused capacity: " << worst << " contacts, at up to 20000");
  CHECK(over == 0);
  CHECK(worst <= 20000 / 4 + 64);
}

TEST_CASE("contact list: the revision changes with every change of the pairs and with nothing else") {
  // The force pass keeps its thread split while the revision stays (simulation.hpp, Seams):
  // a change of the pairs that kept the revision would leave it adding to the wrong particles.
  List l, other;
  std::set<std::uint64_t> seen{l.revision(), other.revision()};
  CHECK(seen.size() == 2);  // two lists never share a revision
  auto changed = [&] { return seen.insert(l.revision()).second; };
  for (std::uint32_t a = 0; a < 40; ++a) {
    l.add(40 - a, 41 + a, 0, 0, 0, contact::LinearState{});
    CHECK(changed());
  }
  const std::uint64_t r = l.revision();
  l.reserve(200);
  l.state[3].normal_force = 1.0;  // a state is not a pair
  CHECK(l.revision() == r);
  CHECK(l.out_of_order() > 0);
  CHECK(l.descends(5));
  l.sort_by_pair([](std::size_t) {});
  CHECK(changed());
  l.swap_remove(7);
  CHECK(changed());
  l.swap_remove(l.size() - 1);
  CHECK(changed());
  l.i[0] = 0;  // a direct write, then the recount its callers must make
  l.recount();
  CHECK(changed());
  other = l;  // a copy holds the same pairs, so it may keep the revision
  CHECK(other.revision() == l.revision());
}
