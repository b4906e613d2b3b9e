#pragma once
// The SFRC specimen builder: the study's seven steps (docs/study.md §4; docs/specimen.md).
//   1. Aggregates. Templates (aggregate_shape.hpp) are filled with pebbles once, at unit size.
//      Sizes follow the sieve curve (largest first) until the union volume reaches the target
//      fraction; each aggregate gets a template, a uniform rotation, and random positions until
//      one fits: inside the mould (vertices and pebbles), and separated from every placed
//      aggregate by at least min_gap along some separating axis of the exact convex-polyhedron
//      test (face normals of both, then cross products of edge pairs; bounding-sphere grid first).
//      With aggregate.placement_scale s < 1 they are placed at s × their size and then grown to
//      full size in stages of the static relaxation of step 4 (grow_aggregates): compaction past
//      the ~0.33 where random placement stalls in the study's mould.
//   2. Fibres. N_f = round(φ_f V / V_fibre). Each gets a direction from the spec's distribution
//      (isotropic or axial von Mises–Fisher) and a roll, then random positions until it fits: all
//      balls inside the mould, no ball centre inside an aggregate polyhedron, and at most
//      initial_overlap_ratio·r_f of overlap with aggregate pebbles and other fibres. Drawing the
//      direction first and searching only the position keeps the direction distribution exactly
//      the spec's (rejecting directions would favour those that fit more easily).
//   3. Settle. Aggregates and fibres as rigid clumps, fixed walls, linear frictionless contacts:
//      a DEM run until no fibre overlaps an aggregate or a fibre by more than
//      fiber_overlap_tolerance·r_f (or settle_max_steps). Fibres that still do, or whose ball
//      centre entered an aggregate, are deleted and replaced by new ones placed with that
//      tolerance as the overlap limit, so the fibre fraction stays on target.
//   4. Matrix. The matrix volume V_m = V − V_agg − V_fibre balls; radii uniform in
//      [r_min, r_max] are drawn until Σ V_ball = (1 − n)·V_m (closest count), so the porosity is
//      the target by construction. Balls start at random positions (no centre inside an
//      aggregate or a fibre ball) at a reduced radius s₀·r. A static relaxation (StaticPacker:
//      FIRE on the elastic energy of frictionless linear contacts with the DEM's stiffness, over
//      the balls and the rigid aggregate and fibre clumps) grows the radii to full size in stages,
//      then a radius servo scales all matrix radii toward the target locked-in stress, within
//      matrix.porosity_tolerance of the target porosity. Then a DEM run with everything free
//      (linear contacts with friction, local damping, fixed walls) until the mean unbalanced-force
//      ratio is below the target,
//        ratio = mean over free bodies of |ΣF| / mean over ball–ball contacts of |F|
//      (free bodies: matrix balls, aggregate and fibre clumps; wall forces count in ΣF).
//      Balls whose centre is then inside an aggregate or a fibre ball are deleted.
//      (Frictionless packings near jamming creep for tens of thousands of DEM steps; FIRE does
//      the rearranging at a tenth of the cost per iteration, and friction then settles the DEM
//      run in hundreds of steps: docs/specimen.md §1.)
//   5. Labels: every matrix ball is a body of its own (Specimen::body).
//   6. Fibres become flexible clusters: clumps dissolved into balls, each link to be bonded.
//   7. Grouping: bonds for every pair with gap ≤ bond_gap_ratio·min(r) in the bonded groups of
//      Table 1 (matrix–matrix and matrix–aggregate: parallel bond; fibre–matrix: soft bond) and
//      every fibre link (parallel bond); fibre–fibre between fibres, fibre–aggregate and
//      aggregate–aggregate stay unbonded (linear). The laws come from the group table given to
//      make_simulation (io::study_group_table()).
//
// Time step of the DEM runs: safety × the engine's estimate (Simulation::critical_time_step, per
// principal axis for clumps), recomputed every check_interval steps; the engine's own check is off
// because the first step runs on dt0, before any contact exists to estimate from.
//
// Every random choice comes from derive_seed(spec.seed, stream) (specimen.hpp, SeedStream), and
// every loop runs in a fixed order, so the same spec gives the same specimen bit for bit.
//
// The builder's parts (namespace builder_detail) are headers of their own: domain.hpp (the mould),
// sphere_grid.hpp, convex_separation.hpp, inclusions.hpp, free_space.hpp, static_packer.hpp and
// dem_run.hpp; this one keeps the steps.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "sfrcdem/boundary/wall.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/core/mass_properties.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/integrator/central_difference.hpp"
#include "sfrcdem/simulation.hpp"
#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/convex_separation.hpp"
#include "sfrcdem/specimen/dem_run.hpp"
#include "sfrcdem/specimen/domain.hpp"
#include "sfrcdem/specimen/fiber.hpp"
#include "sfrcdem/specimen/free_space.hpp"
#include "sfrcdem/specimen/gradation.hpp"
#include "sfrcdem/specimen/inclusions.hpp"
#include "sfrcdem/specimen/pebble_fill.hpp"
#include "sfrcdem/specimen/random.hpp"
#include "sfrcdem/specimen/report.hpp"
#include "sfrcdem/specimen/specimen.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"
#include "sfrcdem/specimen/sphere_grid.hpp"
#include "sfrcdem/specimen/sphere_union.hpp"
#include "sfrcdem/specimen/static_packer.hpp"

namespace sfrcdem::specimen {

struct BuildOptions {
  bool progress = false;  ///< stage lines on stderr
};

/// Builds a specimen step by step (header comment). build() runs every step; the step functions
/// are public so that tests can look at the state between steps.
class SpecimenBuilder {
 public:
  using Aggregate = builder_detail::Aggregate;
  using Fiber = builder_detail::Fiber;

  explicit SpecimenBuilder(SpecimenSpec spec, BuildOptions options = {})
      : spec_(std::move(spec)), options_(options), domain_(spec_.domain) {
    spec_.validate();
    start_ = std::chrono::steady_clock::now();
  }

  const SpecimenSpec& spec() const { return spec_; }
  const std::vector<Aggregate>& aggregates() const { return aggregates_; }
  const std::vector<Fiber>& fibers() const { return fibers_; }
  const std::vector<Sphere>& matrix() const { return matrix_; }
  const std::vector<builder_detail::UnitAggregate>& unit_aggregates() const { return units_; }
  const SpecimenReport& report() const { return report_; }

  /// All seven steps.
  Specimen build() {
    prepare_templates();
    if (spec_.fiber.placement == FiberPlacement::after_aggregates) {
      place_aggregates();
      place_fibers();
    } else {
      place_fibers();
      place_aggregates();
    }
    settle_inclusions();
    place_matrix();
    equilibrate();
    return finish();
  }

