#pragma once
// Filling a polyhedron with overlapping spheres ("pebbles") to make a rigid clump whose union
// has the polyhedron's volume and follows its faces.
//
// Method: greedy maximum-coverage placement of inscribed spheres, then a common growth of the
// radii that makes the union's volume equal the target.
//   1. Voxelise the bounding box (spacing h = ℓ/resolution, ℓ its longest side). Each voxel centre
//      x has the depth δ(x) = −sd(x), sd the polyhedron's signed distance; voxels with δ > 0 are
//      the body, and all start uncovered.
//   2. Candidate pebbles: body voxel centres c (every second lattice point in each direction) with
//      δ(c) ≥ r_min, radius r = δ(c) — the largest sphere centred there that stays inside, so a
//      pebble touches the nearest face and crosses none.
//   3. Repeatedly place the candidate whose sphere covers the most still-uncovered body voxels,
//      until the covered fraction reaches coverage_ratio, max_pebbles are placed, or no candidate
//      adds a voxel. Coverage is submodular, so gains only fall and a stale gain is an upper
//      bound: a lazy priority queue (Minoux 1978, "Accelerated greedy algorithms for maximizing
//      submodular set functions") re-evaluates only the candidates that reach the top, and
//      accepts one whose fresh gain is within (1 − 1/16) of the next bound (the "(1 − ε) lazy
//      greedy"). Gains are estimated on every second voxel row in y and z; coverage itself is
//      counted exactly. Ties go to the lower candidate index, so the fill is deterministic.
//   4. Inscribed spheres leave scallops between their tangent points, so their union falls short
//      of V (about 5 % at coverage 0.95). All radii then grow by one offset t ∈ [0, t_max],
//      t_max = max_protrusion_ratio·d_eq, chosen by a bracketing root finder (Illinois) so that
//      V_union(t) = target_volume_ratio·V. No pebble then crosses a face by more than t, and the
//      union surface lies within [−gap, +t] of the faces. With the defaults t ≈ 0.008·d_eq.
//   5. The union's volume, centroid and inertia are integrated by union_mass_properties
//      (sphere_union.hpp), never summed over pebbles (overlaps would count twice).
// Greedy coverage places the big central pebble first, then fills edges and corners with
// smaller ones; r_min (relative to the equivalent-sphere diameter d_eq = (6V/π)^⅓) bounds how far
// into sharp corners it goes and the smallest contact radius the clump offers. Related method:
// the Euclidean-map sphere filling of CLUMP (Angelidakis et al. 2021, SoftwareX 15:100735).
// The fill is similar under scaling: a template filled at unit size and scaled by D gives the
// fill of the scaled template (so fill each template once).
#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <queue>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/specimen/polyhedron.hpp"
#include "sfrcdem/specimen/sphere_union.hpp"

namespace sfrcdem::specimen {

struct PebbleFillParams {
  double min_radius_ratio = 0.04;      ///< r_min/d_eq [-], d_eq = (6V/π)^⅓ the equivalent-sphere diameter
  int max_pebbles = 200;               ///< upper bound on the pebble count [-]
  double coverage_ratio = 0.95;        ///< inscribed pebbles are placed until they cover this fraction of V [-]
  double target_volume_ratio = 1.0;    ///< then radii grow by a common offset until V_union/V is this [-]
  double max_protrusion_ratio = 0.03;  ///< t_max/d_eq [-]: bound on that offset, so on any protrusion; 0: inscribed only
  int resolution = 96;                 ///< coverage voxels along the longest side of the bounding box [-]
  int integration_resolution = 160;    ///< lines of union_mass_properties for the union [-]

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = PebbleFillParams;
    return std::tuple{field("min_radius_ratio", &P::min_radius_ratio, Bound::positive, "-"),
                      field("max_pebbles", &P::max_pebbles, Bound::positive, "-"),
                      field("coverage_ratio", &P::coverage_ratio, Bound::unit_interval, "-"),
                      field("target_volume_ratio", &P::target_volume_ratio, Bound::positive, "-"),
                      field("max_protrusion_ratio", &P::max_protrusion_ratio, Bound::non_negative, "-"),
                      field("resolution", &P::resolution, Bound::positive, "-"),
                      field("integration_resolution", &P::integration_resolution, Bound::positive, "-")};
  }

