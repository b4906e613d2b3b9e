#pragma once
// Cell list + Verlet skin. The list holds every pair (i < j) whose surfaces are closer than
// the skin, found by binning particles into cubic cells of edge ≥ 2·R_max + skin and
// searching the 27 surrounding cells. It is rebuilt only when some particle has moved more
// than half the skin since the last build, so between builds no pair can come into contact
// unseen: each of the two has moved less than skin/2. Build cost is O(N) for a bounded size
// ratio; the per-step cost is one squared-displacement test per particle.
//
// The list is stored as compressed rows (row i: neighbours j > i, ascending), so a pair's
// slot is found by a short scan of row i.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/neighbor_slot.hpp"
#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/core/particle_store.hpp"

namespace sfrcdem::neighbor {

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
  bool needs_rebuild(const core::ParticleStore& p) const {
    if (built_size_ != p.size()) return true;
    const double limit = 0.25 * skin_ * skin_;
    const std::size_t n = p.size();
    const double *x = p.x.data(), *y = p.y.data(), *z = p.z.data();
    const double *x0 = x0_.data(), *y0 = y0_.data(), *z0 = z0_.data();
    // Max over the column (vectorises); the plain sum carries any NaN through to the test.
    double worst = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
      const double d2 = dx * dx + dy * dy + dz * dz;
      worst = d2 > worst ? d2 : worst;
      sum += d2;
    }
    return !(worst <= limit) || sum != sum;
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
    double r_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double c[3] = {p.x[i], p.y[i], p.z[i]};
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(c[k])) p.check_finite();
        lo[k] = std::min(lo[k], c[k]);
        hi[k] = std::max(hi[k], c[k]);
      }
      r_max = std::max(r_max, p.radius[i]);
    }
    double cell = 2.0 * r_max + skin_;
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

    // Each particle's row (its neighbours j > i, sorted) depends on nothing but the positions,
    // so chunks of particles fill their rows in parallel and are joined in chunk order.
    const std::size_t chunks = core::chunk_count(n);
    if (chunk_rows_.size() < chunks) chunk_rows_.resize(chunks);
    core::for_each_chunk(chunks, threads, [&](std::size_t k) {
      std::vector<std::uint32_t>& out = chunk_rows_[k];
      out.clear();
      std::vector<std::uint32_t> row;
      const core::ChunkRange r = core::chunk_range(k, n);
      for (std::size_t i = r.first; i < r.last; ++i) {
        const std::uint32_t ci = cell_of_[i];
        const long cx = ci % dims[0], cy = (ci / dims[0]) % dims[1], cz = ci / (dims[0] * dims[1]);
        const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i];
        row.clear();
        for (long dz = -1; dz <= 1; ++dz) {
          const long zz = cz + dz;
          if (zz < 0 || zz >= dims[2]) continue;
          for (long dy = -1; dy <= 1; ++dy) {
            const long yy = cy + dy;
            if (yy < 0 || yy >= dims[1]) continue;
            for (long dx = -1; dx <= 1; ++dx) {
              const long xx = cx + dx;
              if (xx < 0 || xx >= dims[0]) continue;
              const std::size_t c = static_cast<std::size_t>((zz * dims[1] + yy) * dims[0] + xx);
              for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
                const std::uint32_t j = sorted_[s];
                if (j <= i) continue;
                const double ddx = p.x[j] - xi, ddy = p.y[j] - yi, ddz = p.z[j] - zi;
                const double reach = ri + p.radius[j] + skin_;
                if (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach && !excluded(i, j)) row.push_back(j);
              }
            }
          }
        }
        std::sort(row.begin(), row.end());
        out.insert(out.end(), row.begin(), row.end());
        offsets_[i + 1] = static_cast<std::uint32_t>(row.size());
      }
    });
    for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
    neighbors_.resize(offsets_[n]);
    core::for_each_chunk(chunks, threads, [&](std::size_t k) {
      std::copy(chunk_rows_[k].begin(), chunk_rows_[k].end(), neighbors_.begin() + offsets_[core::chunk_range(k, n).first]);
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
    return (offsets_.capacity() + neighbors_.capacity() + cell_of_.capacity() + cell_start_.capacity() +
            sorted_.capacity() + rows) * sizeof(std::uint32_t) +
           (x0_.capacity() + y0_.capacity() + z0_.capacity()) * sizeof(double);
  }

 private:
  double skin_ = 0.0;
  std::size_t built_size_ = std::numeric_limits<std::size_t>::max();
  std::size_t builds_ = 0;
  std::vector<double> x0_, y0_, z0_;
  std::vector<std::uint32_t> offsets_, neighbors_;
  std::vector<std::uint32_t> cell_of_, cell_start_, sorted_;
  std::vector<std::vector<std::uint32_t>> chunk_rows_;  ///< per-chunk rows of the last build (scratch)
};

}  // namespace sfrcdem::neighbor