  /// Templates and their pebble fills, once each at unit size.
  void prepare_templates() {
    const auto t0 = now();
    units_.clear();
    if (spec_.aggregate.volume_fraction > 0) {
      templates_.emplace(make_templates(spec_));
      for (std::size_t k = 0; k < templates_->size(); ++k) {
        const Polyhedron& poly = (*templates_)[k].polyhedron();
        const PebbleFill fill = fill_with_pebbles(poly, spec_.aggregate.pebble_fill);
        builder_detail::UnitAggregate u;
        u.shape = builder_detail::convex_shape(poly);
        u.clump = principal_clump(fill);
        u.union_volume = fill.properties.volume;
        u.polyhedron_volume = poly.volume();
        u.inscribed = -poly.max_plane_distance(poly.centroid());
        u.protrusion = std::max(0.0, fill.max_protrusion);
        // How far the surface reaches outside the pebbles (the deepest scallop) and the margin of
        // each pebble that covers it, from samples on every face (corners and edges included).
        u.pebble_margin = builder_detail::pebble_margins(poly, fill.pebbles, u.surface_gap);
        if (options_.progress)
          std::fprintf(stderr, "  template %zu: surface gap %.4g, protrusion %.4g, inscribed %.4g of D\n", k,
                       u.surface_gap, u.protrusion, u.inscribed);
        u.pebble_count = fill.pebbles.size();
        u.volume_ratio = fill.volume_ratio;
        for (const Sphere& s : fill.pebbles) u.reach = std::max(u.reach, (s.center - poly.centroid()).norm() + s.radius);
        units_.push_back(std::move(u));
      }
    }
    stage("templates", t0);
  }

  /// Step 1.
  void place_aggregates() {
    using namespace builder_detail;
    const auto t0 = now();
    aggregates_.clear();
    const double target = spec_.aggregate.volume_fraction * domain_.volume();
    if (target <= 0) return stage("aggregates", t0);
    if (units_.empty()) prepare_templates();
    const Gradation gradation(spec_.aggregate.sieve_curve, "aggregate.sieve_curve.");
    Rng rng(derive_seed(spec_.seed, kAggregateStream));
    std::vector<AggregatePlacement> list = templates_->draw_for_volume(rng, gradation, target);
    // The templates' union volumes differ from the mean the sizes were drawn for: correct the
    // total with aggregates of the finest class, sized so as not to overshoot, until the
    // remainder is below half the smallest aggregate (then the closer of stopping or one more).
    auto union_volume = [&](const AggregatePlacement& a) {
      return units_[a.template_index].union_volume * a.sieve_size * a.sieve_size * a.sieve_size;
    };
    double total = 0.0;
    for (const AggregatePlacement& a : list) total += union_volume(a);
    const double d_min = gradation.min_size();
    const double fine_fraction = gradation.mass_fraction_below(spec_.aggregate.sieve_curve[1].size);
    while (total > target && !list.empty()) {  // too much: drop the smallest while that is closer
      const double v = union_volume(list.back());
      if (std::abs(total - v - target) >= std::abs(total - target)) break;
      total -= v;
      list.pop_back();
    }
    for (int guard = 0; total < target && guard < 100000; ++guard) {
      AggregatePlacement a = templates_->draw(rng, d_min);
      const double unit = units_[a.template_index].union_volume;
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
    // Compaction (aggregate.placement_scale < 1): placed at the reduced size, grown afterwards.
    const double s_a = spec_.aggregate.placement_scale;
    std::vector<double> full_size;
    if (s_a < 1.0)
      for (AggregatePlacement& a : list) full_size.push_back(a.sieve_size), a.sieve_size *= s_a;

    Rng pos(derive_seed(spec_.seed, kPositionStream));
    rebuild_inclusion_grids();  // the fibres, if they came first
    double reach_max = 0.0;
    for (const AggregatePlacement& a : list)
      reach_max = std::max(reach_max, a.sieve_size * std::max(units_[a.template_index].shape.bounding_radius,
                                                             units_[a.template_index].reach));
    SphereGrid grid(domain_.box(), std::max(reach_max, 1e-6));
    const double gap = spec_.aggregate.min_gap;
    double inscribed_min = 1e300, inscribed_max = 0.0;
    for (const UnitAggregate& u : units_)
      inscribed_min = std::min(inscribed_min, u.inscribed), inscribed_max = std::max(inscribed_max, u.inscribed);
    double h = 0.5 * list.back().sieve_size * inscribed_min;
    const Eigen::AlignedBox3d box = domain_.box();
    while (box.volume() / (h * h * h) > 8e6) h *= 1.26;  // bound the field's memory
    FreeSpace free(box, h);
    // Fibre balls (placed first) are taken space too; a centroid needs its inscribed radius from
    // them, so they enter with their radius less the gap that may_fit adds for aggregates.
    for (const Vec3& c : fiber_balls_)
      free.add_ball(c, spec_.fiber.ball_radius - gap, list.front().sieve_size * inscribed_max + gap);
    double placed_volume = 0.0;
    const long long cheap_cap = 1000LL * spec_.aggregate.max_attempts;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const AggregatePlacement& a = list[k];
      const UnitAggregate& u = units_[a.template_index];
      const double margin = std::min(a.sieve_size * u.inscribed, 0.49 * spec_.domain.smallest_dimension());
      const double clearance = a.sieve_size * u.inscribed + gap;
      bool done = false;
      long long cheap = 0;
      for (int attempt = 0; attempt < spec_.aggregate.max_attempts && !done && cheap < cheap_cap;) {
        AggregatePlacement c = a;
        c.position = domain_.sample(pos, margin);
        if (!free.may_fit(c.position, clearance)) {
          ++cheap;
          continue;
        }
        ++attempt;
        Aggregate g = make_aggregate(u, c);
        if (!inside_mould(g)) continue;
        const bool blocked = grid.any(g.shape.center, g.reach + gap, [&](std::uint32_t id) {
          const Aggregate& o = aggregates_[id];
          if ((o.shape.center - g.shape.center).norm() >= o.reach + g.reach + gap) return false;
          if (!separated(g.shape, o.shape, gap)) return true;
          // Pebbles protrude past the faces by up to t; check them when the gap does not cover it.
          const double t = a.sieve_size * u.protrusion + o.placement.sieve_size * units_[o.placement.template_index].protrusion;
          return gap < t + 1e-12 && pebbles_touch(g, o);
        });
        if (blocked || !clear_of_fibers(g, u, c)) continue;
        grid.insert(static_cast<std::uint32_t>(aggregates_.size()), g.shape.center, g.reach);
        // Later aggregates are no larger, so their clearance is at most this reach.
        free.add((*templates_)[c.template_index].polyhedron(), c, a.sieve_size * u.shape.bounding_radius,
                 a.sieve_size * inscribed_max + gap);
        placed_volume += g.union_volume;
        aggregates_.push_back(std::move(g));
        done = true;
      }
      if (!done) {
        throw InputError("aggregate.volume_fraction " + detail::format_value(spec_.aggregate.volume_fraction) +
                         " cannot be reached: aggregate " + std::to_string(k + 1) + " of " + std::to_string(list.size()) +
                         " (sieve size " + detail::format_value(a.sieve_size) + " m) found no free place in " +
                         std::to_string(spec_.aggregate.max_attempts) + " random positions (fraction placed " +
                         detail::format_value(placed_volume / domain_.volume()) +
                         "); lower the fraction, widen the sieve curve, reduce aggregate.min_gap, or lower "
                         "aggregate.placement_scale (placement at reduced size, then growth)");
      }
      if (options_.progress && (k + 1) % 50 == 0)
        std::fprintf(stderr, "  aggregates: %zu/%zu placed\n", k + 1, list.size());
    }
    stage("aggregates", t0);
    if (!full_size.empty()) grow_aggregates(full_size);
  }

