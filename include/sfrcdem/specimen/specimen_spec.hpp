#pragma once
// The description of an SFRC specimen, as its JSON config gives it (docs/study.md §1–4;
// docs/specimen.md): the domain (a cylinder of given diameter and height, or a box), the coarse
// aggregate (volume fraction, sieve curve, random polyhedral templates, pebble fill, density),
// the steel fibres (volume fraction, ball radius, balls per fibre or aspect ratio, straight or
// hooked ends, isotropic or aligned orientation, density), the matrix balls (radius range,
// target porosity, density), the knobs of settling and equilibration, the bond gap of the
// grouping step, and the seed.
//
// Every field is validated; a rejected value throws InputError naming it with its JSON path
// ("fiber.ball_radius must be > 0, got -0.0005"). Checks that need several fields are made here
// too, before any work is done: a fibre longer than the specimen's smallest dimension, an
// aggregate larger than it, and volume fractions that random placement cannot reach (see
// SpecimenSpec::validate for the limits and why).
//
// SI units throughout: lengths in m, densities in kg/m³, angles in degrees (as the JSON says).
// The JSON keys are the field names (docs/architecture.md §5). This header holds no JSON: the
// spec is read and written by io/specimen_spec_json.hpp (spec_from_json, to_json), through the
// one reader of io/json_params.hpp, which also rejects unknown keys ("matrix.porsity is not a
// known key").
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/specimen/aggregate_shape.hpp"
#include "sfrcdem/specimen/gradation.hpp"
#include "sfrcdem/specimen/pebble_fill.hpp"

namespace sfrcdem::specimen {

// ---- domain ------------------------------------------------------------------------------------

enum class DomainShape { cylinder, box };

/// The mould. A cylinder has its axis along z, its base centre at the origin and z ∈ [0, height];
/// a box is [0, size.x] × [0, size.y] × [0, size.z].
struct DomainSpec {
  DomainShape shape = DomainShape::cylinder;
  double diameter = 0.037;  ///< D [m] (cylinder)
  double height = 0.075;    ///< H [m] (cylinder)
  Vec3 size = Vec3(0.03, 0.03, 0.03);  ///< edge lengths [m] (box)

  double volume() const {
    return shape == DomainShape::cylinder ? 0.25 * std::numbers::pi * diameter * diameter * height : size.prod();
  }
  /// The nominal section across the axis z [m²]: π D²/4 or size.x·size.y.
  double section_area() const {
    return shape == DomainShape::cylinder ? 0.25 * std::numbers::pi * diameter * diameter : size.x() * size.y();
  }
  /// The smallest extent of the domain [m]: what a fibre or an aggregate must fit through.
  double smallest_dimension() const {
    return shape == DomainShape::cylinder ? std::min(diameter, height) : size.minCoeff();
  }
  /// The JSON key of the smallest dimension (for error messages).
  std::string smallest_dimension_name() const {
    if (shape == DomainShape::cylinder) return diameter <= height ? "domain.diameter" : "domain.height";
    Eigen::Index k = 0;
    size.minCoeff(&k);
    return "domain.size[" + std::to_string(k) + "]";
  }
  void validate(const std::string& c = "domain.") const {
    if (shape == DomainShape::cylinder) {
      require_positive(c + "diameter", diameter);
      require_positive(c + "height", height);
    } else {
      for (int k = 0; k < 3; ++k) require_positive(c + "size[" + std::to_string(k) + "]", size[k]);
    }
  }
};

// ---- aggregate ---------------------------------------------------------------------------------

struct AggregateSpec {
  /// φ_a [-], union (clump) volume over the domain volume. The default suits the default mould
  /// and fibres (0.25: random placement around 1 % of 30 mm fibres stalls near 0.28).
  double volume_fraction = 0.25;
  /// Sieve curve (size [m], mass % passing), strictly increasing sizes, non-decreasing percentages.
  std::vector<SievePoint> sieve_curve = {{4.75e-3, 0.0}, {9.5e-3, 100.0}};
  AggregateTemplateSetParams templates;  ///< K random ellipsoid templates (five by default)
  PebbleFillParams pebble_fill;          ///< how each template is filled with pebbles
  double density = 2700.0;               ///< ρ_a [kg/m³]
  double min_gap = 1e-4;                 ///< g_a [m], least clearance between two aggregates at placement
  /// Random positions fully tested per aggregate before giving up [-] (positions whose
  /// neighbourhood is certainly taken are skipped without a test and not counted).
  int max_attempts = 50000;
  /// s_a [-]: 1 places the aggregates at full size by random sequential placement (stalls near
  /// 0.33 in the study's mould). Below 1 they are placed at s_a × their sieve size, which random
  /// placement reaches easily, and then grown to full size in growth_stages stages of a static
  /// relaxation (FIRE, the aggregates and fibres as free rigid clumps, contacts acting the
  /// polyhedron margin plus min_gap early) that pushes them apart: fractions of 0.40 and more.
  double placement_scale = 1.0;
  int growth_stages = 10;               ///< stages of the growth from placement_scale to 1 [-]
  int growth_stage_iterations = 3000;   ///< minimiser iterations per growth stage, at most [-] (the last: 4×)

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = AggregateSpec;
    return std::tuple{field("volume_fraction", &P::volume_fraction, Bound::unit_interval, "-"),
                      field("density", &P::density, Bound::positive, "kg/m3"),
                      field("min_gap", &P::min_gap, Bound::non_negative, "m"),
                      field("max_attempts", &P::max_attempts, Bound::positive, "-"),
                      field("placement_scale", &P::placement_scale, Bound::positive, "-"),
                      field("growth_stages", &P::growth_stages, Bound::positive, "-"),
                      field("growth_stage_iterations", &P::growth_stage_iterations, Bound::positive, "-")};
  }
  void validate(const std::string& c = "aggregate.") const {
    detail::check_fields(*this, c);
    // Below 0.5 the aggregates would grow eightfold: the random start would be a sparse cloud
    // that the relaxation must rearrange completely (slow, and no better than 0.6–0.8).
    require(placement_scale >= 0.5 && placement_scale <= 1.0, c + "placement_scale", "in [0.5, 1]", placement_scale);
    (void)Gradation(sieve_curve, c + "sieve_curve.");  // validates the curve, naming the bad point
    templates.validate(c + "templates.");
    pebble_fill.validate(c + "pebble_fill.");
  }
};

