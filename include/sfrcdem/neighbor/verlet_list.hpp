#pragma once
// Cell list + Verlet skin. The list holds every pair (i < j) whose surfaces are closer than
// the skin, found by binning particles into cubic cells and searching the cells around each.
// It is rebuilt only when some particle has moved more than half the skin since the last
// build, so between builds no pair can come into contact unseen: each of the two has moved
// less than skin/2. The per-step cost is one squared-displacement test per particle.
//
// Cells are sized for the small particles, not for the largest: edge 2·r_c + skin, r_c chosen
// among the radii's quantiles for the least search work (cell_for_search). A small particle
// (2r + skin ≤ edge) searches the 27 cells around it for small partners; a large one (an SFRC
// specimen's biggest aggregate pebbles, up to 6× the matrix balls) searches as many cells as
// its reach r + R_max + skin needs, for every partner. In the study-size SFRC1 specimen a grid
// of 2·R_max + skin (7.9 mm) holds ~250 particles a cell, so each tests ~6,700 candidates; at
// 3.5 mm a small one tests ~570 and the rebuild is 3.7× faster (441 → 118 ms). With a narrow
// size distribution (a granular packing) the plain grid is kept: every particle is small.
//
// The list is stored as compressed rows (row i: neighbours j > i, ascending), so a pair's
// slot is found by a short scan of row i. The rows are the pair set in a fixed order: the
// same for any grid, thread count or search order, so the grid's choice changes no result.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/neighbor_slot.hpp"
#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/core/particle_store.hpp"

namespace sfrcdem::neighbor {

/// The skin an engine picks when none is given: a tenth of the mean radius [m] (0 for no particles).
inline double default_skin(const core::ParticleStore& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.radius[i];
  return p.size() ? 0.1 * sum / static_cast<double>(p.size()) : 0.0;
}

/// The pairs the engine leaves out of the list: two pebbles of one rigid clump.
inline auto same_clump(const core::ParticleStore& p) {
  return [&p](std::size_t a, std::size_t b) { return p.body[a] >= 0 && p.body[a] == p.body[b]; };
}

using core::kNoSlot;

class VerletList {
 public:
  explicit VerletList(double skin = 0.0) { set_skin(skin); }

  void set_skin(double skin) {
    require_non_negative("neighbor.skin", skin);
    skin_ = skin;
  }
  double skin() const { return skin_; }

  /// True when the list must be rebuilt (first use, a particle added, a particle moved more
  /// than skin/2, or a non-finite position, which the caller's finiteness check then names).
  /// `threads`: of the scan, over the integrator's particle chunks (each thread reads the
  /// positions it has just drifted, so their cache lines stay on its core).
  bool needs_rebuild(const core::ParticleStore& p, int threads = 1) const {
    if (built_size_ != p.size()) return true;
    const double limit = 0.25 * skin_ * skin_;
    const std::size_t n = p.size(), chunks = core::chunk_count(n);
    const double *x = p.x.data(), *y = p.y.data(), *z = p.z.data();
    const double *x0 = x0_.data(), *y0 = y0_.data(), *z0 = z0_.data();
    chunk_stale_.assign(chunks, 0);
    core::for_each_chunk(chunks, threads, [&](std::size_t k) {
      const core::ChunkRange r = core::chunk_range(k, n);
      // Max over the column (vectorises); the plain sum carries any NaN through to the test.
      double worst = 0.0, sum = 0.0;
      for (std::size_t i = r.first; i < r.last; ++i) {
        const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
        const double d2 = dx * dx + dy * dy + dz * dz;
        worst = d2 > worst ? d2 : worst;
        sum += d2;
      }
      chunk_stale_[k] = !(worst <= limit) || sum != sum;
    });
    return std::find(chunk_stale_.begin(), chunk_stale_.end(), 1) != chunk_stale_.end();
  }

