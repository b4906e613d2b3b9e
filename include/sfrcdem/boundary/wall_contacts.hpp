#pragma once
// The contacts of a rigid wall with balls through a contact law: the part boundary::Wall and
// shpb::BarInterface (the SHPB platen) share. The wall owns its shape, parameters, motion
// and reports; this keeps its candidate balls, their law states and the one loop that loads
// them, reading and writing the particle store's columns directly.
//
// Candidates are the balls within skin (plus a positive reference gap) of the wall, refreshed
// when the simulation rebuilds its neighbour list, when the store's size changed, or when the
// wall has moved more than half the skin since; each candidate keeps its law state, so shear
// history persists while the ball stays near.
//
// A `Shape` is anything with `contact(centre, radius) → WallPoint` (wall_shapes.hpp).
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "sfrcdem/boundary/wall_shapes.hpp"
#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/core/particle_store.hpp"

namespace sfrcdem::boundary {

template <ContactLaw Law>
struct WallContacts {
  using Params = typename Law::Params;
  using State = typename Law::State;

  // Plain fields (like the store's columns): each wall checkpoints them in its own order.
  double skin = 0.0;               ///< skin of the last build [m]
  double moved_since_build = 0.0;  ///< path of the wall since the last build [m]
  double stiffness_sum = 0.0;      ///< Σ translational stiffness of the active contacts at the last load [N/m]
  std::size_t built_for = static_cast<std::size_t>(-1);  ///< store size at the last build
  std::vector<std::uint32_t> candidates;  ///< ball indices, sorted
  std::vector<State> states;              ///< law state per candidate
  std::vector<std::uint8_t> active;       ///< 1 where the candidate is in contact

  std::size_t count() const { return static_cast<std::size_t>(std::count(active.begin(), active.end(), 1)); }

  /// After a checkpoint is read: one state and flag per candidate, flags 0 or 1, candidates
  /// strictly increasing and particles of a store of `particles` (else r.fail naming `who`).
  template <class Reader>
  void check_loaded(std::size_t particles, Reader& r, const std::string& who) const {
    if (states.size() != candidates.size() || active.size() != candidates.size())
      r.fail(who + ": contact arrays of different lengths");
    for (std::size_t k = 0; k < candidates.size(); ++k)
      if (active[k] > 1 || candidates[k] >= particles || (k > 0 && candidates[k] <= candidates[k - 1]))
        r.fail(who + ": contact candidate " + std::to_string(k) + " is not a particle of the simulation");
  }

  double strain_energy(const Params& params) const {
    double e = 0.0;
    for (std::size_t k = 0; k < states.size(); ++k)
      if (active[k]) e += Law::strain_energy(params, states[k]);
    return e;
  }

  /// Adds the active contacts' stiffness to the per-particle sums of the time-step estimate.
  void add_stiffness(const Params& params, const core::ParticleStore& p, std::vector<double>& k_translation,
                     std::vector<double>& k_rotation) const {
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      if (!active[k]) continue;
      const std::uint32_t i = candidates[k];
      const contact::ContactStiffness s = Law::stiffness(params, states[k]);
      k_translation[i] += s.translational;
      k_rotation[i] += s.rotational + s.shear * p.radius[i] * p.radius[i];
    }
  }

  std::size_t bytes() const {
    return candidates.capacity() * sizeof(std::uint32_t) + states.capacity() * sizeof(State) + active.capacity();
  }

  /// After the wall moved `distance` [m]: refreshes the candidates if the store changed size or
  /// the wall has moved more than half the skin since the last build.
  template <class Shape>
  void follow(const Shape& shape, const Params& params, const core::ParticleStore& p, double distance) {
    moved_since_build += distance;
    if (built_for != p.size() || moved_since_build > 0.5 * skin) rebuild(shape, params, p, skin);
  }

  template <class Shape>
  void rebuild(const Shape& shape, const Params& params, const core::ParticleStore& p, double list_skin) {
    skin = list_skin;
    moved_since_build = 0.0;
    built_for = p.size();
    double reach = list_skin;
    reach += std::max(0.0, Law::reference_gap(params));
    std::vector<std::uint32_t> next;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (shape.contact(p.position(i), p.radius[i]).gap < reach) next.push_back(static_cast<std::uint32_t>(i));
    // Carry the history of live contacts over (both lists are sorted by particle index).
    std::vector<State> next_states(next.size());
    std::vector<std::uint8_t> next_active(next.size(), 0);
    std::size_t old = 0;
    for (std::size_t k = 0; k < next.size(); ++k) {
      while (old < candidates.size() && candidates[old] < next[k]) ++old;
      if (old < candidates.size() && candidates[old] == next[k] && active[old]) {
        next_states[k] = states[old];
        next_active[k] = 1;
      }
    }
    candidates.swap(next);
    states.swap(next_states);
    active.swap(next_active);
  }

