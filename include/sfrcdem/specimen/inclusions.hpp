#pragma once
// The inclusions as the builder handles them (builder.hpp): an aggregate template ready for
// placement (its separating-axis shape and pebble clump at unit size), a placed aggregate and its
// clump pose, a placed fibre, and the per-pebble margins that keep the clumps' polyhedra apart.
// make_unit_aggregate prepares a template once (at unit size) from its polyhedron and pebble fill.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "sfrcdem/core/mass_properties.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/convex_separation.hpp"
#include "sfrcdem/specimen/domain.hpp"
#include "sfrcdem/specimen/pebble_fill.hpp"
#include "sfrcdem/specimen/polyhedron.hpp"
#include "sfrcdem/specimen/sphere_union.hpp"

namespace sfrcdem::specimen::builder_detail {

/// A template ready for placement: its SAT shape and its pebble clump, both at unit sieve size.
struct UnitAggregate {
  ConvexShape shape;
  PebbleClump clump;
  double union_volume = 0.0;       ///< V_union at D = 1 [-]
  double polyhedron_volume = 0.0;  ///< V at D = 1 [-]
  double inscribed = 0.0;          ///< distance from the centroid to the nearest face at D = 1 [-]
  double protrusion = 0.0;         ///< max pebble protrusion beyond the faces at D = 1 [-]
  double surface_gap = 0.0;        ///< max distance of the polyhedron surface outside the pebble union at D = 1 [-]
  /// Per pebble (clump order), the contact margin that covers its share of the polyhedron surface
  /// at D = 1 [-]: every surface sample lies within radius + margin of some pebble (pebble_margins).
  std::vector<double> pebble_margin;
  double reach = 0.0;              ///< max over pebbles of |centre − centroid| + radius at D = 1 [-]
  std::size_t pebble_count = 0;
  double volume_ratio = 0.0;       ///< V_union / V
};

struct Aggregate {
  AggregatePlacement placement;  ///< template polyhedron: body → world rotation q, centroid p
  ConvexShape shape;             ///< world
  std::vector<Sphere> pebbles;   ///< world
  double union_volume = 0.0;     ///< [m³]
  double polyhedron_volume = 0.0;
  double reach = 0.0;            ///< bounding radius of polyhedron and pebbles about its centroid [m]
};

inline Vec3 clump_position(const UnitAggregate& u, const AggregatePlacement& a) {
  return a.position + a.orientation * (a.sieve_size * u.clump.centroid_in_template);
}
inline Quat clump_orientation(const UnitAggregate& u, const AggregatePlacement& a) {
  return (a.orientation * u.clump.orientation_in_template).normalized();
}
/// The placement of the template polyhedron from a clump pose (inverse of the two above).
inline AggregatePlacement placement_from_clump(const UnitAggregate& u, const AggregatePlacement& old, const Vec3& x_c,
                                               const Quat& q_c) {
  AggregatePlacement a = old;
  a.orientation = (q_c * u.clump.orientation_in_template.conjugate()).normalized();
  a.position = x_c - a.orientation * (a.sieve_size * u.clump.centroid_in_template);
  return a;
}

inline Aggregate make_aggregate(const UnitAggregate& u, const AggregatePlacement& a) {
  Aggregate g;
  g.placement = a;
  g.shape = transformed(u.shape, a.sieve_size, a.orientation, a.position);
  const Vec3 x_c = clump_position(u, a);
  const Quat q_c = clump_orientation(u, a);
  const Mat3 r = q_c.toRotationMatrix();
  g.pebbles.reserve(u.clump.pebbles.size());
  for (const Sphere& s : u.clump.pebbles) g.pebbles.push_back({x_c + r * (a.sieve_size * s.center), a.sieve_size * s.radius});
  const double d3 = a.sieve_size * a.sieve_size * a.sieve_size;
  g.union_volume = u.union_volume * d3;
  g.polyhedron_volume = u.polyhedron_volume * d3;
  g.reach = a.sieve_size * std::max(u.shape.bounding_radius, u.reach);
  return g;
}

/// The clump template of an aggregate of sieve size D at density ρ: the unit clump scaled
/// (V ∝ D³, I ∝ ρD⁵), in its principal frame, so add_clump(t, x_c, q_c) places it.
inline core::ClumpTemplate aggregate_clump_template(const UnitAggregate& u, double sieve_size, double density) {
  core::ClumpTemplate t;
  const double d3 = sieve_size * sieve_size * sieve_size, d5 = d3 * sieve_size * sieve_size;
  t.properties.volume = u.union_volume * d3;
  t.properties.mass = density * t.properties.volume;
  t.properties.centroid = Vec3::Zero();
  t.principal.moments = density * d5 * u.clump.principal_moments;
  t.principal.orientation = Quat::Identity();
  t.properties.inertia = t.principal.moments.asDiagonal();
  t.method = core::MassIntegration::union_grid;
  for (const Sphere& s : u.clump.pebbles) {
    t.offsets.push_back(sieve_size * s.center);
    t.radii.push_back(sieve_size * s.radius);
  }
  return t;
}

struct Fiber {
  Vec3 position = Vec3::Zero();      ///< clump centre of mass [m]
  Quat rotation = Quat::Identity();  ///< fibre frame → world
  std::vector<Vec3> balls;           ///< world centres, chain order
};

/// Per-pebble contact margins of a polyhedron filled with pebbles (both at the same scale), and
/// the worst surface gap (`surface_gap`: the most the surface reaches outside the pebble union).
/// The surface is sampled on a barycentric grid of every face (spacing ≤ 1/40 of the polyhedron's
/// size, corners and edges included); each sample x must lie within r_i + m_i of some pebble i.
/// Greedy cover, deepest sample first: a sample already covered by the margins so far costs
/// nothing, otherwise the pebble needing the least margin for it (min_i |x − c_i| − r_i) takes it.
/// So most pebbles keep the small gap of the scallops next to them and only those at the corners
/// and edges act the large one — the clump is inflated much less than by one uniform margin (the
/// worst gap on every pebble), while two polyhedra touching at a surface point still have two
/// pebbles whose margins both reach that point. Deterministic (fixed order, index tie-break).
inline std::vector<double> pebble_margins(const Polyhedron& poly, const std::vector<Sphere>& pebbles, double& surface_gap) {
  struct Sample {
    Vec3 x;
    double d;
  };
  std::vector<Sample> samples;
  const auto& v = poly.vertices();
  double size = 0.0;
  for (const Vec3& a : v)
    for (const Vec3& b : v) size = std::max(size, (a - b).norm());
  const double spacing = size / 40.0;
  auto gap_to = [&](const Vec3& x, std::size_t i) { return (x - pebbles[i].center).norm() - pebbles[i].radius; };
  for (const auto& f : poly.faces()) {
    const double edge = std::max({(v[f[0]] - v[f[1]]).norm(), (v[f[1]] - v[f[2]]).norm(), (v[f[2]] - v[f[0]]).norm()});
    const int k = std::clamp(static_cast<int>(std::ceil(edge / spacing)), 8, 64);
    for (int i = 0; i <= k; ++i)
      for (int j = 0; i + j <= k; ++j) {
        const Vec3 x = (v[f[0]] * (k - i - j) + v[f[1]] * i + v[f[2]] * j) / k;
        double d = std::numeric_limits<double>::infinity();
        for (std::size_t p = 0; p < pebbles.size(); ++p) d = std::min(d, gap_to(x, p));
        samples.push_back({x, d});
      }
  }
  surface_gap = 0.0;
  for (const Sample& s : samples) surface_gap = std::max(surface_gap, s.d);
  std::vector<std::size_t> order(samples.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return samples[a].d > samples[b].d; });
  std::vector<double> margin(pebbles.size(), 0.0);
  for (std::size_t k : order) {
    const Sample& s = samples[k];
    if (s.d <= 0.0) break;  // inside the union: no margin needed (the rest are shallower)
    bool covered = false;
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t p = 0; p < pebbles.size() && !covered; ++p) {
      const double d = gap_to(s.x, p);
      if (d <= margin[p]) covered = true;
      if (d < best_d) best_d = d, best = p;
    }
    if (!covered) margin[best] = best_d;
  }
  return margin;
}

