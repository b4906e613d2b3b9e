#pragma once
// Axial force and stress in the steel fibres (docs/measurements.md §5, the study's Fig. 26):
// one value per intact bond inside a fibre, and the study's summary by fibre orientation
// (along / across the load axis) and position (edge / centre of the section).
//   N = −f·n   (tension positive; f the bond's spring force on ball 2, n from ball 1 to ball 2),
//   σ = N / (π r_f²), r_f the fibre's radius (the smaller of the two balls).
// Spring force only (ContactLaw::elastic_force), like the mean stress: the dashpots are not in
// the steel. A fibre's orientation is the line from its first ball to its last one (chain
// order), its position the radial distance of its centroid over the specimen's radius; "edge"
// is the outer ring of the same area as the central disk (r > R/√2).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/observe/specimen_axes.hpp"

namespace sfrcdem::observe {

/// A fibre axis within 45° of the load axis counts as "along" it.
inline constexpr double kAlongCosine = 0.70710678118654752;
/// Radial position (over the specimen radius) from which a fibre counts as "edge": R/√2.
inline constexpr double kEdgeFraction = 0.70710678118654752;

struct FiberBondStress {
  std::int32_t fiber = -1;
  std::uint32_t particle1 = 0, particle2 = 0;
  Vec3 midpoint = Vec3::Zero();  ///< between the two centres [m]
  double axial_force = 0.0;      ///< N [N], tension positive
  double axial_stress = 0.0;     ///< σ [Pa], tension positive
  bool along = false;            ///< the fibre lies within 45° of the load axis
  bool edge = false;             ///< the fibre's centroid lies in the outer ring
};

struct StressStats {
  std::size_t count = 0;
  double mean = 0.0;      ///< [Pa]
  double mean_abs = 0.0;  ///< mean |σ| [Pa]
  double min = 0.0;       ///< most compressive [Pa]
  double max = 0.0;       ///< most tensile [Pa]
  void add(double s) {
    min = count ? std::min(min, s) : s;
    max = count ? std::max(max, s) : s;
    ++count;
    mean += (s - mean) / static_cast<double>(count);
    mean_abs += (std::abs(s) - mean_abs) / static_cast<double>(count);
  }
};

struct FiberStressSummary {
  StressStats all, along, across, edge, centre;
  StressStats along_edge, along_centre, across_edge, across_centre;
};

/// The fibres of a specimen: fibre id per particle (−1 outside fibres, ids 0 … F−1, each fibre's
/// balls in chain order), and the orientation and position class of each fibre, fixed at the
/// instant it is taken (before the test).
struct FiberClasses {
  std::vector<std::int32_t> fiber_of_particle;
  std::vector<std::uint8_t> along, edge;  ///< per fibre

  std::size_t fibers() const { return along.size(); }
};

inline FiberClasses classify_fibers(const core::ParticleStore& p, std::span<const std::int32_t> fiber_of_particle,
                                    const SpecimenAxes& axes) {
  if (fiber_of_particle.size() != p.size() && !fiber_of_particle.empty())
    throw InputError("fibre classes: " + std::to_string(fiber_of_particle.size()) + " fibre ids for " +
                     std::to_string(p.size()) + " particles");
  FiberClasses c;
  c.fiber_of_particle.assign(fiber_of_particle.begin(), fiber_of_particle.end());
  std::int32_t fibers = 0;
  for (std::int32_t f : fiber_of_particle) fibers = std::max(fibers, f + 1);
  const auto nf = static_cast<std::size_t>(fibers);
  std::vector<std::int64_t> first(nf, -1), last(nf, -1);
  std::vector<Vec3> sum(nf, Vec3::Zero());
  std::vector<std::size_t> balls(nf, 0);
  for (std::size_t i = 0; i < fiber_of_particle.size(); ++i) {
    const std::int32_t f = fiber_of_particle[i];
    if (f < 0) continue;
    const auto k = static_cast<std::size_t>(f);
    if (first[k] < 0) first[k] = static_cast<std::int64_t>(i);
    last[k] = static_cast<std::int64_t>(i);
    sum[k] += p.position(i), ++balls[k];
  }
  c.along.assign(nf, 0), c.edge.assign(nf, 0);
  for (std::size_t k = 0; k < nf; ++k) {
    if (balls[k] == 0) continue;
    const Vec3 d = p.position(static_cast<std::size_t>(last[k])) - p.position(static_cast<std::size_t>(first[k]));
    c.along[k] = d.norm() > 0 && std::abs(d.normalized().dot(axes.axis)) >= kAlongCosine;
    c.edge[k] = axes.radial_distance(sum[k] / static_cast<double>(balls[k])) > kEdgeFraction * axes.radius;
  }
  return c;
}

/// Every intact bond between two balls of one fibre, now.
template <class Sim>
std::vector<FiberBondStress> fiber_bond_stresses(const Sim& sim, const FiberClasses& fibers) {
  std::vector<FiberBondStress> out;
  if (fibers.fiber_of_particle.empty()) return out;
  const core::ParticleStore& p = sim.particles();
  if (fibers.fiber_of_particle.size() != p.size())
    throw InputError("fibre stress: fibre ids of " + std::to_string(fibers.fiber_of_particle.size()) +
                     " particles for a simulation of " + std::to_string(p.size()));
  sim.visit_contact_lists([&]<class L>(const auto& list, const auto& params) {
    if constexpr (L::bonded) {
      for (std::size_t c = 0; c < list.size(); ++c) {
        const std::uint32_t a = list.i[c], b = list.j[c];
        const std::int32_t f = fibers.fiber_of_particle[a];
        if (f < 0 || fibers.fiber_of_particle[b] != f || !L::is_bonded(list.state[c])) continue;
        const Vec3 branch = p.position(b) - p.position(a);
        const double length = branch.norm();
        if (!(length > 0)) throw SimulationError("fibre stress: balls " + std::to_string(a) + " and " + std::to_string(b) + " coincide");
        const Vec3 force = L::elastic_force(params[list.params[c]], list.state[c]).force;
        const double r = std::min(p.radius[a], p.radius[b]);
        FiberBondStress s;
        s.fiber = f, s.particle1 = a, s.particle2 = b;
        s.midpoint = 0.5 * (p.position(a) + p.position(b));
        s.axial_force = -force.dot(branch / length);
        s.axial_stress = s.axial_force / (std::numbers::pi * r * r);
        s.along = fibers.along.at(static_cast<std::size_t>(f)) != 0;
        s.edge = fibers.edge.at(static_cast<std::size_t>(f)) != 0;
        out.push_back(s);
      }
    }
  });
  return out;
}

inline FiberStressSummary summarize(std::span<const FiberBondStress> bonds) {
  FiberStressSummary s;
  for (const FiberBondStress& b : bonds) {
    const double v = b.axial_stress;
    s.all.add(v);
    (b.along ? s.along : s.across).add(v);
    (b.edge ? s.edge : s.centre).add(v);
    (b.along ? (b.edge ? s.along_edge : s.along_centre) : (b.edge ? s.across_edge : s.across_centre)).add(v);
  }
  return s;
}

}  // namespace sfrcdem::observe