// ---- fibre -------------------------------------------------------------------------------------

enum class FiberShape { straight, hooked };
enum class FiberOrientation { isotropic, aligned };
/// What counts as a fibre's volume: the sum of its balls (the DEM body) or the steel cylinder of
/// length 2rN and diameter 2r that the chain stands for (3/2 of the balls' volume).
enum class FiberVolumeBasis { balls, cylinder };
/// When fibres are placed. after_aggregates is the study's order (step 2 after step 1): fibres must
/// find room between the aggregates. before_aggregates places the fibres first and the aggregates
/// around them: needed for long fibres, since a random line of length L crosses about
/// L·φ_a·S/(4V) aggregates (2.6 for 30 mm fibres among 32 % of 5–10 mm aggregates), so almost
/// every long fibre placed afterwards would hit one.
enum class FiberPlacement { after_aggregates, before_aggregates };

struct FiberSpec {
  double volume_fraction = 0.01;  ///< φ_f [-]
  double ball_radius = 0.5e-3;    ///< r_f [m] (study: 0.5 mm)
  int balls_per_fiber = 30;       ///< N [-]; touching balls, so the aspect ratio L/d = N (JSON may give aspect_ratio)
  FiberShape shape = FiberShape::straight;
  int hook_balls = 3;             ///< h [-]: links in each of the two hook segments at each end (hooked only)
  double hook_angle = 45.0;       ///< α [deg]: bend of the first hook segment from the fibre axis (hooked only)
  FiberOrientation orientation = FiberOrientation::isotropic;
  Vec3 axis = Vec3::UnitZ();      ///< mean direction of aligned fibres [-] (normalised)
  double concentration = 50.0;    ///< κ [-] of the axial von Mises–Fisher distribution (aligned only)
  double density = 7800.0;        ///< ρ_f [kg/m³]
  FiberVolumeBasis volume_basis = FiberVolumeBasis::balls;
  /// The default places the study's long fibres first (they could not be placed afterwards);
  /// after_aggregates is the study's own order, for short fibres.
  FiberPlacement placement = FiberPlacement::after_aggregates;
  /// Largest overlap [fraction of r_f] a new fibre may have with aggregates or other fibres when
  /// placed (step 2); the settling run (step 3) pushes these apart.
  double initial_overlap_ratio = 0.25;
  int max_attempts = 200000;      ///< random positions tried per fibre before giving up [-]

