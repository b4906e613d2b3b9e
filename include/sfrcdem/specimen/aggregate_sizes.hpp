#pragma once
// Step 1's size list (builder.hpp): sieve sizes and templates for a target union volume of
// aggregates, largest first. Sizes follow the gradation; since the templates' union volumes
// differ from the mean the sizes were drawn for, the total is corrected with aggregates of the
// finest class, sized so as not to overshoot, until the remainder is below half the smallest
// aggregate (then the closer of stopping or one more).
#include <algorithm>
#include <cmath>
#include <vector>

#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/gradation.hpp"
#include "sfrcdem/specimen/inclusions.hpp"
#include "sfrcdem/specimen/random.hpp"

namespace sfrcdem::specimen::builder_detail {

/// Placements (template, sieve size; no position yet) whose pebble-union volumes sum to about
/// `target` [m³], sorted by decreasing size; `units` are the templates' unit-size data.
inline std::vector<AggregatePlacement> aggregate_sizes(const AggregateTemplateSet& templates,
                                                       const std::vector<UnitAggregate>& units,
                                                       const Gradation& gradation, double target, Rng& rng) {
  std::vector<AggregatePlacement> list = templates.draw_for_volume(rng, gradation, target);
  auto union_volume = [&](const AggregatePlacement& a) {
    return units[a.template_index].union_volume * a.sieve_size * a.sieve_size * a.sieve_size;
  };
  double total = 0.0;
  for (const AggregatePlacement& a : list) total += union_volume(a);
  const double d_min = gradation.min_size();
  const double fine_fraction = gradation.mass_fraction_below(gradation.points()[1].size);
  while (total > target && !list.empty()) {  // too much: drop the smallest while that is closer
    const double v = union_volume(list.back());
    if (std::abs(total - v - target) >= std::abs(total - target)) break;
    total -= v;
    list.pop_back();
  }
  for (int guard = 0; total < target && guard < 100000; ++guard) {
    AggregatePlacement a = templates.draw(rng, d_min);
    const double unit = units[a.template_index].union_volume;
    const double d_drawn = gradation.size_at_mass_fraction(uniform01(rng) * fine_fraction);
    const double d_fit = std::cbrt((target - total) / unit);
    if (d_fit < d_min) {  // the remainder is smaller than any aggregate
      if (target - total > 0.5 * unit * d_min * d_min * d_min) {
        a.sieve_size = d_min;
        list.push_back(a);
        total += union_volume(a);
      }
      break;
    }
    a.sieve_size = std::min(d_drawn, d_fit);
    list.push_back(a);
    total += union_volume(a);
  }
  std::stable_sort(list.begin(), list.end(),
                   [](const AggregatePlacement& x, const AggregatePlacement& y) { return x.sieve_size > y.sieve_size; });
  return list;
}

}  // namespace sfrcdem::specimen::builder_detail
