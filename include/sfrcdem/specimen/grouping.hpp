#pragma once
// Step 7 of the builder (builder.hpp): which pairs of a built specimen are bonded and which touch,
// by contact group, with the report's contact, bond, overlap and coordination figures.
// Bonded across bodies: every pair with a matrix ball within bond_gap_ratio·min(r) (matrix–matrix,
// the ITZ, fibre–matrix); inside a fibre: every link of neighbouring balls. Fibre–fibre between
// fibres, fibre–aggregate and aggregate–aggregate stay unbonded.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/io/group_table_json.hpp"
#include "sfrcdem/specimen/report.hpp"
#include "sfrcdem/specimen/specimen.hpp"
#include "sfrcdem/specimen/sphere_grid.hpp"

namespace sfrcdem::specimen {

/// Step 7: bonds and touching contacts by group, over every pair of particles of different bodies.
inline void group_specimen(Specimen& s, const Eigen::AlignedBox3d& box, SpecimenReport& report) {
  const core::ParticleStore& p = s.particles;
  const std::size_t n = p.size();
  const double ratio = s.spec.grouping.bond_gap_ratio;
  const double small = std::max(s.spec.matrix.max_radius, s.spec.fiber.ball_radius);
  builder_detail::SphereGrid grid(box, 2.0 * small);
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
  report.groups.clear();
  static const char* law_names[] = {"linear", "linear_parallel_bond", "soft_bond"};  // SpecimenGroups' order
  for (std::size_t g = 0; g < groups; ++g) {
    const core::GroupEntry& e = table.groups()[g];
    report.groups.push_back({e.name, e.unbonded.valid() ? law_names[e.unbonded.law] : "",
                              e.bonded.valid() ? law_names[e.bonded.law] : "", contacts[g], bonds[g]});
  }
  report.contact_count = touching;
  report.bond_count = s.bonds.size();
  report.max_overlap_ratio = overlap_max;
  report.max_pebble_overlap_ratio = pebble_overlap_max;
  report.mean_overlap_ratio = overlap_pairs ? overlap_sum / static_cast<double>(overlap_pairs) : 0.0;
  std::size_t matrix_balls = 0, matrix_total = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (p.phase[i] == kMatrixPhase) ++matrix_balls, matrix_total += matrix_links[i];
  report.matrix_coordination_number =
      matrix_balls ? static_cast<double>(matrix_total) / static_cast<double>(matrix_balls) : 0.0;
  report.coordination_number = n ? 2.0 * static_cast<double>(linked) / static_cast<double>(n) : 0.0;
}


}  // namespace sfrcdem::specimen