  /// Rebuilds the list. `excluded(i, j)` removes pairs that can never be in contact (two
  /// pebbles of one clump).
  /// `threads`: of the pair search (core/parallel.hpp); the list is the same for any count.
  template <class Excluded>
  void build(const core::ParticleStore& p, Excluded&& excluded, int threads) {
    const std::size_t n = p.size();
    built_size_ = n;
    x0_.assign(p.x.begin(), p.x.begin() + n);
    y0_.assign(p.y.begin(), p.y.begin() + n);
    z0_.assign(p.z.begin(), p.z.begin() + n);
    offsets_.assign(n + 1, 0);
    neighbors_.clear();
    ++builds_;
    if (n == 0) return;

    double lo[3] = {p.x[0], p.y[0], p.z[0]}, hi[3] = {p.x[0], p.y[0], p.z[0]};
    double r_max = 0.0, radius_sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double c[3] = {p.x[i], p.y[i], p.z[i]};
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(c[k])) p.check_finite();
        lo[k] = std::min(lo[k], c[k]);
        hi[k] = std::max(hi[k], c[k]);
      }
      r_max = std::max(r_max, p.radius[i]);
      radius_sum += p.radius[i];
    }
    const double volume = std::max(hi[0] - lo[0], 2 * r_max) * std::max(hi[1] - lo[1], 2 * r_max) *
                          std::max(hi[2] - lo[2], 2 * r_max);
    double cell = cell_for_search(p, r_max, radius_sum, static_cast<double>(n) / volume);
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(hi[k] - lo[k]) || !std::isfinite(cell) || !(cell > 0))
        throw SimulationError("neighbour list: the particles spread over more than 1e308 m, or a radius or the skin "
                              "is not finite (a particle escaped, or a checkpoint is corrupt)");
    // Bound the grid to about 2 cells per particle, so a few far-flung particles cannot blow
    // up memory; cells then grow, which costs time, not correctness.
    long dims[3];
    for (;;) {
      double cells = 1.0;
      for (int k = 0; k < 3; ++k) {
        // At most 1e9 per axis before the cast (a span of 1e300 cells would not fit a long):
        // such a grid is far above the bound, so the cells grow anyway.
        dims[k] = std::max(1L, static_cast<long>(std::min((hi[k] - lo[k]) / cell, 1e9)) + 1);
        cells *= static_cast<double>(dims[k]);
      }
      if (cells <= 2.0 * static_cast<double>(n) + 27.0) break;
      cell *= 1.26;
    }
    cell_edge_ = cell;
    const std::size_t n_cells = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
    const double inv_cell = 1.0 / cell;

    // Counting sort of particles by cell.
    cell_of_.resize(n);
    cell_start_.assign(n_cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      long c[3];
      const double pos[3] = {p.x[i], p.y[i], p.z[i]};
      for (int k = 0; k < 3; ++k) c[k] = std::min(dims[k] - 1, static_cast<long>((pos[k] - lo[k]) * inv_cell));
      cell_of_[i] = static_cast<std::uint32_t>((c[2] * dims[1] + c[1]) * dims[0] + c[0]);
      ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
    sorted_.resize(n);
    {
      std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
      for (std::size_t i = 0; i < n; ++i) sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    }

    // Small: 2r + skin ≤ cell, so a small pair is closer than one cell edge and lies in
    // neighbouring cells. A large particle's partners lie within floor(reach/cell) + 1 cells.
    auto is_small = [&](std::size_t i) { return 2.0 * p.radius[i] + skin_ <= cell; };
    const double large_reach = r_max + skin_;

    // Each particle's row (its neighbours j > i, sorted) depends on nothing but the positions,
    // so chunks of particles fill their rows in parallel and are joined in chunk order. A small
    // particle finds its small partners j > i; a large one every partner j > i and the small
    // ones j < i too, whose rows get them afterwards (`chunk_cross_`, few: large ones are rare).
    const std::size_t chunks = core::chunk_count(n);
    if (chunk_rows_.size() < chunks) chunk_rows_.resize(chunks), chunk_cross_.resize(chunks);
    core::for_each_chunk(chunks, threads, [&](std::size_t k) {
      std::vector<std::uint32_t>& out = chunk_rows_[k];
      std::vector<std::array<std::uint32_t, 2>>& cross = chunk_cross_[k];
      out.clear();
      cross.clear();
      std::vector<std::uint32_t> row;
      const core::ChunkRange r = core::chunk_range(k, n);
      for (std::size_t i = r.first; i < r.last; ++i) {
        const std::uint32_t ci = cell_of_[i];
        const long cx = ci % dims[0], cy = (ci / dims[0]) % dims[1], cz = ci / (dims[0] * dims[1]);
        const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
        const bool small = is_small(i);
        const long w = small ? 1 : static_cast<long>(std::floor((ri + large_reach) / cell)) + 1;
        row.clear();
        const long z0 = std::max(0L, cz - w), z1 = std::min(dims[2] - 1, cz + w);
        const long y0 = std::max(0L, cy - w), y1 = std::min(dims[1] - 1, cy + w);
        const long x0 = std::max(0L, cx - w), x1 = std::min(dims[0] - 1, cx + w);
        for (long zz = z0; zz <= z1; ++zz)
          for (long yy = y0; yy <= y1; ++yy)
            for (long xx = x0; xx <= x1; ++xx) {
              const std::size_t c = static_cast<std::size_t>((zz * dims[1] + yy) * dims[0] + xx);
              for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
                const std::uint32_t j = sorted_[s];
                // Who finds a pair: the lower index when both are of one kind, else the large
                // one. The kind is asked of the pairs within reach only (few of the candidates).
                if (small ? j <= i : j == i) continue;
                const double ddx = p.x[j] - xi, ddy = p.y[j] - yi, ddz = p.z[j] - zi;
                const double reach = ri + p.radius[j] + skin_;
                if (!(ddx * ddx + ddy * ddy + ddz * ddz < reach * reach)) continue;
                if (j > i) {
                  if ((!small || is_small(j)) && !excluded(i, j)) row.push_back(j);
                } else if (is_small(j) && !excluded(j, i)) {
                  cross.push_back({j, static_cast<std::uint32_t>(i)});
                }
              }
            }
        std::sort(row.begin(), row.end());
        out.insert(out.end(), row.begin(), row.end());
        offsets_[i + 1] = static_cast<std::uint32_t>(row.size());
      }
    });
    std::size_t crossing = 0;
    for (std::size_t k = 0; k < chunks; ++k) crossing += chunk_cross_[k].size();
    if (crossing == 0) {
      for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
      neighbors_.resize(offsets_[n]);
      core::for_each_chunk(chunks, threads, [&](std::size_t k) {
        std::copy(chunk_rows_[k].begin(), chunk_rows_[k].end(), neighbors_.begin() + offsets_[core::chunk_range(k, n).first]);
      });
      return;
    }
    // Rows with pairs found by a large partner: each row is its own part, then those pairs,
    // then sorted (the row's content fixes its order).
    own_.assign(offsets_.begin() + 1, offsets_.end());
    filled_ = own_;
    for (std::size_t k = 0; k < chunks; ++k)
      for (const auto& pair : chunk_cross_[k]) ++offsets_[pair[0] + 1];
    for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
    neighbors_.resize(offsets_[n]);
    core::for_each_chunk(chunks, threads, [&](std::size_t k) {
      const core::ChunkRange r = core::chunk_range(k, n);
      auto from = chunk_rows_[k].begin();
      for (std::size_t i = r.first; i < r.last; ++i) {
        std::copy(from, from + own_[i], neighbors_.begin() + offsets_[i]);
        from += own_[i];
      }
    });
    for (std::size_t k = 0; k < chunks; ++k)
      for (const auto& pair : chunk_cross_[k]) neighbors_[offsets_[pair[0]] + filled_[pair[0]]++] = pair[1];
    core::for_each_chunk(chunks, threads, [&](std::size_t k) {
      const core::ChunkRange r = core::chunk_range(k, n);
      for (std::size_t i = r.first; i < r.last; ++i)
        if (filled_[i] != own_[i])  // the row got crossing pairs
          std::sort(neighbors_.begin() + offsets_[i], neighbors_.begin() + offsets_[i + 1]);
    });
  }
  template <class Excluded>
  void build(const core::ParticleStore& p, Excluded&& excluded) {
    build(p, excluded, 1);
  }

  void build(const core::ParticleStore& p) {
    build(p, [](std::size_t, std::size_t) { return false; });
  }

  /// Forces a rebuild at the next check (particles changed in a way motion does not show).
  void invalidate() { built_size_ = std::numeric_limits<std::size_t>::max(); }

  std::size_t particle_count() const { return built_size_ == std::numeric_limits<std::size_t>::max() ? 0 : built_size_; }
  std::size_t pair_count() const { return neighbors_.size(); }
  std::size_t builds() const { return builds_; }
  /// The cell edge of the last build [m]: 2·R_max + skin, or smaller with large particles.
  double cell_edge() const { return cell_edge_; }
  const std::vector<std::uint32_t>& offsets() const { return offsets_; }
  const std::vector<std::uint32_t>& neighbors() const { return neighbors_; }

  /// Slot of pair (i, j), i < j, or kNoSlot.
  std::uint32_t find(std::uint32_t i, std::uint32_t j) const {
    if (i >= built_size_) return kNoSlot;
    const auto begin = neighbors_.begin() + offsets_[i], end = neighbors_.begin() + offsets_[i + 1];
    const auto it = std::lower_bound(begin, end, j);
    return it != end && *it == j ? static_cast<std::uint32_t>(it - neighbors_.begin()) : kNoSlot;
  }

  std::size_t bytes() const {
    std::size_t rows = 0;
    for (const auto& r : chunk_rows_) rows += r.capacity();
    for (const auto& c : chunk_cross_) rows += 2 * c.capacity();
    return (offsets_.capacity() + neighbors_.capacity() + cell_of_.capacity() + cell_start_.capacity() +
            sorted_.capacity() + own_.capacity() + filled_.capacity() + rows) * sizeof(std::uint32_t) +
           (x0_.capacity() + y0_.capacity() + z0_.capacity()) * sizeof(double);
  }

 private:
  /// The cell edge 2·r_c + skin of the least search work: a particle visits (2w + 1)³ cells
  /// (w = 1 when small, floor((r + R_max + skin)/h) + 1 when large) and tests the ρh³ particles
  /// of each, ρ the particles per unit volume, so the work is Σ (2w + 1)³·(2 + ρh³), a cell visit
  /// costing about two tests (measured on two SFRC specimens, 1,280 and 51,669 particles: the
  /// edge this picks builds within 2 % of the fastest of eight edges tried). r_c is tried at the
  /// radii's quantiles 50 … 100 %; at 100 % (every particle small) this is the plain grid of
  /// 2·R_max + skin.
  /// The choice depends on the radii, the skin and the density, so it is kept while they stay
  /// (the radii's sum and the density's octave as the key: any edge gives the same list, the
  /// choice is about speed only).
  double cell_for_search(const core::ParticleStore& p, double r_max, double radius_sum, double density) {
    const std::size_t n = p.size();
    if (!std::isfinite(radius_sum)) return std::numeric_limits<double>::quiet_NaN();  // build() says so
    const std::array<double, 5> key{static_cast<double>(n), radius_sum, r_max, skin_, std::round(std::log2(density))};
    if (key == cell_key_) return cell_choice_;
    std::vector<double> radii(p.radius.begin(), p.radius.begin() + n);
    std::sort(radii.begin(), radii.end());
    double best = 2.0 * r_max + skin_, best_cost = std::numeric_limits<double>::infinity();
    for (const double q : {1.0, 0.99, 0.97, 0.95, 0.9, 0.8, 0.7, 0.5}) {
      const double h = 2.0 * radii[static_cast<std::size_t>(q * static_cast<double>(n - 1))] + skin_;
      if (!(h > 0)) continue;
      double visits = 0.0;
      for (const double r : radii) {
        const double w = 2.0 * r + skin_ <= h ? 1.0 : std::floor((r + r_max + skin_) / h) + 1.0;
        visits += (2 * w + 1) * (2 * w + 1) * (2 * w + 1);
      }
      const double cost = visits * (2.0 + density * h * h * h);
      if (cost < 0.97 * best_cost) best = h, best_cost = cost;  // a smaller grid only for a clear gain
    }
    cell_key_ = key;
    cell_choice_ = best;
    return best;
  }

  double skin_ = 0.0;
  double cell_edge_ = 0.0;
  std::array<double, 5> cell_key_{};  ///< (n, Σr, R_max, skin, log₂ρ rounded) of cell_choice_
  double cell_choice_ = 0.0;
  std::size_t built_size_ = std::numeric_limits<std::size_t>::max();
  std::size_t builds_ = 0;
  std::vector<double> x0_, y0_, z0_;
  mutable std::vector<std::uint8_t> chunk_stale_;  ///< per chunk of the staleness scan (scratch)
  std::vector<std::uint32_t> offsets_, neighbors_;
  std::vector<std::uint32_t> cell_of_, cell_start_, sorted_;
  std::vector<std::vector<std::uint32_t>> chunk_rows_;  ///< per-chunk rows of the last build (scratch)
  /// Per chunk: pairs (small j, large i), j < i, found by the large one for row j (scratch).
  std::vector<std::vector<std::array<std::uint32_t, 2>>> chunk_cross_;
  std::vector<std::uint32_t> own_, filled_;  ///< a row's own length, and filled so far (scratch)
};

}  // namespace sfrcdem::neighbor
