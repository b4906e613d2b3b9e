#pragma once
// Fragments of a specimen (docs/measurements.md §5, the study's V18): the connected clusters
// of bodies held together by intact bonds. A clump is one body (its pebbles are joined by
// construction); a free ball is its own body; an unbonded contact, however compressed, holds
// nothing together. Union–find over the bonded contacts, so a count costs one pass over them.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "sfrcdem/core/particle_store.hpp"

namespace sfrcdem::observe {

struct Fragment {
  std::size_t bodies = 0;     ///< bodies in the fragment (clumps count once)
  std::size_t particles = 0;  ///< balls and pebbles in it
  double mass = 0.0;          ///< real mass [kg]
};

struct FragmentCensus {
  std::vector<Fragment> fragments;  ///< largest mass first (ties: more bodies, then first particle)
  std::size_t bodies = 0;           ///< bodies in the specimen
  double mass = 0.0;                ///< the specimen's real mass [kg]

  std::size_t count() const { return fragments.size(); }
  /// Mass of the largest fragment over the specimen's (1 for an intact specimen).
  double largest_mass_fraction() const { return fragments.empty() || mass <= 0 ? 0.0 : fragments.front().mass / mass; }
  /// Fragments of at most `max_bodies` bodies (e.g. 1: bodies that have lost every bond).
  std::size_t count_up_to(std::size_t max_bodies) const {
    return static_cast<std::size_t>(std::count_if(fragments.begin(), fragments.end(),
                                                  [&](const Fragment& f) { return f.bodies <= max_bodies; }));
  }
};

namespace fragments_detail {
inline std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}
inline void join(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = find(parent, a), b = find(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);  // smallest index is the root: order-independent
}
}  // namespace fragments_detail

/// The fragments of `sim` now.
template <class Sim>
FragmentCensus fragments(const Sim& sim) {
  using namespace fragments_detail;
  const core::ParticleStore& p = sim.particles();
  const std::size_t n = p.size();
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  const auto& clumps = p.clumps;
  for (std::size_t b = 0; b < clumps.size(); ++b)
    for (std::uint32_t k = 1; k < clumps.pebble_count[b]; ++k) join(parent, clumps.first_pebble[b], clumps.first_pebble[b] + k);
  sim.visit_contact_lists([&]<class L>(const auto& list, const auto&) {
    if constexpr (L::bonded)
      for (std::size_t c = 0; c < list.size(); ++c)
        if (L::is_bonded(list.state[c])) join(parent, list.i[c], list.j[c]);
  });
  FragmentCensus census;
  std::vector<std::int64_t> slot(n, -1);
  std::vector<std::uint32_t> first;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t r = find(parent, static_cast<std::uint32_t>(i));
    if (slot[r] < 0) slot[r] = static_cast<std::int64_t>(census.fragments.size()), census.fragments.emplace_back(), first.push_back(r);
    Fragment& f = census.fragments[static_cast<std::size_t>(slot[r])];
    ++f.particles;
    const std::int32_t b = p.body[i];
    const bool body_root = b == core::kNoBody || clumps.first_pebble[static_cast<std::size_t>(b)] == i;
    if (body_root) {
      ++f.bodies, ++census.bodies;
      const double m = b == core::kNoBody ? p.mass[i] : clumps.real_mass[static_cast<std::size_t>(b)];
      f.mass += m, census.mass += m;
    }
  }
  std::vector<std::size_t> order(census.fragments.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Fragment &fa = census.fragments[a], &fb = census.fragments[b];
    if (fa.mass != fb.mass) return fa.mass > fb.mass;
    if (fa.bodies != fb.bodies) return fa.bodies > fb.bodies;
    return first[a] < first[b];
  });
  std::vector<Fragment> sorted;
  sorted.reserve(order.size());
  for (std::size_t k : order) sorted.push_back(census.fragments[k]);
  census.fragments = std::move(sorted);
  return census;
}

}  // namespace sfrcdem::observe
