#pragma once
// Where the placed inclusions are (builder.hpp): grids of the aggregates (bounding spheres), of
// their pebbles and of the fibre balls, and the queries every step asks of them: is a point
// inside an aggregate polyhedron or a fibre ball, how deep does a ball reach into the pebbles,
// how much does any fibre ball overlap, is an aggregate clear of the fibres. Rebuilt from the builder's lists whenever they change;
// insertion follows the lists' order, so every query visits in a fixed order.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/specimen/inclusions.hpp"
#include "sfrcdem/specimen/polyhedron.hpp"
#include "sfrcdem/specimen/sphere_grid.hpp"
#include "sfrcdem/specimen/sphere_union.hpp"

namespace sfrcdem::specimen::builder_detail {

class InclusionIndex {
 public:
  // The index refers to the aggregate list it was built from; a copy or a moved-to index refers
  // to none until its owner rebuilds it (every builder step does, before its first query).
  InclusionIndex() = default;
  InclusionIndex(const InclusionIndex& o) { *this = o; }
  InclusionIndex(InclusionIndex&& o) noexcept { *this = std::move(o); }
  InclusionIndex& operator=(const InclusionIndex& o) {
    copy_grids(o);
    aggregates_ = nullptr;
    return *this;
  }
  InclusionIndex& operator=(InclusionIndex&& o) noexcept {
    fiber_radius_ = o.fiber_radius_;
    aggregate_grid_ = std::move(o.aggregate_grid_), pebble_grid_ = std::move(o.pebble_grid_), fiber_grid_ = std::move(o.fiber_grid_);
    pebbles_ = std::move(o.pebbles_), fiber_balls_ = std::move(o.fiber_balls_), fiber_owner_ = std::move(o.fiber_owner_);
    aggregates_ = nullptr;
    return *this;
  }

  /// Grids over `box` of `aggregates` and `fibers` (fibre balls of radius `fiber_radius`); the
  /// pebble and fibre cells are sized for balls up to the larger of `matrix_radius` and
  /// `fiber_radius` [m].
  void rebuild(const Eigen::AlignedBox3d& box, const std::vector<Aggregate>& aggregates, const std::vector<Fiber>& fibers,
               double fiber_radius, double matrix_radius) {
    aggregates_ = &aggregates;
    fiber_radius_ = fiber_radius;
    double reach = 1e-6, pebble = 1e-6;
    for (const Aggregate& g : aggregates) {
      reach = std::max(reach, g.reach);
      for (const Sphere& s : g.pebbles) pebble = std::max(pebble, s.radius);
    }
    aggregate_grid_.reset(box, reach);
    const double small = std::max({matrix_radius, fiber_radius, 0.25 * pebble});
    pebble_grid_.reset(box, 2.0 * small);
    fiber_grid_.reset(box, 2.0 * std::max(fiber_radius, matrix_radius));
    pebbles_.clear();
    for (std::size_t k = 0; k < aggregates.size(); ++k) {
      const Aggregate& g = aggregates[k];
      aggregate_grid_.insert(static_cast<std::uint32_t>(k), g.shape.center, g.reach);
      for (const Sphere& s : g.pebbles) {
        pebble_grid_.insert(static_cast<std::uint32_t>(pebbles_.size()), s.center, s.radius);
        pebbles_.push_back(s);
      }
    }
    fiber_balls_.clear();
    fiber_owner_.clear();
    for (std::size_t k = 0; k < fibers.size(); ++k) add_fiber(k, fibers[k]);
  }

  /// Fibre `k`'s balls join the fibre grid.
  void add_fiber(std::size_t k, const Fiber& f) {
    for (const Vec3& c : f.balls) {
      fiber_grid_.insert(static_cast<std::uint32_t>(fiber_balls_.size()), c, fiber_radius_);
      fiber_balls_.push_back(c);
      fiber_owner_.push_back(static_cast<std::uint32_t>(k));
    }
  }