  /// Length of the chain along its centre line [m]: N touching balls of diameter 2r.
  double chain_length() const { return 2.0 * ball_radius * balls_per_fiber; }
  /// End-to-end extent along the fibre axis [m] (a hook shortens it by its bends).
  double axial_length() const {
    if (shape == FiberShape::straight) return chain_length();
    const double c = std::cos(hook_angle * std::numbers::pi / 180.0);
    const int middle_links = balls_per_fiber - 1 - 4 * hook_balls;
    return 2.0 * ball_radius * (middle_links + 2 * hook_balls * (1.0 + c) + 1.0);
  }
  /// Largest extent of the fibre [m] (axial length, or the diagonal with the hook offset).
  double max_extent() const {
    if (shape == FiberShape::straight) return chain_length();
    const double s = std::sin(hook_angle * std::numbers::pi / 180.0);
    const double offset = 2.0 * ball_radius * hook_balls * s;
    return std::hypot(axial_length(), offset + 2.0 * ball_radius);
  }
  double ball_volume() const { return 4.0 / 3.0 * std::numbers::pi * std::pow(ball_radius, 3); }
  /// Volume of one fibre [m³] on the chosen basis.
  double fiber_volume() const {
    return volume_basis == FiberVolumeBasis::balls ? balls_per_fiber * ball_volume()
                                                   : std::numbers::pi * ball_radius * ball_radius * chain_length();
  }

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = FiberSpec;
    return std::tuple{field("volume_fraction", &P::volume_fraction, Bound::unit_interval, "-"),
                      field("ball_radius", &P::ball_radius, Bound::positive, "m"),
                      field("balls_per_fiber", &P::balls_per_fiber, Bound::positive, "-"),
                      field("hook_balls", &P::hook_balls, Bound::positive, "-"),
                      field("hook_angle", &P::hook_angle, Bound::positive, "deg"),
                      field("concentration", &P::concentration, Bound::non_negative, "-"),
                      field("density", &P::density, Bound::positive, "kg/m3"),
                      field("initial_overlap_ratio", &P::initial_overlap_ratio, Bound::unit_interval, "-"),
                      field("max_attempts", &P::max_attempts, Bound::positive, "-")};
  }
  void validate(const std::string& c = "fiber.") const {
    detail::check_fields(*this, c);
    require(balls_per_fiber >= 2, c + "balls_per_fiber", ">= 2 (a fibre is a chain)", balls_per_fiber);
    if (shape == FiberShape::hooked) {
      // Centres i and i+2 across a bend are 4r·cos(α/2) apart: α ≤ 90° keeps them from touching,
      // so the chain stays a set of non-overlapping balls (exact mass properties, one bond per link).
      require(hook_angle <= 90.0, c + "hook_angle", "<= 90 degrees", hook_angle);
      require(balls_per_fiber >= 4 * hook_balls + 2, c + "balls_per_fiber",
              ">= 4 hook_balls + 2 for a hooked fibre (two hook segments at each end and a straight middle)",
              balls_per_fiber);
    }
    for (int k = 0; k < 3; ++k) require_finite(c + "axis", axis[k]);
    require(axis.norm() > 0, c + "axis", "a non-zero vector", axis.norm());
  }
};

// ---- matrix ------------------------------------------------------------------------------------

struct MatrixSpec {
  double min_radius = 0.45e-3;     ///< r_min [m] (study: 0.45 mm)
  double max_radius = 0.72e-3;     ///< r_max [m] (study: 0.72 mm)
  /// n [-] = 1 − Σ V_ball / (V_domain − V_aggregate − V_fiber). Pick it near the porosity at which
  /// the balls jam in this geometry (walls and aggregate surfaces loosen the packing: measured
  /// 0.40 in a 15 mm box of balls alone, 0.47 in a 20 mm cylinder with 30 % aggregates, 0.44 in the
  /// default 37 mm × 75 mm mould; docs/specimen.md).
  double target_porosity = 0.45;
  /// How far the builder may move the porosity from the target (by scaling all matrix radii) to
  /// bring the locked-in stress to equilibration.target_stress [-]; 0 keeps the target exactly.
  double porosity_tolerance = 0.01;
  double density = 3000.0;         ///< ρ_m [kg/m³] (study: 3000)