  /// Step 1, compaction: the aggregates, placed at placement_scale × their sieve size, grow to
  /// full size (`full`, in aggregates_ order) in growth_stages stages of the static relaxation
  /// (StaticPacker, FIRE), as free rigid clumps together with the fibres placed before them. Each
  /// aggregate's contacts act its margin early — the most its polyhedron reaches outside its
  /// pebbles (sampled on every face), plus half of min_gap — against other aggregates and the
  /// walls, so that with no contact left the polyhedra are apart (by about min_gap) and every
  /// vertex is inside the mould. Fibre balls meet the pebbles themselves (the surface gap,
  /// ≤ 0.05 D, is below r_f for the study's sizes, so a touching ball's centre stays outside the
  /// polyhedron; step 3 checks it). A stage ends when no contact is deeper than 1e-4 of the
  /// smaller sphere, or after growth_stage_iterations (the last stage 4×); a jammed growth (an
  /// overlap above fiber_overlap_tolerance left) is an InputError. No random choice of its own.
  void grow_aggregates(const std::vector<double>& full) {
    using namespace builder_detail;
    const auto t0 = now();
    const AggregateSpec& as = spec_.aggregate;
    StaticPacker packer(domain_, spec_.equilibration.effective_modulus);
    packer.set_wall_margins(true);
    for (std::size_t k = 0; k < aggregates_.size(); ++k) {
      const AggregatePlacement& a = aggregates_[k].placement;
      const UnitAggregate& u = units_[a.template_index];
      std::vector<double> margins(u.pebble_margin.size());
      for (std::size_t p = 0; p < margins.size(); ++p) margins[p] = full[k] * u.pebble_margin[p] + 0.5 * as.min_gap;
      packer.add_clump(aggregate_clump_template(u, full[k], as.density), clump_position(u, a), clump_orientation(u, a),
                       false, margins, true);
    }
    for (const Fiber& f : fibers_)
      packer.add_clump(fiber_template_, f.position, (f.rotation * fiber_template_.principal.orientation).normalized());
    StaticPacker::Result res;
    int iterations = 0;
    for (int k = 1; k <= as.growth_stages; ++k) {
      const bool last = k == as.growth_stages;
      packer.set_clump_scale(as.placement_scale + (1.0 - as.placement_scale) * k / as.growth_stages);
      // Done when nothing is left deeper than 1e-4 of the smaller sphere inside a margin: the
      // margins hold half of min_gap each, so the polyhedra stay apart.
      res = packer.minimize(0.0, last ? 4 * as.growth_stage_iterations : as.growth_stage_iterations, nullptr, 1e-4);
      iterations += res.iterations;
      if (options_.progress)
        std::fprintf(stderr, "  aggregate growth: stage %d/%d, %d iterations, %zu contacts left, max overlap %.3g\n", k,
                     as.growth_stages, res.iterations, res.contacts, res.max_overlap);
    }
    report_.aggregate_growth_iterations = static_cast<std::size_t>(iterations);
    report_.aggregate_growth_contacts = res.contacts;
    if (res.max_overlap > spec_.equilibration.fiber_overlap_tolerance) {
      throw InputError("aggregate.volume_fraction " + detail::format_value(as.volume_fraction) +
                       " cannot be reached by growth: the aggregates (and fibres) jammed before full size (" +
                       std::to_string(res.contacts) + " contacts left, max overlap " +
                       detail::format_value(res.max_overlap) +
                       " of the smaller radius); lower the fraction or aggregate.placement_scale, or raise "
                       "aggregate.growth_stages or aggregate.growth_stage_iterations");
    }
    for (std::size_t k = 0; k < aggregates_.size(); ++k) {
      AggregatePlacement a = aggregates_[k].placement;
      const UnitAggregate& u = units_[a.template_index];
      a.sieve_size = full[k];
      aggregates_[k] = make_aggregate(u, placement_from_clump(u, a, packer.position(k), packer.orientation(k)));
    }
    fibers_from_packer(packer);
    rebuild_inclusion_grids();
    progress("grew " + std::to_string(aggregates_.size()) + " aggregates from scale " +
             detail::format_value(as.placement_scale) + " in " + std::to_string(iterations) + " iterations, " +
             std::to_string(res.contacts) + " margin contacts left (max overlap " + detail::format_value(res.max_overlap) +
             " of r)");
    stage("aggregate_growth", t0);
  }

  /// Step 2.
  void place_fibers() {
    const auto t0 = now();
    fibers_.clear();
    fiber_rng_.seed(derive_seed(spec_.seed, kFiberStream));
    const FiberSpec& f = spec_.fiber;
    target_fibers_ = f.volume_fraction > 0
                         ? static_cast<std::size_t>(std::llround(f.volume_fraction * domain_.volume() / f.fiber_volume()))
                         : 0;
    if (target_fibers_ == 0) return stage("fibers", t0);
    fiber_template_ = fiber_clump_template(FiberGeometry::from(f), f.density);
    fiber_local_ = local_centres();
    rebuild_inclusion_grids();
    add_fibers(target_fibers_, f.initial_overlap_ratio * f.ball_radius);
    stage("fibers", t0);
  }

  /// Step 3.
  void settle_inclusions() {
    using namespace builder_detail;
    const auto t0 = now();
    const FiberSpec& f = spec_.fiber;
    const EquilibrationSpec& e = spec_.equilibration;
    const double tol = e.fiber_overlap_tolerance * f.ball_radius;
    rebuild_inclusion_grids();
    if (!fibers_.empty() && e.settle_max_steps > 0 && max_fiber_overlap() > tol) {
      core::ParticleStore store = make_store(false);
      const DemOutcome out = run_dem(std::move(store), domain_, e, static_cast<std::uint64_t>(e.settle_max_steps),
                                     first_time_step(), [&](const auto& sim, const ForceBalance&) {
                                       return max_fiber_contact_overlap(sim) <= tol;
                                     });
      report_.settle_steps = out.steps;
      read_back(out.store, false);
      progress("settled aggregates and fibres in " + std::to_string(out.steps) + " steps");
    }
    // Fibres that still overlap an aggregate or another fibre, or sit inside an aggregate, go;
    // new ones with that tolerance as the limit take their place.
    rebuild_inclusion_grids();
    std::vector<char> keep(fibers_.size(), 1);
    const double r = f.ball_radius;
    for (std::size_t k = 0; k < fibers_.size(); ++k) {
      for (const Vec3& c : fibers_[k].balls) {
        const bool bad = ball_in_aggregate(c) || pebble_overlap(c, r) > tol ||
                         fiber_grid_.any(c, r, [&](std::uint32_t id) {
                           const std::uint32_t o = fiber_owner_[id];
                           return o < k && keep[o] && 2.0 * r - (c - fiber_balls_[id]).norm() > tol;
                         });
        if (bad) {
          keep[k] = 0;
          break;
        }
      }
    }
    std::vector<Fiber> kept;
    for (std::size_t k = 0; k < fibers_.size(); ++k) {
      if (keep[k]) kept.push_back(std::move(fibers_[k]));
      else ++report_.fibers_deleted;
    }
    fibers_ = std::move(kept);
    rebuild_inclusion_grids();
    if (fibers_.size() < target_fibers_) {
      report_.fibers_replaced = target_fibers_ - fibers_.size();
      add_fibers(target_fibers_ - fibers_.size(), tol);
    }
    stage("settle", t0);
  }

