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
// sphere_grid.hpp, convex_separation.hpp, inclusions.hpp, inclusion_index.hpp (where the placed
// inclusions are), aggregate_sizes.hpp (step 1's size list), free_space.hpp, static_packer.hpp,
// dem_run.hpp, grouping.hpp (step 7) and aggregate_report.hpp; this one keeps the steps.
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
#include "sfrcdem/specimen/aggregate_report.hpp"
#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/aggregate_sizes.hpp"
#include "sfrcdem/specimen/convex_separation.hpp"
#include "sfrcdem/specimen/dem_run.hpp"
#include "sfrcdem/specimen/domain.hpp"
#include "sfrcdem/specimen/fiber.hpp"
#include "sfrcdem/specimen/free_space.hpp"
#include "sfrcdem/specimen/gradation.hpp"
#include "sfrcdem/specimen/grouping.hpp"
#include "sfrcdem/specimen/inclusion_index.hpp"
#include "sfrcdem/specimen/inclusions.hpp"
#include "sfrcdem/specimen/pebble_fill.hpp"
#include "sfrcdem/specimen/random.hpp"
#include "sfrcdem/specimen/report.hpp"
#include "sfrcdem/specimen/specimen.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"
#include "sfrcdem/specimen/sphere_grid.hpp"
#include "sfrcdem/specimen/spatial_order.hpp"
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
        builder_detail::UnitAggregate u = builder_detail::make_unit_aggregate(poly, fill);
        if (options_.progress)
          std::fprintf(stderr, "  template %zu: surface gap %.4g, protrusion %.4g, inscribed %.4g of D\n", k,
                       u.surface_gap, u.protrusion, u.inscribed);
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
    std::vector<AggregatePlacement> list = aggregate_sizes(*templates_, units_, gradation, target, rng);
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
    for (const Vec3& c : index_.fiber_balls())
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
        if (!inside_mould(domain_, g)) continue;
        const bool blocked = grid.any(g.shape.center, g.reach + gap, [&](std::uint32_t id) {
          const Aggregate& o = aggregates_[id];
          if ((o.shape.center - g.shape.center).norm() >= o.reach + g.reach + gap) return false;
          if (!separated(g.shape, o.shape, gap)) return true;
          // Pebbles protrude past the faces by up to t; check them when the gap does not cover it.
          const double t = a.sieve_size * u.protrusion + o.placement.sieve_size * units_[o.placement.template_index].protrusion;
          return gap < t + 1e-12 && pebbles_touch(g, o);
        });
        if (blocked || !index_.clear_of_fibers(g, (*templates_)[c.template_index].polyhedron(), c, c.sieve_size * u.protrusion))
          continue;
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
    if (!fibers_.empty() && e.settle_max_steps > 0 && index_.max_fiber_overlap() > tol) {
      core::ParticleStore store = inclusion_store(aggregates_, units_, fibers_, fiber_template_, spec_, nullptr);
      const DemOutcome out = run_dem(std::move(store), domain_, e, static_cast<std::uint64_t>(e.settle_max_steps),
                                     first_time_step(spec_), [&](const auto& sim, const ForceBalance&) {
                                       return max_fiber_contact_overlap(sim) <= tol;
                                     });
      report_.settle_steps = out.steps;
      read_inclusion_store(out.store, units_, fiber_template_, aggregates_, fibers_, nullptr);
      progress("settled aggregates and fibres in " + std::to_string(out.steps) + " steps");
    }
    // Fibres that still overlap an aggregate or another fibre, or sit inside an aggregate, go;
    // new ones with that tolerance as the limit take their place.
    rebuild_inclusion_grids();
    std::vector<char> keep(fibers_.size(), 1);
    const double r = f.ball_radius;
    for (std::size_t k = 0; k < fibers_.size(); ++k) {
      for (const Vec3& c : fibers_[k].balls) {
        const bool bad = index_.in_aggregate(c) || index_.pebble_overlap(c, r) > tol ||
                         index_.any_fiber_ball(c, r, [&](std::uint32_t id) {
                           const std::uint32_t o = index_.fiber_owner()[id];
                           return o < k && keep[o] && 2.0 * r - (c - index_.fiber_balls()[id]).norm() > tol;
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
        if (!index_.in_aggregate(c) && !index_.in_fiber_ball(c)) break;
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
      core::ParticleStore store = inclusion_store(aggregates_, units_, fibers_, fiber_template_, spec_, &matrix_);
      std::uint64_t last = 0;
      const auto t_run = now();
      const DemOutcome out = run_dem(std::move(store), domain_, e, static_cast<std::uint64_t>(e.max_steps),
                                     first_time_step(spec_), [&](const auto& sim, const ForceBalance& b) {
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
      read_inclusion_store(out.store, units_, fiber_template_, aggregates_, fibers_, &matrix_);
      progress("equilibrated in " + std::to_string(out.steps) + " steps, ratio " +
               detail::format_value(out.balance.ratio));
    }
    // Balls whose centre ended inside an aggregate or a fibre ball are deleted (docs/study.md §4.4).
    rebuild_inclusion_grids();
    std::vector<Sphere> kept;
    for (const Sphere& s : matrix_) {
      if (index_.in_aggregate(s.center) || index_.in_fiber_ball(s.center)) ++report_.matrix_balls_deleted;
      else kept.push_back(s);
    }
    matrix_ = std::move(kept);
    // Neighbours close in the particle arrays for every test that follows (the same balls).
    order_by_cell(matrix_, 2.0 * spec_.matrix.max_radius);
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
      p.add_ball(builder_detail::matrix_ball(m, spec_.matrix.density));
      s.body.push_back(label++), s.fiber.push_back(-1);
    }
    // Step 7: bonds and contacts by group.
    group_specimen(s, domain_.box(), report_);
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
    index_.rebuild(domain_.box(), aggregates_, fibers_, spec_.fiber.ball_radius, spec_.matrix.max_radius);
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
          if (!domain_.contains(c, r) || index_.in_aggregate(c) || index_.pebble_overlap(c, r) > max_overlap ||
              index_.any_fiber_ball(c, r, [&](std::uint32_t id) { return 2.0 * r - (c - index_.fiber_balls()[id]).norm() > max_overlap; })) {
            ok = false;
            break;
          }
        }
        if (!ok) continue;
        fib.position = x;
        fib.balls.clear();
        for (const Vec3& o : offsets) fib.balls.push_back(x + o);
        fibers_.push_back(fib);
        index_.add_fiber(fibers_.size() - 1, fibers_.back());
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

  // ---- matrix packing ------------------------------------------------------------------------------

  double matrix_space() const {
    double v = domain_.volume();
    for (const Aggregate& g : aggregates_) v -= g.union_volume;
    v -= static_cast<double>(fibers_.size() * fiber_local_.size()) * spec_.fiber.ball_volume();
    return v;
  }

  // ---- report ------------------------------------------------------------------------------------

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
    r.aggregate_shape = builder_detail::aggregate_shape_report(aggregates_, templates_ ? &*templates_ : nullptr, units_,
                                                               spec_.aggregate.sieve_curve);
    std::tie(r.aggregate_overlaps, r.max_aggregate_penetration) = builder_detail::aggregate_overlaps(aggregates_);
    rebuild_inclusion_grids();
    r.fiber_balls_inside_aggregates = 0;
    for (const Vec3& c : index_.fiber_balls()) r.fiber_balls_inside_aggregates += index_.in_aggregate(c) ? 1 : 0;
    r.matrix_balls_inside_aggregates = 0;
    for (const Sphere& m : matrix_) r.matrix_balls_inside_aggregates += index_.in_aggregate(m.center) ? 1 : 0;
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
  builder_detail::InclusionIndex index_;
  SpecimenReport report_;
};

/// Builds the specimen a spec describes (all seven steps).
inline Specimen build_specimen(const SpecimenSpec& spec, const BuildOptions& options = {}) {
  return SpecimenBuilder(spec, options).build();
}

}  // namespace sfrcdem::specimen