  UniformRadius radius() const { return {min_radius, max_radius}; }
  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = MatrixSpec;
    return std::tuple{field("min_radius", &P::min_radius, Bound::positive, "m"),
                      field("max_radius", &P::max_radius, Bound::positive, "m"),
                      field("target_porosity", &P::target_porosity, Bound::unit_interval, "-"),
                      field("porosity_tolerance", &P::porosity_tolerance, Bound::unit_interval, "-"),
                      field("density", &P::density, Bound::positive, "kg/m3")};
  }
  void validate(const std::string& c = "matrix.") const {
    detail::check_fields(*this, c);
    require(max_radius >= min_radius, c + "max_radius", ">= min_radius", max_radius);
    // Random packings of balls cannot be made denser than about 0.36 porosity (random close
    // packing) without large overlaps; above 0.6 the balls hardly touch.
    require(target_porosity >= 0.25 && target_porosity <= 0.6, c + "target_porosity", "in [0.25, 0.6]",
            target_porosity);
    require(porosity_tolerance <= 0.05, c + "porosity_tolerance", "<= 0.05", porosity_tolerance);
  }
};

// ---- settling and equilibration -----------------------------------------------------------------

/// Knobs of steps 3 and 4. The DEM runs use the linear law for every pair, with these
/// parameters, a centred-difference integrator with local damping, and fixed walls; the
/// geometric packing of step 4 uses the same normal stiffness (kn = π r̄² E*/(R1 + R2)).
struct EquilibrationSpec {
  double effective_modulus = 10e9;      ///< E* [Pa] of the settling contacts (study: 10 GPa linear parts)
  double stiffness_ratio = 1.5;         ///< κ* [-]
  double damping_ratio = 0.2;           ///< β [-] of the contact dashpots
  /// μ [-] of the DEM runs (study: matrix 0.5). The geometric packing before them is frictionless
  /// (dense and isotropic); friction then lets the DEM run reach equilibrium in a few hundred steps
  /// where a frictionless packing near jamming creeps for tens of thousands.
  double friction = 0.5;
  double local_damping = 0.7;           ///< α [-] (PFC default)
  double time_step_safety = 0.5;        ///< f [-], dt = f·dt_crit
  int settle_max_steps = 20000;         ///< step 3: at most this many steps [-]
  /// Step 3: fibres that still overlap an aggregate by more than this [fraction of r_f] are deleted.
  double fiber_overlap_tolerance = 0.05;
  /// Step 4: locked-in isotropic stress the matrix radii are scaled to (within
  /// matrix.porosity_tolerance) [Pa]; 0: no scaling.
  double target_stress = 2e6;
  int packing_stages = 12;              ///< radius-growth stages of the geometric packing [-]
  int packing_stage_iterations = 300;   ///< minimiser iterations per growth stage, at most [-]
  int packing_max_iterations = 5000;    ///< minimiser iterations at full size (radius servo included), at most [-]
  double packing_force_ratio = 1e-2;    ///< the packing stops at this unbalanced-force ratio (the DEM run then goes to the target) [-]
  double unbalanced_force_ratio = 1e-4; ///< target mean |ΣF| / mean contact force of the DEM run [-]
  int max_steps = 200000;               ///< step 4: at most this many DEM steps [-]
  int check_interval = 100;             ///< steps between checks of the ratio [-]
  /// Stated tolerance on ball overlaps after equilibration [fraction of the smaller radius];
  /// the report gives the measured maximum and the tests check it.
  double overlap_tolerance = 0.05;

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = EquilibrationSpec;
    return std::tuple{field("effective_modulus", &P::effective_modulus, Bound::positive, "Pa"),
                      field("stiffness_ratio", &P::stiffness_ratio, Bound::positive, "-"),
                      field("damping_ratio", &P::damping_ratio, Bound::non_negative, "-"),
                      field("friction", &P::friction, Bound::non_negative, "-"),
                      field("local_damping", &P::local_damping, Bound::unit_interval, "-"),
                      field("time_step_safety", &P::time_step_safety, Bound::positive, "-"),
                      field("settle_max_steps", &P::settle_max_steps, Bound::non_negative, "-"),
                      field("fiber_overlap_tolerance", &P::fiber_overlap_tolerance, Bound::unit_interval, "-"),
                      field("target_stress", &P::target_stress, Bound::non_negative, "Pa"),
                      field("packing_stages", &P::packing_stages, Bound::positive, "-"),
                      field("packing_stage_iterations", &P::packing_stage_iterations, Bound::positive, "-"),
                      field("packing_max_iterations", &P::packing_max_iterations, Bound::positive, "-"),
                      field("packing_force_ratio", &P::packing_force_ratio, Bound::unit_interval, "-"),
                      field("unbalanced_force_ratio", &P::unbalanced_force_ratio, Bound::positive, "-"),
                      field("max_steps", &P::max_steps, Bound::non_negative, "-"),
                      field("check_interval", &P::check_interval, Bound::positive, "-"),
                      field("overlap_tolerance", &P::overlap_tolerance, Bound::unit_interval, "-")};
  }
  void validate(const std::string& c = "equilibration.") const {
    detail::check_fields(*this, c);
    require(damping_ratio < 1, c + "damping_ratio", "< 1 (underdamped)", damping_ratio);
    require(local_damping < 1, c + "local_damping", "< 1", local_damping);
    require(time_step_safety <= 0.8, c + "time_step_safety", "<= 0.8 (the engine's own check)", time_step_safety);
    require(unbalanced_force_ratio < 1, c + "unbalanced_force_ratio", "< 1", unbalanced_force_ratio);
  }
};