  /// Step 4, first half: radii at the target porosity, random positions, geometric packing
  /// (growth, then the radius scale that brings the locked-in stress to the target within the
  /// porosity window).
  void place_matrix() {
    using namespace builder_detail;
    const auto t0 = now();
    matrix_.clear();
    const MatrixSpec& m = spec_.matrix;
    const EquilibrationSpec& e = spec_.equilibration;
    const double space = matrix_space();
    const double target = (1.0 - m.target_porosity) * space;
    Rng rng(derive_seed(spec_.seed, kMatrixStream));
    const UniformRadius radius = m.radius();
    std::vector<double> r;
    double total = 0.0;
    for (;;) {  // the count whose volume is closest to the target
      const double ri = radius.sample(rng);
      const double v = 4.0 / 3.0 * std::numbers::pi * ri * ri * ri;
      if (total + v > target && std::abs(total + v - target) >= std::abs(total - target)) break;
      r.push_back(ri);
      total += v;
      if (total >= target) break;
    }
    // Initial positions at the reduced radius s₀·r: a solids fraction of about 0.3 where they start.
    const double fill = total / space;
    const double s0 = std::min(0.95, std::cbrt(0.3 / std::max(fill, 1e-9)));
    rebuild_inclusion_grids();
    std::vector<Vec3> x;
    x.reserve(r.size());
    for (double ri : r) {
      Vec3 c;
      for (int attempt = 0;; ++attempt) {
        c = domain_.sample(rng, s0 * ri);
        if (!ball_in_aggregate(c) && !inside_fiber_ball(c)) break;
        if (attempt > 100000) throw SimulationError("matrix: no free place for a matrix ball (the inclusions fill the mould)");
      }
      x.push_back(c);
    }
    StaticPacker packer(domain_, e.effective_modulus);
    for (const Aggregate& g : aggregates_) {
      const UnitAggregate& u = units_[g.placement.template_index];
      // Free, with the margin that keeps their polyhedra apart (holding them instead jams the
      // matrix looser and traps balls in the narrow voids between them).
      std::vector<double> margins(u.pebble_margin.size());
      for (std::size_t p = 0; p < margins.size(); ++p) margins[p] = g.placement.sieve_size * u.pebble_margin[p];
      packer.add_clump(aggregate_clump_template(u, g.placement.sieve_size, spec_.aggregate.density),
                       clump_position(u, g.placement), clump_orientation(u, g.placement), false, margins, false);
    }
    for (const Fiber& f : fibers_)
      packer.add_clump(fiber_template_, f.position, (f.rotation * fiber_template_.principal.orientation).normalized());
    const std::size_t first_ball = packer.body_count();
    for (std::size_t i = 0; i < r.size(); ++i) packer.add_ball(x[i], r[i], m.density);
    int iterations = 0;
    StaticPacker::Result res;
    // Growth: each stage relaxed loosely (the balls are still far from touching for most of it).
    for (int k = 1; k < e.packing_stages; ++k) {
      packer.set_scale(s0 + (1.0 - s0) * k / e.packing_stages);
      res = packer.minimize(std::min(0.1, 10 * e.packing_force_ratio), e.packing_stage_iterations);
      iterations += res.iterations;
    }
    // At full size, with the radius servo toward the target stress inside the porosity window.
    StaticPacker::PressureControl control;
    const bool servo = e.target_stress > 0 && m.porosity_tolerance > 0 && !r.empty();
    if (servo) {
      const double solid = total / space;  // 1 − n at s = 1
      control.target = e.target_stress;
      control.s_min = std::cbrt((1.0 - std::min(1.0, m.target_porosity + m.porosity_tolerance)) / solid);
      control.s_max = std::cbrt((1.0 - std::max(0.0, m.target_porosity - m.porosity_tolerance)) / solid);
      // Measured on dense packings of these balls: dp/ds ≈ 0.56 E* (p from 10 to 40 MPa when the
      // porosity falls from 0.39 to 0.38 at E* = 10 GPa); the servo steps by its inverse.
      control.gain = 1.0 / (0.56 * e.effective_modulus);
    }
    packer.set_scale(1.0);
    res = packer.minimize(e.packing_force_ratio, e.packing_max_iterations, servo ? &control : nullptr);
    iterations += res.iterations;
    if (servo) {
      const double miss = res.pressure - control.target;
      report_.porosity_window_reached = std::abs(miss) > control.tolerance * control.target &&
                                        (miss > 0 ? packer.scale() <= control.s_min : packer.scale() >= control.s_max);
    }
    report_.radius_scale = packer.scale();
    report_.packing_iterations = static_cast<std::size_t>(iterations);
    report_.packing_max_overlap = res.max_overlap;
    report_.packing_pressure = res.pressure;
    report_.packing_force_ratio = res.ratio;
    // The relaxed state: clump poses back into the aggregates and fibres, and the matrix balls.
    for (std::size_t k = 0; k < aggregates_.size(); ++k) {
      const UnitAggregate& u = units_[aggregates_[k].placement.template_index];
      aggregates_[k] =
          make_aggregate(u, placement_from_clump(u, aggregates_[k].placement, packer.position(k), packer.orientation(k)));
    }
    fibers_from_packer(packer);
    for (std::size_t i = 0; i < r.size(); ++i)
      matrix_.push_back({packer.position(first_ball + i), packer.ball_radius(first_ball + i)});
    progress("packed " + std::to_string(r.size()) + " matrix balls in " + std::to_string(iterations) +
             " iterations: radius scale " + detail::format_value(packer.scale()) + ", pressure " +
             detail::format_value(res.pressure) + " Pa, ratio " + detail::format_value(res.ratio) + ", max overlap " +
             detail::format_value(res.max_overlap) + " of r");
    stage("matrix_packing", t0);
  }