  void validate(std::string_view context = "") const {
    detail::check_fields(*this, context);
    const std::string c(context);
    require(min_radius_ratio < 0.5, c + "min_radius_ratio", "< 0.5", min_radius_ratio);
    require(coverage_ratio > 0, c + "coverage_ratio", "> 0", coverage_ratio);
    require(target_volume_ratio <= 1.2, c + "target_volume_ratio", "<= 1.2", target_volume_ratio);
    require(max_protrusion_ratio <= 0.2, c + "max_protrusion_ratio", "<= 0.2", max_protrusion_ratio);
    require(resolution >= 16 && resolution <= 1024, c + "resolution", "in [16, 1024]", resolution);
    require(integration_resolution >= 8, c + "integration_resolution", ">= 8", integration_resolution);
    // The coverage grid must resolve the smallest pebble, else small pebbles cover no voxel.
    require(min_radius_ratio * resolution >= 1.0, c + "min_radius_ratio",
            ">= 1/resolution (the smallest pebble must span a voxel)", min_radius_ratio);
  }
};

struct PebbleFill {
  std::vector<Sphere> pebbles;     ///< centres and radii in the polyhedron's frame [m]
  MassProperties properties;       ///< of the union, at unit density (mass = volume)
  double coverage = 0.0;           ///< voxel fraction covered by the inscribed pebbles [-]
  double offset = 0.0;             ///< t [m], the common growth of all radii after placement
  double volume_ratio = 0.0;       ///< V_union / V_polyhedron [-]
  double max_protrusion = 0.0;     ///< max over pebbles of r − depth(centre) [m] (= t up to round-off)
  bool target_reached = false;     ///< |V_union/V − target_volume_ratio| ≤ 0.002
};

namespace pebble_detail {

struct Grid {
  Vec3 origin;  ///< corner of voxel (0, 0, 0)
  double h;
  int nx, ny, nz;
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * static_cast<std::size_t>(nx) + i;
  }
  Vec3 center(int i, int j, int k) const { return origin + h * Vec3(i + 0.5, j + 0.5, k + 0.5); }
};

/// One bit per voxel, rows along x packed in 64-bit words, so counting and clearing a run of
/// voxels costs a popcount per 64 voxels.
class RowBits {
 public:
  RowBits(int nx, int rows) : words_((nx + 63) / 64), bits_(static_cast<std::size_t>(words_) * rows, 0) {}
  void set(int row, int i) { bits_[offset(row) + (i >> 6)] |= std::uint64_t{1} << (i & 63); }
  /// Set bits among i0 … i1 (inclusive) of the row.
  long count(int row, int i0, int i1) const {
    long n = 0;
    const std::size_t base = offset(row);
    for (int w = i0 >> 6; w <= (i1 >> 6); ++w) {
      const std::uint64_t x = bits_[base + w] & mask(w, i0, i1);
      if (x != 0) n += std::popcount(x);  // mostly covered late in the fill: skip the popcount
    }
    return n;
  }
  void clear(int row, int i0, int i1) {
    const std::size_t base = offset(row);
    for (int w = i0 >> 6; w <= (i1 >> 6); ++w) bits_[base + w] &= ~mask(w, i0, i1);
  }

 private:
  std::size_t offset(int row) const { return static_cast<std::size_t>(row) * words_; }
  static std::uint64_t mask(int w, int i0, int i1) {
    const int lo = std::max(i0 - 64 * w, 0), hi = std::min(i1 - 64 * w, 63);
    const std::uint64_t upper = hi == 63 ? ~std::uint64_t{0} : (std::uint64_t{1} << (hi + 1)) - 1;
    return upper & ~((std::uint64_t{1} << lo) - 1);
  }
  int words_;
  std::vector<std::uint64_t> bits_;
};

/// Calls row(row index, i0, i1) for each x-run of voxels whose centres lie within r of the
/// centre of voxel (ci, cj, ck); with step 2 only for every second row in y and in z (counted
/// from the centre, so the sample stays symmetric).
template <class Row>
void for_each_row_in_sphere(const Grid& g, int ci, int cj, int ck, double r, Row&& row, int step = 1) {
  const double rh = r / g.h;
  const int reach = static_cast<int>(std::floor(rh)) / step * step;
  const double rh2 = rh * rh;
  for (int dk = -reach; dk <= reach; dk += step) {
    const int k = ck + dk;
    if (k < 0 || k >= g.nz) continue;
    for (int dj = -reach; dj <= reach; dj += step) {
      const int j = cj + dj;
      if (j < 0 || j >= g.ny) continue;
      const double rest = rh2 - static_cast<double>(dj * dj + dk * dk);
      if (rest < 0) continue;
      const int half = static_cast<int>(std::floor(std::sqrt(rest)));
      const int i0 = std::max(0, ci - half), i1 = std::min(g.nx - 1, ci + half);
      if (i0 <= i1) row(k * g.ny + j, i0, i1);
    }
  }
}