  /// Centre inside an aggregate polyhedron.
  bool in_aggregate(const Vec3& c) const {
    if (!aggregates_) throw std::logic_error("InclusionIndex: queried before rebuild() (a copied or moved index)");
    return aggregate_grid_.any(c, 0.0, [&](std::uint32_t id) {
      const Aggregate& g = (*aggregates_)[id];
      return (c - g.shape.center).norm() < g.shape.bounding_radius && g.shape.max_plane_distance(c) < 0.0;
    });
  }
  /// Deepest overlap of the ball (c, r) with an aggregate pebble [m] (≤ 0: none).
  double pebble_overlap(const Vec3& c, double r) const {
    double worst = -std::numeric_limits<double>::infinity();
    pebble_grid_.each(c, r, [&](std::uint32_t id) {
      worst = std::max(worst, r + pebbles_[id].radius - (c - pebbles_[id].center).norm());
    });
    return worst;
  }
  bool in_fiber_ball(const Vec3& c) const {
    const double r = fiber_radius_;
    return fiber_grid_.any(c, r, [&](std::uint32_t id) { return (c - fiber_balls_[id]).norm() < r; });
  }
  /// Whether the fibre ball grid holds, within r of c, a ball for which `pred(id)` is true
  /// (ids index fiber_balls() and fiber_owner()).
  template <class Pred>
  bool any_fiber_ball(const Vec3& c, double r, Pred&& pred) const {
    return fiber_grid_.any(c, r, std::forward<Pred>(pred));
  }
  /// Largest overlap of any fibre ball with an aggregate pebble or a ball of another fibre [m].
  double max_fiber_overlap() const {
    double worst = 0.0;
    const double r = fiber_radius_;
    for (std::size_t b = 0; b < fiber_balls_.size(); ++b) {
      const Vec3& c = fiber_balls_[b];
      worst = std::max(worst, pebble_overlap(c, r));
      fiber_grid_.each(c, r, [&](std::uint32_t id) {
        if (fiber_owner_[id] != fiber_owner_[b]) worst = std::max(worst, 2.0 * r - (c - fiber_balls_[id]).norm());
      });
    }
    return worst;
  }

  /// No fibre ball within r_f + `protrusion` [m] of the aggregate's polyhedron (`unit`: its
  /// template at unit size, `a`: its placement), so no pebble touches a fibre (fibres placed first).
  bool clear_of_fibers(const Aggregate& g, const Polyhedron& unit, const AggregatePlacement& a, double protrusion) const {
    if (fiber_balls_.empty()) return true;
    const double need = fiber_radius_ + protrusion;
    const Mat3 rt = a.orientation.toRotationMatrix().transpose();
    return !fiber_grid_.any(g.shape.center, g.reach + need, [&](std::uint32_t id) {
      const Vec3& x = fiber_balls_[id];
      if ((x - g.shape.center).norm() >= g.reach + need) return false;
      const double plane = g.shape.max_plane_distance(x);  // ≤ the distance to the polyhedron
      if (plane >= need) return false;
      if (plane < 0) return true;
      return a.sieve_size * unit.signed_distance(rt * (x - a.position) / a.sieve_size) < need;
    });
  }

  const std::vector<Vec3>& fiber_balls() const { return fiber_balls_; }
  const std::vector<std::uint32_t>& fiber_owner() const { return fiber_owner_; }

 private:
  void copy_grids(const InclusionIndex& o) {
    fiber_radius_ = o.fiber_radius_;
    aggregate_grid_ = o.aggregate_grid_, pebble_grid_ = o.pebble_grid_, fiber_grid_ = o.fiber_grid_;
    pebbles_ = o.pebbles_, fiber_balls_ = o.fiber_balls_, fiber_owner_ = o.fiber_owner_;
  }

  const std::vector<Aggregate>* aggregates_ = nullptr;
  double fiber_radius_ = 0.0;
  SphereGrid aggregate_grid_, pebble_grid_, fiber_grid_;
  std::vector<Sphere> pebbles_;
  std::vector<Vec3> fiber_balls_;
  std::vector<std::uint32_t> fiber_owner_;
};

}  // namespace sfrcdem::specimen::builder_detail