/// Step 7: which near pairs get a bond.
struct GroupingSpec {
  /// Pairs whose gap is at most this fraction of the smaller radius are bonded (matrix–matrix,
  /// matrix–aggregate, fibre–matrix); fibre links are always bonded.
  double bond_gap_ratio = 0.05;

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    return std::tuple{field("bond_gap_ratio", &GroupingSpec::bond_gap_ratio, Bound::unit_interval, "-")};
  }
  void validate(const std::string& c = "grouping.") const { detail::check_fields(*this, c); }
};

// ---- the whole spec ----------------------------------------------------------------------------

struct SpecimenSpec {
  std::string description;  ///< free text, carried into the outputs
  std::uint64_t seed = 1;   ///< every random choice of the build derives from it
  DomainSpec domain;
  AggregateSpec aggregate;
  FiberSpec fiber;
  MatrixSpec matrix;
  EquilibrationSpec equilibration;
  GroupingSpec grouping;

  /// Validates every field, then the checks across fields.
  /// `p` prefixes every key named in errors (e.g. "config.specimen.").
  void validate(const std::string& p = "") const {
    domain.validate(p + "domain.");
    aggregate.validate(p + "aggregate.");
    fiber.validate(p + "fiber.");
    matrix.validate(p + "matrix.");
    equilibration.validate(p + "equilibration.");
    grouping.validate(p + "grouping.");
    const double smallest = domain.smallest_dimension();
    const std::string smallest_name = p + domain.smallest_dimension_name();
    // A fibre must be able to turn in the mould, else orientations are cut off by the walls
    // and an isotropic distribution cannot be placed.
    if (fiber.volume_fraction > 0 && fiber.max_extent() > smallest) {
      throw InputError(p + "fiber: a fibre of " + std::to_string(fiber.balls_per_fiber) + " balls of radius " +
                       detail::format_value(fiber.ball_radius) + " m is " + detail::format_value(fiber.max_extent()) +
                       " m long, longer than the specimen's smallest dimension " + smallest_name + " = " +
                       detail::format_value(smallest) + " m: reduce fiber.balls_per_fiber or fiber.ball_radius");
    }
    const double d_max = aggregate.sieve_curve.back().size;
    if (aggregate.volume_fraction > 0 && d_max > 0.5 * smallest) {
      throw InputError(p + "aggregate.sieve_curve: the largest sieve size " + detail::format_value(d_max) +
                       " m is more than half the specimen's smallest dimension " + smallest_name + " = " +
                       detail::format_value(smallest) + " m: the aggregates cannot be placed");
    }
    // Random sequential placement of convex polyhedra jams well below dense packing: with a
    // one-sieve-class gradation it stalls near 0.4–0.45, with broad gradations somewhat higher.
    // Above 0.55 it cannot succeed (the builder would give up after max_attempts per aggregate).
    require(aggregate.volume_fraction <= 0.55, p + "aggregate.volume_fraction",
            "<= 0.55 (random placement of polyhedra cannot fit more; such fractions cannot fit)",
            aggregate.volume_fraction);
    require(fiber.volume_fraction <= 0.1, p + "fiber.volume_fraction", "<= 0.1 (fibres cannot be placed randomly beyond this)",
            fiber.volume_fraction);
    const double solids = aggregate.volume_fraction + fiber.volume_fraction;
    require(solids <= 0.6, p + "fiber.volume_fraction",
            "such that aggregate.volume_fraction + fiber.volume_fraction <= 0.6 (the matrix needs the rest; "
            "these fractions cannot fit)", fiber.volume_fraction);
    // The matrix balls must be able to fill the space between the inclusions.
    require(matrix.max_radius < 0.25 * smallest, p + "matrix.max_radius", "< a quarter of the specimen's smallest dimension",
            matrix.max_radius);
    require(aggregate.min_gap < aggregate.sieve_curve.front().size, p + "aggregate.min_gap",
            "< the smallest sieve size", aggregate.min_gap);
  }
};

}  // namespace sfrcdem::specimen