inline std::vector<Sphere> grown(const std::vector<Sphere>& s, double t) {
  std::vector<Sphere> out = s;
  for (Sphere& p : out) p.radius += t;
  return out;
}

}  // namespace pebble_detail

/// Fills `body` with overlapping pebbles (see the header comment). Pebbles are in the
/// polyhedron's own frame; a template in its principal frame gives pebbles in the body frame.
inline PebbleFill fill_with_pebbles(const Polyhedron& body, const PebbleFillParams& params = {}) {
  using namespace pebble_detail;
  params.validate("pebble fill: ");
  const double volume = body.volume();
  const double d_eq = std::cbrt(6.0 * volume / std::numbers::pi);
  const double r_min = params.min_radius_ratio * d_eq;

  const Eigen::AlignedBox3d box = body.bounding_box();
  Grid g;
  g.h = box.sizes().maxCoeff() / params.resolution;
  g.nx = std::max(1, static_cast<int>(std::ceil(box.sizes().x() / g.h)));
  g.ny = std::max(1, static_cast<int>(std::ceil(box.sizes().y() / g.h)));
  g.nz = std::max(1, static_cast<int>(std::ceil(box.sizes().z() / g.h)));
  g.origin = box.center() - 0.5 * g.h * Vec3(g.nx, g.ny, g.nz);

  RowBits uncovered(g.nx, g.ny * g.nz);
  struct Candidate {
    int i, j, k;
    double radius;
  };
  std::vector<Candidate> candidates;
  long body_voxels = 0;
  const bool convex = body.is_convex();
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 x = g.center(i, j, k);
        // For a convex body the max plane distance is the exact depth inside; outside only its
        // sign matters.
        const double d = convex ? -body.max_plane_distance(x) : -body.signed_distance(x);
        if (d <= 0) continue;
        uncovered.set(k * g.ny + j, i);
        ++body_voxels;
        // Candidate centres on every second lattice point: neighbouring centres give nearly the
        // same sphere, and this divides the candidates by eight.
        if (d >= r_min && i % 2 == 0 && j % 2 == 0 && k % 2 == 0) candidates.push_back({i, j, k, d});
      }
  if (candidates.empty()) {
    throw InputError("pebble fill: min_radius_ratio must be small enough for one pebble to fit (no point "
                     "lies that deep), got " + detail::format_value(params.min_radius_ratio));
  }

  // The greedy ranks candidates by an estimate of their gain from every second row in y and z
  // (a quarter of the work; ×4); coverage itself is counted exactly when a pebble is placed.
  auto gain_of = [&](const Candidate& c) {
    long n = 0;
    for_each_row_in_sphere(
        g, c.i, c.j, c.k, c.radius, [&](int row, int i0, int i1) { n += uncovered.count(row, i0, i1); }, 2);
    return 4 * n;
  };

  struct Entry {
    long gain;      ///< an upper bound on the candidate's gain (exact when last evaluated)
    int candidate;
  };
  auto lower_priority = [](const Entry& a, const Entry& b) {
    return a.gain != b.gain ? a.gain < b.gain : a.candidate > b.candidate;
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(lower_priority)> queue(lower_priority);
  for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
    // Lattice points within r of a lattice point: at most the volume of a sphere of radius
    // r + h√3/2, in voxels.
    const double rr = candidates[c].radius / g.h + 0.5 * std::sqrt(3.0);
    queue.push({static_cast<long>(std::ceil(4.0 / 3.0 * std::numbers::pi * rr * rr * rr)), c});
  }

  PebbleFill fill;
  const long target = static_cast<long>(std::ceil(params.coverage_ratio * static_cast<double>(body_voxels)));
  long covered = 0;
  while (!queue.empty() && covered < target && static_cast<int>(fill.pebbles.size()) < params.max_pebbles) {
    const Entry top = queue.top();
    queue.pop();
    const Candidate& c = candidates[top.candidate];
    const long gain = gain_of(c);
    if (gain == 0) continue;  // (nearly) covered already, and coverage only grows
    // Accept when the fresh gain is within (1 − ε) of the best bound left (ε = 1/16): every
    // other gain is at most its stale value, so this is a (1 − ε)-greedy step up to the row
    // sampling of the estimate. Waiting for exact ties would re-evaluate many near-equal
    // candidates per pebble for no visible change of the fill.
    if (!queue.empty() && 16 * gain < 15 * queue.top().gain) {
      queue.push({gain, top.candidate});
      continue;
    }
    for_each_row_in_sphere(g, c.i, c.j, c.k, c.radius, [&](int row, int i0, int i1) {
      covered += uncovered.count(row, i0, i1);
      uncovered.clear(row, i0, i1);
    });
    fill.pebbles.push_back({g.center(c.i, c.j, c.k), c.radius});
  }
  fill.coverage = static_cast<double>(covered) / static_cast<double>(body_voxels);

  // Grow every radius by the offset t ∈ [0, t_max] that makes V_union(t) = target·V. V_union is
  // increasing in t, so a bracketing root finder (Illinois regula falsi) converges safely.
  const double target_volume = params.target_volume_ratio * volume;
  const int res = params.integration_resolution;
  auto volume_at = [&](double t) { return union_mass_properties(grown(fill.pebbles, t), 1.0, res).volume; };
  double t = 0.0;
  const double t_max = params.max_protrusion_ratio * d_eq;
  double v0 = volume_at(0.0);
  if (v0 < target_volume && t_max > 0) {
    const double v1 = volume_at(t_max);
    if (v1 <= target_volume) {
      t = t_max;
    } else {
      double a = 0.0, fa = v0 - target_volume, b = t_max, fb = v1 - target_volume;
      int side = 0;
      for (int it = 0; it < 60; ++it) {
        t = (a * fb - b * fa) / (fb - fa);
        const double ft = volume_at(t) - target_volume;
        if (std::abs(ft) <= 2e-5 * volume || b - a <= 1e-9 * d_eq) break;
        if ((ft > 0) == (fb > 0)) {
          b = t;
          fb = ft;
          if (side == 1) fa *= 0.5;  // Illinois: halve the stale end's value
          side = 1;
        } else {
          a = t;
          fa = ft;
          if (side == -1) fb *= 0.5;
          side = -1;
        }
      }
    }
  }
  fill.offset = t;
  for (Sphere& p : fill.pebbles) p.radius += t;
  fill.properties = union_mass_properties(fill.pebbles, 1.0, res);
  fill.volume_ratio = fill.properties.volume / volume;
  fill.target_reached = std::abs(fill.volume_ratio - params.target_volume_ratio) <= 0.002 ||
                        (t == 0.0 && fill.volume_ratio >= params.target_volume_ratio);
  fill.max_protrusion = -std::numeric_limits<double>::infinity();
  for (const Sphere& s : fill.pebbles)
    fill.max_protrusion = std::max(fill.max_protrusion, s.radius + body.signed_distance(s.center));
  return fill;
}