  /// Loads every candidate against the wall moving at `wall_velocity` [m/s], with kinematic
  /// increments over `h` [s] (0 while priming) and the law stepped by `dt` [s]. Adds the
  /// reaction to the balls and returns the force of the particles on the wall [N]; sets
  /// stiffness_sum. The candidates run in the store's particle chunks (core/parallel.hpp) on
  /// up to `threads` threads: a chunk's balls are loaded by the thread that integrates them,
  /// so their cache lines stay on its core (on two cores without a shared cache a serial pass
  /// over W1's 13,000 wall candidates cost more than the threaded integrator gained). Force,
  /// stiffness and tally are summed per chunk, then in chunk order: the same bits for any
  /// thread count.
  template <class Shape>
  Vec3 load(const Shape& shape, const Params& params, core::ParticleStore& p, const Vec3& wall_velocity, double h,
            double dt, contact::EnergyTally& tally, int threads = 1) {
    Vec3 total = Vec3::Zero();
    stiffness_sum = 0.0;
    if (candidates.empty()) return total;
    auto load_range = [&](std::size_t first, std::size_t last, ChunkSum& sum) {
      for (std::size_t k = first; k < last; ++k) {
        const std::uint32_t i = candidates[k];
        const WallPoint w = shape.contact(p.position(i), p.radius[i]);
        // Most candidates are near the wall but not on it: reject them before building geometry.
        if (!active[k] && w.gap > Law::reference_gap(params)) continue;
        load_one(params, p, wall_velocity, h, dt, k, w, sum);
      }
    };
    auto add = [&](const ChunkSum& sum) { total += sum.force, stiffness_sum += sum.stiffness, tally += sum.tally; };
    // Below a few hundred candidates a thread team costs more than the loop. Serially, each
    // chunk's sum is added as the loop leaves the chunk: the threaded path's order.
    if (core::threads_used(threads) == 1 || candidates.size() < 512) {
      for (std::size_t first = 0; first < candidates.size();) {
        const std::size_t chunk = candidates[first] / core::kChunkSize;
        std::size_t last = first;
        while (last < candidates.size() && candidates[last] / core::kChunkSize == chunk) ++last;
        ChunkSum sum;
        load_range(first, last, sum);
        add(sum);
        first = last;
      }
      return total;
    }
    // The chunks from the first candidate's to the last's (candidates are sorted).
    const std::size_t c_lo = candidates.front() / core::kChunkSize, c_hi = candidates.back() / core::kChunkSize + 1;
    chunk_sums_.assign(c_hi - c_lo, ChunkSum{});
    // Over all of the store's chunks, so a chunk goes to the thread the integrator gives it.
    core::for_each_chunk(core::chunk_count(p.size()), threads, [&](std::size_t chunk) {
      if (chunk < c_lo || chunk >= c_hi) return;
      const std::size_t lo = chunk * core::kChunkSize;
      const auto first = std::lower_bound(candidates.begin(), candidates.end(), lo);
      const auto last = std::lower_bound(first, candidates.end(), lo + core::kChunkSize);
      ChunkSum& sum = chunk_sums_[chunk - c_lo];
      sum.used = first != last;
      load_range(static_cast<std::size_t>(first - candidates.begin()), static_cast<std::size_t>(last - candidates.begin()), sum);
    });
    for (const ChunkSum& sum : chunk_sums_)
      if (sum.used) add(sum);
    return total;
  }

 private:
  struct ChunkSum {
    Vec3 force = Vec3::Zero();
    double stiffness = 0.0;
    contact::EnergyTally tally;
    bool used = false;  ///< the chunk holds candidates (only those chunks are added)
  };
  std::vector<ChunkSum> chunk_sums_;  ///< per particle chunk (scratch)

  static bool touching(const Params& params, const contact::ContactGeometry& g) {
    return g.gap - Law::reference_gap(params) <= 0.0;
  }

  /// Candidate k, at `w` from the wall, loaded (or its contact started or ended).
  void load_one(const Params& params, core::ParticleStore& p, const Vec3& wall_velocity, double h, double dt,
                std::size_t k, const WallPoint& w, ChunkSum& sum) {
    const std::uint32_t i = candidates[k];
    const Vec3 c = p.position(i);
    const double r = p.radius[i];
    contact::ContactGeometry g;
    g.normal = w.normal;
    g.gap = w.gap;
    g.point = c + (r + 0.5 * w.gap) * w.normal;
    const Vec3 omega = p.angular_velocity(i);
    const Vec3 v_ball = p.velocity(i) + omega.cross(g.point - c);
    g.displacement_increment = (wall_velocity - v_ball) * h;
    g.rotation_increment = -omega * h;
    g.twist_angle = 0.5 * h * omega.dot(w.normal);
    g.radius1 = r;
    g.radius2 = contact::kWallRadius;
    g.effective_mass = p.inertial_mass(i);
    if (!active[k]) {
      // A new contact starts when the notional surfaces touch (same test as ball–ball).
      if (!touching(params, g)) return;
      Law::initialize(params, g, states[k]);
      active[k] = 1;
    } else if (!Law::keeps_contact(params, g, states[k])) {
      Law::release(params, g, states[k], sum.tally);
      active[k] = 0;
      return;
    }
    const contact::ContactForce f = Law::force(params, g, states[k], dt, sum.tally);
    // f acts on the wall (piece 2); the ball (piece 1) receives the opposite.
    p.add_force(i, -f.force);
    p.add_torque(i, -f.moment - (g.point - c).cross(f.force));
    sum.force += f.force;
    sum.stiffness += Law::stiffness(params, states[k]).translational;
  }
};

}  // namespace sfrcdem::boundary