  /// Step 4, second half: the DEM run to equilibrium, then deletion of balls inside inclusions.
  void equilibrate() {
    using namespace builder_detail;
    const auto t0 = now();
    const EquilibrationSpec& e = spec_.equilibration;
    report_.unbalanced_force_ratio_target = e.unbalanced_force_ratio;
    if (!matrix_.empty() && e.max_steps > 0) {
      core::ParticleStore store = make_store(true);
      std::uint64_t last = 0;
      const auto t_run = now();
      const DemOutcome out = run_dem(std::move(store), domain_, e, static_cast<std::uint64_t>(e.max_steps),
                                     first_time_step(), [&](const auto& sim, const ForceBalance& b) {
                                       if (options_.progress && sim.step_count() - last >= 2000) {
                                         last = sim.step_count();
                                         std::fprintf(stderr, "  equilibration: step %llu, ratio %.3g, %.1f s\n",
                                                      static_cast<unsigned long long>(last), b.ratio, seconds_since(t_run));
                                       }
                                       return b.ratio < e.unbalanced_force_ratio;
                                     });
      report_.equilibration_steps = out.steps;
      report_.equilibration_time_step = out.dt;
      report_.unbalanced_force_ratio = out.balance.ratio;
      report_.mean_stress = out.balance.mean_stress;
      report_.equilibrium_reached = out.balance.ratio < e.unbalanced_force_ratio;
      read_back(out.store, true);
      progress("equilibrated in " + std::to_string(out.steps) + " steps, ratio " +
               detail::format_value(out.balance.ratio));
    }
    // Balls whose centre ended inside an aggregate or a fibre ball are deleted (docs/study.md §4.4).
    rebuild_inclusion_grids();
    std::vector<Sphere> kept;
    for (const Sphere& s : matrix_) {
      if (ball_in_aggregate(s.center) || inside_fiber_ball(s.center)) ++report_.matrix_balls_deleted;
      else kept.push_back(s);
    }
    matrix_ = std::move(kept);
    stage("equilibration", t0);
  }

  /// Steps 5–7 and the report.
  Specimen finish() {
    const auto t0 = now();
    Specimen s;
    s.spec = spec_;
    core::ParticleStore& p = s.particles;
    const FiberSpec& f = spec_.fiber;
    std::int32_t label = 0;
    for (std::size_t k = 0; k < aggregates_.size(); ++k) {
      const Aggregate& g = aggregates_[k];
      const builder_detail::UnitAggregate& u = units_[g.placement.template_index];
      const std::size_t clump = p.add_clump(
          builder_detail::aggregate_clump_template(u, g.placement.sieve_size, spec_.aggregate.density),
          builder_detail::clump_position(u, g.placement), builder_detail::clump_orientation(u, g.placement),
          kAggregatePhase);
      AggregateRecord rec;
      rec.template_index = static_cast<std::uint32_t>(g.placement.template_index);
      rec.clump = static_cast<std::uint32_t>(clump);
      rec.sieve_size = g.placement.sieve_size;
      const Quat& q = g.placement.orientation;
      rec.orientation[0] = q.w(), rec.orientation[1] = q.x(), rec.orientation[2] = q.y(), rec.orientation[3] = q.z();
      for (int d = 0; d < 3; ++d) rec.position[d] = g.placement.position[d];
      s.aggregates.push_back(rec);
      for (std::size_t i = s.body.size(); i < p.size(); ++i) s.body.push_back(label), s.fiber.push_back(-1);
      ++label;
    }
    // Step 6: fibres as rigid clumps, then dissolved into free balls (flexible clusters) from the
    // last to the first, so no clump index moves; their links are bonded below.
    std::vector<std::size_t> fiber_clumps;
    for (std::size_t k = 0; k < fibers_.size(); ++k) {
      const std::size_t first = p.size();
      fiber_clumps.push_back(p.add_clump(fiber_template_, fibers_[k].position, fibers_[k].rotation, kFiberPhase));
      s.fibers.push_back({static_cast<std::uint32_t>(first), static_cast<std::uint32_t>(p.size() - first)});
      for (std::size_t i = first; i < p.size(); ++i) s.body.push_back(label), s.fiber.push_back(static_cast<std::int32_t>(k));
      ++label;
    }
    for (std::size_t k = fiber_clumps.size(); k-- > 0;) p.dissolve_clump(fiber_clumps[k], f.density);
    // Step 5: each matrix ball a body of its own.
    for (const Sphere& m : matrix_) {
      core::BallSpec b;
      b.position = m.center;
      b.radius = m.radius;
      b.density = spec_.matrix.density;
      b.phase = kMatrixPhase;
      p.add_ball(b);
      s.body.push_back(label++), s.fiber.push_back(-1);
    }
    // Step 7: bonds and contacts by group.
    group(s);
    stage("grouping", t0);
    fill_report(s);
    s.report = report_;
    return s;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static Clock::time_point now() { return Clock::now(); }
  static double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(now() - t).count(); }
  void stage(const std::string& name, Clock::time_point t0) {
    const double s = seconds_since(t0);
    report_.stage_times.push_back({name, s});
    progress(name + " done in " + detail::format_value(s) + " s");
  }
  void progress(const std::string& what) const {
    if (options_.progress) std::fprintf(stderr, "build_specimen: %s\n", what.c_str());
  }

  // ---- inclusion tests ----------------------------------------------------------------------------

  bool inside_mould(const Aggregate& g) const {
    if (domain_.contains(g.shape.center, g.reach)) return true;
    for (const Vec3& v : g.shape.vertices)
      if (!domain_.contains_point(v)) return false;
    for (const Sphere& s : g.pebbles)
      if (!domain_.contains(s.center, s.radius)) return false;
    return true;
  }
  static bool pebbles_touch(const Aggregate& a, const Aggregate& b) {
    for (const Sphere& p : a.pebbles) {
      if ((p.center - b.shape.center).norm() > p.radius + b.reach) continue;
      for (const Sphere& q : b.pebbles)
        if ((p.center - q.center).norm() < p.radius + q.radius) return true;
    }
    return false;
  }