/// A pebble fill re-expressed as a rigid body: pebbles about the union's centroid along its
/// principal axes, so the clump's inertia is diagonal. For a template placed with sieve size D,
/// rotation q and template-centroid position p (AggregatePlacement), at density ρ:
///   clump centroid   x_c = p + q·(D·centroid_in_template)
///   clump rotation   q_c = q·orientation_in_template         (principal frame → world)
///   pebble i         x_i = x_c + q_c·(D·pebbles[i].center),  radius D·pebbles[i].radius
///   mass             m = ρ·D³·volume,   principal moments ρ·D⁵·principal_moments
struct PebbleClump {
  std::vector<Sphere> pebbles;              ///< in the union's principal frame [m]
  double volume = 0.0;                      ///< V_union [m³]
  Vec3 principal_moments = Vec3::Zero();    ///< I₁ ≤ I₂ ≤ I₃ at unit density [m⁵]
  Vec3 centroid_in_template = Vec3::Zero(); ///< union centroid in the filled polyhedron's frame [m]
  Quat orientation_in_template = Quat::Identity();  ///< principal frame → polyhedron frame
};

inline PebbleClump principal_clump(const PebbleFill& fill) {
  if (fill.pebbles.empty()) throw InputError("pebble fill: pebbles must not be empty");
  const PrincipalFrame pf = principal_frame(fill.properties.inertia);
  PebbleClump c;
  c.volume = fill.properties.volume;
  c.principal_moments = pf.moments;
  c.centroid_in_template = fill.properties.centroid;
  c.orientation_in_template = pf.orientation();
  const Mat3 to_body = pf.axes.transpose();
  for (const Sphere& s : fill.pebbles) c.pebbles.push_back({to_body * (s.center - c.centroid_in_template), s.radius});
  return c;
}

}  // namespace sfrcdem::specimen
