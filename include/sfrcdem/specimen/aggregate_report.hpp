#pragma once
// The builder's report on its aggregates (builder.hpp, report.hpp): the shapes placed (the
// templates' statistics per placed aggregate), the gradation achieved against the sieve curve,
// and the check that no two polyhedra overlap.
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/convex_separation.hpp"
#include "sfrcdem/specimen/gradation.hpp"
#include "sfrcdem/specimen/inclusions.hpp"
#include "sfrcdem/specimen/report.hpp"

namespace sfrcdem::specimen::builder_detail {

/// Shape statistics and achieved gradation of `aggregates` (templates null: no aggregate phase).
inline AggregateShapeReport aggregate_shape_report(const std::vector<Aggregate>& aggregates,
                                                   const AggregateTemplateSet* templates,
                                                   const std::vector<UnitAggregate>& units,
                                                   const std::vector<SievePoint>& sieve_curve) {
  AggregateShapeReport a;
  a.count = aggregates.size();
  if (templates) {
    a.per_template.assign(templates->size(), 0);
    for (const UnitAggregate& u : units) {
      a.template_pebbles.push_back(static_cast<double>(u.pebble_count));
      a.template_volume_ratio.push_back(u.volume_ratio);
    }
  }
  if (aggregates.empty()) return a;
  double v_poly = 0.0;
  for (const Aggregate& g : aggregates) v_poly += g.polyhedron_volume;
  a.elongation_min = a.flatness_min = a.sieve_size_min = 1e300;
  for (const Aggregate& g : aggregates) {
    const ShapeStatistics& st = (*templates)[g.placement.template_index].statistics();
    ++a.per_template[g.placement.template_index];
    a.elongation_mean += st.elongation, a.flatness_mean += st.flatness, a.sphericity_mean += st.sphericity;
    a.elongation_min = std::min(a.elongation_min, st.elongation), a.elongation_max = std::max(a.elongation_max, st.elongation);
    a.flatness_min = std::min(a.flatness_min, st.flatness), a.flatness_max = std::max(a.flatness_max, st.flatness);
    a.sieve_size_mean += g.placement.sieve_size;
    a.sieve_size_min = std::min(a.sieve_size_min, g.placement.sieve_size);
    a.sieve_size_max = std::max(a.sieve_size_max, g.placement.sieve_size);
  }
  const double count = static_cast<double>(aggregates.size());
  a.elongation_mean /= count, a.flatness_mean /= count, a.sphericity_mean /= count, a.sieve_size_mean /= count;
  const Gradation gradation(sieve_curve, "aggregate.sieve_curve.");
  for (const SievePoint& sp : sieve_curve) {
    double finer = 0.0;
    for (const Aggregate& g : aggregates)
      if (g.placement.sieve_size < sp.size) finer += g.polyhedron_volume;  // one of exactly that size is retained
    a.gradation.push_back({sp.size, 100.0 * gradation.mass_fraction_below(sp.size), 100.0 * finer / v_poly});
  }
  return a;
}

/// Pairs of aggregate polyhedra that overlap, and the deepest penetration [m] (exact convex test).
inline std::pair<std::size_t, double> aggregate_overlaps(const std::vector<Aggregate>& aggregates) {
  std::size_t overlaps = 0;
  double deepest = 0.0;
  for (std::size_t i = 0; i < aggregates.size(); ++i)
    for (std::size_t j = i + 1; j < aggregates.size(); ++j) {
      const Aggregate &x = aggregates[i], &y = aggregates[j];
      if ((x.shape.center - y.shape.center).norm() >= x.shape.bounding_radius + y.shape.bounding_radius) continue;
      const double sep = separation(x.shape, y.shape);
      if (sep < 0) {
        ++overlaps;
        deepest = std::max(deepest, -sep);
      }
    }
  return {overlaps, deepest};
}

}  // namespace sfrcdem::specimen::builder_detail