  /// No fibre ball within r_f + protrusion of the aggregate's polyhedron, so no pebble touches a
  /// fibre (fibres placed first).
  bool clear_of_fibers(const Aggregate& g, const builder_detail::UnitAggregate& u, const AggregatePlacement& a) const {
    if (fiber_balls_.empty()) return true;
    const double r = spec_.fiber.ball_radius, need = r + a.sieve_size * u.protrusion;
    const Polyhedron& unit = (*templates_)[a.template_index].polyhedron();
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

  /// Grids of the current aggregates (bounding spheres), their pebbles, and the fibre balls.
  /// The fibres' poses from a packer whose bodies are the aggregates, then the fibres.
  template <class Packer>
  void fibers_from_packer(const Packer& packer) {
    for (std::size_t k = 0; k < fibers_.size(); ++k) {
      Fiber& f = fibers_[k];
      f.position = packer.position(aggregates_.size() + k);
      f.rotation = (packer.orientation(aggregates_.size() + k) * fiber_template_.principal.orientation.conjugate()).normalized();
      const Mat3 rot = f.rotation.toRotationMatrix();
      f.balls.clear();
      for (const Vec3& c : fiber_local_) f.balls.push_back(f.position + rot * c);
    }
  }

  void rebuild_inclusion_grids() {
    const Eigen::AlignedBox3d box = domain_.box();
    double reach = 1e-6, pebble = 1e-6;
    for (const Aggregate& g : aggregates_) {
      reach = std::max(reach, g.reach);
      for (const Sphere& s : g.pebbles) pebble = std::max(pebble, s.radius);
    }
    aggregate_grid_.reset(box, reach);
    const double small = std::max({spec_.matrix.max_radius, spec_.fiber.ball_radius, 0.25 * pebble});
    pebble_grid_.reset(box, 2.0 * small);
    fiber_grid_.reset(box, 2.0 * std::max(spec_.fiber.ball_radius, spec_.matrix.max_radius));
    pebbles_.clear();
    for (std::size_t k = 0; k < aggregates_.size(); ++k) {
      const Aggregate& g = aggregates_[k];
      aggregate_grid_.insert(static_cast<std::uint32_t>(k), g.shape.center, g.reach);
      for (const Sphere& s : g.pebbles) {
        pebble_grid_.insert(static_cast<std::uint32_t>(pebbles_.size()), s.center, s.radius);
        pebbles_.push_back(s);
      }
    }
    fiber_balls_.clear();
    fiber_owner_.clear();
    for (std::size_t k = 0; k < fibers_.size(); ++k) insert_fiber_balls(k);
  }
  void insert_fiber_balls(std::size_t k) {
    for (const Vec3& c : fibers_[k].balls) {
      fiber_grid_.insert(static_cast<std::uint32_t>(fiber_balls_.size()), c, spec_.fiber.ball_radius);
      fiber_balls_.push_back(c);
      fiber_owner_.push_back(static_cast<std::uint32_t>(k));
    }
  }
  /// Centre inside an aggregate polyhedron.
  bool ball_in_aggregate(const Vec3& c) const {
    return aggregate_grid_.any(c, 0.0, [&](std::uint32_t id) {
      const Aggregate& g = aggregates_[id];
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
  bool inside_fiber_ball(const Vec3& c) const {
    const double r = spec_.fiber.ball_radius;
    return fiber_grid_.any(c, r, [&](std::uint32_t id) { return (c - fiber_balls_[id]).norm() < r; });
  }
  /// Largest overlap of any fibre ball with an aggregate pebble or a ball of another fibre [m].
  double max_fiber_overlap() const {
    double worst = 0.0;
    const double r = spec_.fiber.ball_radius;
    for (std::size_t b = 0; b < fiber_balls_.size(); ++b) {
      const Vec3& c = fiber_balls_[b];
      worst = std::max(worst, pebble_overlap(c, r));
      fiber_grid_.each(c, r, [&](std::uint32_t id) {
        if (fiber_owner_[id] != fiber_owner_[b]) worst = std::max(worst, 2.0 * r - (c - fiber_balls_[id]).norm());
      });
    }
    return worst;
  }
  /// Largest overlap of a fibre ball with anything in a DEM run's contacts [m].
  template <class Sim>
  static double max_fiber_contact_overlap(const Sim& sim) {
    const core::ParticleStore& p = sim.particles();
    const auto& cl = sim.template contacts<contact::Linear>();
    double worst = 0.0;
    for (std::size_t c = 0; c < cl.size(); ++c) {
      const std::uint32_t i = cl.i[c], j = cl.j[c];
      if (p.phase[i] != kFiberPhase && p.phase[j] != kFiberPhase) continue;
      worst = std::max(worst, p.radius[i] + p.radius[j] - (p.position(i) - p.position(j)).norm());
    }
    return worst;
  }

  // ---- fibres ------------------------------------------------------------------------------------

  /// Ball centres of the fibre template in its frame, relative to the clump's centre of mass
  /// (add_clump puts ball k at x + R·(c_k − x_cm)).
  std::vector<Vec3> local_centres() const {
    std::vector<Vec3> c = fiber_ball_centers(FiberGeometry::from(spec_.fiber));
    for (Vec3& v : c) v -= fiber_template_.properties.centroid;
    return c;
  }

  /// Places `count` more fibres, each with overlaps ≤ max_overlap (step 2 header comment).
  void add_fibers(std::size_t count, double max_overlap) {
    const FiberSpec& f = spec_.fiber;
    const double r = f.ball_radius;
    for (std::size_t n = 0; n < count; ++n) {
      const Vec3 u = sample_fiber_direction(fiber_rng_, f);
      const Quat q = fiber_rotation(u, 2.0 * std::numbers::pi * uniform01(fiber_rng_));
      const Mat3 rot = q.toRotationMatrix();
      std::vector<Vec3> offsets;
      offsets.reserve(fiber_local_.size());
      for (const Vec3& c : fiber_local_) offsets.push_back(rot * c);
      Fiber fib;
      fib.rotation = q;
      bool done = false;
      for (int attempt = 0; attempt < f.max_attempts && !done; ++attempt) {
        const Vec3 x = domain_.sample(fiber_rng_, r);
        bool ok = true;
        for (const Vec3& o : offsets) {
          const Vec3 c = x + o;
          if (!domain_.contains(c, r) || ball_in_aggregate(c) || pebble_overlap(c, r) > max_overlap ||
              fiber_grid_.any(c, r, [&](std::uint32_t id) { return 2.0 * r - (c - fiber_balls_[id]).norm() > max_overlap; })) {
            ok = false;
            break;
          }
        }
        if (!ok) continue;
        fib.position = x;
        fib.balls.clear();
        for (const Vec3& o : offsets) fib.balls.push_back(x + o);
        fibers_.push_back(fib);
        insert_fiber_balls(fibers_.size() - 1);
        done = true;
      }
      if (!done) {
        throw InputError("fiber.volume_fraction " + detail::format_value(f.volume_fraction) +
                         " cannot be reached: fibre " + std::to_string(fibers_.size() + 1) + " of " +
                         std::to_string(target_fibers_) + " found no free place in " + std::to_string(f.max_attempts) +
                         " random positions; lower the fibre or aggregate fraction, or use shorter fibres");
      }
    }
  }

  // ---- DEM stores --------------------------------------------------------------------------------

  /// Aggregates and fibres as clumps (in builder order), then the matrix balls if asked.
  core::ParticleStore make_store(bool with_matrix) const {
    core::ParticleStore p;
    for (const Aggregate& g : aggregates_) {
      const builder_detail::UnitAggregate& u = units_[g.placement.template_index];
      p.add_clump(builder_detail::aggregate_clump_template(u, g.placement.sieve_size, spec_.aggregate.density),
                  builder_detail::clump_position(u, g.placement), builder_detail::clump_orientation(u, g.placement),
                  kAggregatePhase);
    }
    for (const Fiber& f : fibers_) p.add_clump(fiber_template_, f.position, f.rotation, kFiberPhase);
    if (with_matrix)
      for (const Sphere& m : matrix_) {
        core::BallSpec b;
        b.position = m.center;
        b.radius = m.radius;
        b.density = spec_.matrix.density;
        b.phase = kMatrixPhase;
        p.add_ball(b);
      }
    return p;
  }

  /// Poses of the clumps (and matrix positions) back from a DEM store made by make_store.
  void read_back(const core::ParticleStore& p, bool with_matrix) {
    const core::ClumpStore& c = p.clumps;
    for (std::size_t k = 0; k < aggregates_.size(); ++k) {
      const builder_detail::UnitAggregate& u = units_[aggregates_[k].placement.template_index];
      const AggregatePlacement a =
          builder_detail::placement_from_clump(u, aggregates_[k].placement, c.body[k].position, c.body[k].orientation);
      aggregates_[k] = builder_detail::make_aggregate(u, a);
    }
    for (std::size_t k = 0; k < fibers_.size(); ++k) {
      const core::RigidBody& rb = c.body[aggregates_.size() + k];
      Fiber& f = fibers_[k];
      f.position = rb.position;
      f.rotation = (rb.orientation * fiber_template_.principal.orientation.conjugate()).normalized();
      f.balls.clear();
      const std::size_t first = c.first_pebble[aggregates_.size() + k];
      for (std::uint32_t b = 0; b < c.pebble_count[aggregates_.size() + k]; ++b) f.balls.push_back(p.position(first + b));
    }
    if (with_matrix) {
      const std::size_t first = p.size() - matrix_.size();
      for (std::size_t i = 0; i < matrix_.size(); ++i) matrix_[i].center = p.position(first + i);
    }
  }

  /// A safe first step before any contact exists: a tenth of a matrix ball's estimate with 14
  /// contacts of the stiffest kind (its rotation limits).
  double first_time_step() const {
    const EquilibrationSpec& e = spec_.equilibration;
    const double r = std::min(spec_.matrix.min_radius, spec_.fiber.volume_fraction > 0 ? spec_.fiber.ball_radius : 1e300);
    const double rho = std::min(spec_.matrix.density, spec_.fiber.density);
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double d = std::sqrt(1.0 + e.damping_ratio * e.damping_ratio) - e.damping_ratio;
    const double k = std::numbers::pi * r * e.effective_modulus / (d * d);  // ball on a wall: the stiffest contact
    return 0.1 * e.time_step_safety * std::sqrt(0.4 * m / (14.0 * k));
  }

  // ---- matrix packing ------------------------------------------------------------------------------

  double matrix_space() const {
    double v = domain_.volume();
    for (const Aggregate& g : aggregates_) v -= g.union_volume;
    v -= static_cast<double>(fibers_.size() * fiber_local_.size()) * spec_.fiber.ball_volume();
    return v;
  }

  // ---- grouping and report ------------------------------------------------------------------------

  /// Step 7: bonds and touching contacts by group, over every pair of particles of different bodies.
  void group(Specimen& s) {
    const core::ParticleStore& p = s.particles;
    const std::size_t n = p.size();
    const double ratio = spec_.grouping.bond_gap_ratio;
    const double small = std::max(spec_.matrix.max_radius, spec_.fiber.ball_radius);
    builder_detail::SphereGrid grid(domain_.box(), 2.0 * small);
    for (std::size_t i = 0; i < n; ++i) grid.insert(static_cast<std::uint32_t>(i), p.position(i), p.radius[i]);
    const SpecimenGroups table = io::study_group_table();
    const std::size_t groups = table.groups().size();
    std::vector<std::size_t> contacts(groups, 0), bonds(groups, 0);
    std::vector<std::size_t> matrix_links(n, 0);
    std::size_t touching = 0, linked = 0, overlap_pairs = 0;
    double overlap_sum = 0.0, overlap_max = 0.0, pebble_overlap_max = 0.0;
    std::vector<BondPair> list;
    auto link = [&](std::size_t i, std::size_t j) {
      ++linked;
      if (p.phase[i] == kMatrixPhase) ++matrix_links[i];
      if (p.phase[j] == kMatrixPhase) ++matrix_links[j];
    };
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 xi = p.position(i);
      const double ri = p.radius[i];
      grid.each(xi, ri * (1.0 + ratio), [&](std::uint32_t j) {
        if (j <= i) return;
        if (p.body[i] >= 0 && p.body[i] == p.body[j]) return;       // pebbles of one clump
        if (s.fiber[i] >= 0 && s.fiber[i] == s.fiber[j]) return;    // links of one fibre: below
        const double rj = p.radius[j], rmin = std::min(ri, rj);
        const double gap = (p.position(j) - xi).norm() - ri - rj;
        if (gap > ratio * rmin) return;
        const std::uint16_t a = p.phase[i], b = p.phase[j];
        const std::uint32_t g = table.group(a, b);
        // Bonded groups of Table 1 across bodies: matrix–matrix, matrix–aggregate (ITZ), fibre–matrix.
        const bool bond = a == kMatrixPhase || b == kMatrixPhase;
        if (bond) {
          list.push_back({static_cast<std::uint32_t>(i), j});
          ++bonds[g];
        }
        if (gap <= 0.0) {
          ++contacts[g];
          ++touching;
          if (a != kAggregatePhase && b != kAggregatePhase) {  // ball–ball: relative to the smaller ball
            overlap_sum += -gap / rmin;
            overlap_max = std::max(overlap_max, -gap / rmin);
            ++overlap_pairs;
          } else {
            // With a pebble: relative to the ball (pebbles in corners can be much smaller than
            // the balls touching them); pebble–pebble relative to the smaller pebble.
            const double ref = a == kAggregatePhase && b == kAggregatePhase ? rmin : (a == kAggregatePhase ? rj : ri);
            pebble_overlap_max = std::max(pebble_overlap_max, -gap / ref);
          }
        }
        if (gap <= 0.0 || bond) link(i, j);
      });
    }
    // Step 6's links: every pair of neighbouring balls of a fibre (touching by construction).
    const std::uint32_t fiber_group = table.group(kFiberPhase, kFiberPhase);
    for (const FiberRecord& f : s.fibers)
      for (std::uint32_t k = 0; k + 1 < f.count; ++k) {
        list.push_back({f.first + k, f.first + k + 1});
        ++bonds[fiber_group], ++contacts[fiber_group], ++touching;
        link(f.first + k, f.first + k + 1);
      }
    std::sort(list.begin(), list.end(), [](const BondPair& x, const BondPair& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    s.bonds = std::move(list);
    report_.groups.clear();
    static const char* law_names[] = {"linear", "linear_parallel_bond", "soft_bond"};  // SpecimenGroups' order
    for (std::size_t g = 0; g < groups; ++g) {
      const core::GroupEntry& e = table.groups()[g];
      report_.groups.push_back({e.name, e.unbonded.valid() ? law_names[e.unbonded.law] : "",
                                e.bonded.valid() ? law_names[e.bonded.law] : "", contacts[g], bonds[g]});
    }
    report_.contact_count = touching;
    report_.bond_count = s.bonds.size();
    report_.max_overlap_ratio = overlap_max;
    report_.max_pebble_overlap_ratio = pebble_overlap_max;
    report_.mean_overlap_ratio = overlap_pairs ? overlap_sum / static_cast<double>(overlap_pairs) : 0.0;
    std::size_t matrix_balls = 0, matrix_total = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (p.phase[i] == kMatrixPhase) ++matrix_balls, matrix_total += matrix_links[i];
    report_.matrix_coordination_number =
        matrix_balls ? static_cast<double>(matrix_total) / static_cast<double>(matrix_balls) : 0.0;
    report_.coordination_number = n ? 2.0 * static_cast<double>(linked) / static_cast<double>(n) : 0.0;
  }

  void fill_report(const Specimen& s) {
    SpecimenReport& r = report_;
    const double V = domain_.volume();
    r.description = spec_.description;
    r.seed = spec_.seed;
    r.domain_volume = V;
    double v_agg = 0.0, v_poly = 0.0, v_matrix = 0.0;
    std::size_t pebbles = 0;
    for (const Aggregate& g : aggregates_) v_agg += g.union_volume, v_poly += g.polyhedron_volume, pebbles += g.pebbles.size();
    for (const Sphere& m : matrix_) v_matrix += 4.0 / 3.0 * std::numbers::pi * std::pow(m.radius, 3);
    const double v_fiber_balls = static_cast<double>(fibers_.size() * fiber_local_.size()) * spec_.fiber.ball_volume();
    r.aggregate_volume_fraction = {spec_.aggregate.volume_fraction, v_agg / V};
    r.aggregate_polyhedron_volume_fraction = v_poly / V;
    r.fiber_volume_fraction = {spec_.fiber.volume_fraction, static_cast<double>(fibers_.size()) * spec_.fiber.fiber_volume() / V};
    const double space = V - v_agg - v_fiber_balls;
    r.matrix_porosity = {spec_.matrix.target_porosity, space > 0 ? 1.0 - v_matrix / space : 0.0};
    r.matrix_volume_fraction = v_matrix / V;
    r.phases = {{"matrix", matrix_.size(), matrix_.size(), v_matrix},
                {"aggregate", pebbles, aggregates_.size(), v_agg},
                {"fiber", fibers_.size() * fiber_local_.size(), fibers_.size(), v_fiber_balls}};
    r.particle_count = s.particles.size();
    r.body_count = aggregates_.size() + fibers_.size() + matrix_.size();
    r.overlap_tolerance = spec_.equilibration.overlap_tolerance;
    std::vector<Vec3> dirs;
    for (std::size_t k = 0; k < s.fibers.size(); ++k) dirs.push_back(s.fiber_direction(k));
    r.fiber_orientation_tensor = orientation_tensor(dirs);
    r.fiber_orientation_eigenvalues = symmetric_eigenvalues(r.fiber_orientation_tensor);
    // Aggregate shapes (the templates' statistics, per placed aggregate) and the achieved gradation.
    AggregateShapeReport& a = r.aggregate_shape;
    a = {};
    a.count = aggregates_.size();
    if (templates_) {
      a.per_template.assign(templates_->size(), 0);
      for (const builder_detail::UnitAggregate& u : units_) {
        a.template_pebbles.push_back(static_cast<double>(u.pebble_count));
        a.template_volume_ratio.push_back(u.volume_ratio);
      }
    }
    if (!aggregates_.empty()) {
      a.elongation_min = a.flatness_min = a.sieve_size_min = 1e300;
      for (const Aggregate& g : aggregates_) {
        const ShapeStatistics& st = (*templates_)[g.placement.template_index].statistics();
        ++a.per_template[g.placement.template_index];
        a.elongation_mean += st.elongation, a.flatness_mean += st.flatness, a.sphericity_mean += st.sphericity;
        a.elongation_min = std::min(a.elongation_min, st.elongation), a.elongation_max = std::max(a.elongation_max, st.elongation);
        a.flatness_min = std::min(a.flatness_min, st.flatness), a.flatness_max = std::max(a.flatness_max, st.flatness);
        a.sieve_size_mean += g.placement.sieve_size;
        a.sieve_size_min = std::min(a.sieve_size_min, g.placement.sieve_size);
        a.sieve_size_max = std::max(a.sieve_size_max, g.placement.sieve_size);
      }
      const double count = static_cast<double>(aggregates_.size());
      a.elongation_mean /= count, a.flatness_mean /= count, a.sphericity_mean /= count, a.sieve_size_mean /= count;
      const Gradation gradation(spec_.aggregate.sieve_curve, "aggregate.sieve_curve.");
      for (const SievePoint& sp : spec_.aggregate.sieve_curve) {
        double finer = 0.0;
        for (const Aggregate& g : aggregates_)
          if (g.placement.sieve_size < sp.size) finer += g.polyhedron_volume;  // one of exactly that size is retained
        a.gradation.push_back({sp.size, 100.0 * gradation.mass_fraction_below(sp.size), 100.0 * finer / v_poly});
      }
    }
    // Checks of the built geometry.
    r.aggregate_overlaps = 0;
    r.max_aggregate_penetration = 0.0;
    for (std::size_t i = 0; i < aggregates_.size(); ++i)
      for (std::size_t j = i + 1; j < aggregates_.size(); ++j) {
        const Aggregate &x = aggregates_[i], &y = aggregates_[j];
        if ((x.shape.center - y.shape.center).norm() >= x.shape.bounding_radius + y.shape.bounding_radius) continue;
        const double sep = builder_detail::separation(x.shape, y.shape);
        if (sep < 0) {
          ++r.aggregate_overlaps;
          r.max_aggregate_penetration = std::max(r.max_aggregate_penetration, -sep);
        }
      }
    rebuild_inclusion_grids();
    r.fiber_balls_inside_aggregates = 0;
    for (const Vec3& c : fiber_balls_) r.fiber_balls_inside_aggregates += ball_in_aggregate(c) ? 1 : 0;
    r.matrix_balls_inside_aggregates = 0;
    for (const Sphere& m : matrix_) r.matrix_balls_inside_aggregates += ball_in_aggregate(m.center) ? 1 : 0;
    r.build_time_s = seconds_since(start_);
  }

  SpecimenSpec spec_;
  BuildOptions options_;
  builder_detail::Domain domain_;
  Clock::time_point start_;
  std::optional<AggregateTemplateSet> templates_;
  std::vector<builder_detail::UnitAggregate> units_;
  std::vector<Aggregate> aggregates_;
  std::vector<Fiber> fibers_;
  std::vector<Sphere> matrix_;
  core::ClumpTemplate fiber_template_;
  std::vector<Vec3> fiber_local_;
  std::size_t target_fibers_ = 0;
  Rng fiber_rng_;
  builder_detail::SphereGrid aggregate_grid_, pebble_grid_, fiber_grid_;
  std::vector<Sphere> pebbles_;
  std::vector<Vec3> fiber_balls_;
  std::vector<std::uint32_t> fiber_owner_;
  SpecimenReport report_;
};

/// Builds the specimen a spec describes (all seven steps).
inline Specimen build_specimen(const SpecimenSpec& spec, const BuildOptions& options = {}) {
  return SpecimenBuilder(spec, options).build();
}

}  // namespace sfrcdem::specimen