/// A template's placement data at unit size from its polyhedron and pebble fill.
inline UnitAggregate make_unit_aggregate(const Polyhedron& poly, const PebbleFill& fill) {
  UnitAggregate u;
  u.shape = convex_shape(poly);
  u.clump = principal_clump(fill);
  u.union_volume = fill.properties.volume;
  u.polyhedron_volume = poly.volume();
  u.inscribed = -poly.max_plane_distance(poly.centroid());
  u.protrusion = std::max(0.0, fill.max_protrusion);
  // How far the surface reaches outside the pebbles (the deepest scallop) and the margin of each
  // pebble that covers it, from samples on every face (corners and edges included).
  u.pebble_margin = pebble_margins(poly, fill.pebbles, u.surface_gap);
  u.pebble_count = fill.pebbles.size();
  u.volume_ratio = fill.volume_ratio;
  for (const Sphere& s : fill.pebbles) u.reach = std::max(u.reach, (s.center - poly.centroid()).norm() + s.radius);
  return u;
}

/// Every vertex and pebble of the aggregate inside the mould.
inline bool inside_mould(const Domain& d, const Aggregate& g) {
  if (d.contains(g.shape.center, g.reach)) return true;
  for (const Vec3& v : g.shape.vertices)
    if (!d.contains_point(v)) return false;
  for (const Sphere& s : g.pebbles)
    if (!d.contains(s.center, s.radius)) return false;
  return true;
}

/// Some pebble of one aggregate overlaps some pebble of the other.
inline bool pebbles_touch(const Aggregate& a, const Aggregate& b) {
  for (const Sphere& p : a.pebbles) {
    if ((p.center - b.shape.center).norm() > p.radius + b.reach) continue;
    for (const Sphere& q : b.pebbles)
      if ((p.center - q.center).norm() < p.radius + q.radius) return true;
  }
  return false;
}

}  // namespace sfrcdem::specimen::builder_detail
