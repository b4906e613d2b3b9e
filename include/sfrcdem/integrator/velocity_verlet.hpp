#pragma once
// Velocity Verlet (docs/model.md §4.2): v ← v + ½dt·F/m_i; x ← x + dt·v; (forces); v ← v + ½dt·F/m_i.
// Velocities are synchronised with positions after each step, so the kinetic energy is that
// of time t_n, and with trapezoidal work terms the energy ledger closes up to the bounded
// term dt²/(8m)·(|F^{n+1}|² − |F^n|²) (docs/energy.md). No damping: this is the scheme for
// dynamics and for energy checks. Balls rotate with the isotropic inertia, ω ← ω + ½dt·M/I.
// The first half-kick of a run uses the force left in the store (zero for a fresh store).
#include <algorithm>
#include <vector>

#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/detail/simd.hpp"
#include "sfrcdem/integrator/clump_motion.hpp"

namespace sfrcdem::integrator {

class VelocityVerlet {
 public:
  static constexpr bool synchronized_velocities = true;
  static constexpr const char* name = "velocity_verlet";

  /// Threads of the particle passes (chunked, core/parallel.hpp: same bits for any count).
  void set_threads(int threads) { threads_ = threads; }
  void pre_force(core::ParticleStore& p, double dt) {
    book_constraint_work(p, dt);
    max_speed_squared_ = kick_drift_clear(p, 0.5 * dt, dt);
    if (p.clumps.size()) clump_motion::verlet_first_half(p, dt);
  }
  /// pre_force leaves the force columns zeroed for the coming force evaluation (one pass over
  /// memory instead of two).
  static constexpr bool clears_forces = true;
  /// max |v^{n+½}|² over the particles drifted in the last pre_force [m²/s²].
  double max_speed_squared() const { return max_speed_squared_; }
  void post_force(core::ParticleStore& p, double dt) {
    kick(p, 0.5 * dt);
    if (p.clumps.size()) clump_motion::verlet_second_half(p, dt);
    book_constraint_work(p, dt);
  }
  /// With the initial forces in the store: the clumps' resultants for the first half-kick.
  void start(core::ParticleStore& p, double /*dt*/) {
    if (p.clumps.size()) clump_motion::gather_loads(p);
  }
  double dissipated_energy() const { return 0.0; }
  template <class Writer>
  void save(Writer& w) const { w.value(constraint_work_); }
  template <class Reader>
  void load(Reader& r) { r.value(constraint_work_); }
  /// Work done on the free particles by the imposed motion of fixed ones [J].
  double constraint_work() const { return constraint_work_; }

 private:
  void kick(core::ParticleStore& p, double h) const {
    using detail::Batch;
    const Batch hb(h);
    const std::size_t n = p.padded_size();
    core::for_each_chunk(core::chunk_count(n), threads_, [&](std::size_t k) {
    const core::ChunkRange r = core::chunk_range(k, n);
    for (std::size_t i = r.first; i < r.last; i += detail::kBatchSize) {
      const Batch im = detail::load(&p.inv_mass[i]), ii = detail::load(&p.inv_inertia[i]);
      detail::store(&p.vx[i], detail::load(&p.vx[i]) + hb * detail::load(&p.fx[i]) * im);
      detail::store(&p.vy[i], detail::load(&p.vy[i]) + hb * detail::load(&p.fy[i]) * im);
      detail::store(&p.vz[i], detail::load(&p.vz[i]) + hb * detail::load(&p.fz[i]) * im);
      detail::store(&p.wx[i], detail::load(&p.wx[i]) + hb * detail::load(&p.tx[i]) * ii);
      detail::store(&p.wy[i], detail::load(&p.wy[i]) + hb * detail::load(&p.ty[i]) * ii);
      detail::store(&p.wz[i], detail::load(&p.wz[i]) + hb * detail::load(&p.tz[i]) * ii);
    }
    });
  }
  /// v += h·F/m, ω += h·M/I, x += dt·v, F = M = 0, in one pass; returns max |v|².
  double kick_drift_clear(core::ParticleStore& p, double h, double dt) {
    using detail::Batch;
    const Batch hb(h), d(dt), zero(0.0);
    const std::size_t n = p.padded_size(), chunks = core::chunk_count(n);
    chunk_fastest_.resize(chunks), chunk_probe_.resize(chunks);
    core::for_each_chunk(chunks, threads_, [&](std::size_t k) {
    Batch fastest(0.0), probe(0.0);
    const core::ChunkRange r = core::chunk_range(k, n);
    for (std::size_t i = r.first; i < r.last; i += detail::kBatchSize) {
      const Batch im = detail::load(&p.inv_mass[i]), ii = detail::load(&p.inv_inertia[i]);
      const Batch vx = detail::load(&p.vx[i]) + hb * detail::load(&p.fx[i]) * im;
      const Batch vy = detail::load(&p.vy[i]) + hb * detail::load(&p.fy[i]) * im;
      const Batch vz = detail::load(&p.vz[i]) + hb * detail::load(&p.fz[i]) * im;
      detail::store(&p.vx[i], vx), detail::store(&p.vy[i], vy), detail::store(&p.vz[i], vz);
      detail::store(&p.wx[i], detail::load(&p.wx[i]) + hb * detail::load(&p.tx[i]) * ii);
      detail::store(&p.wy[i], detail::load(&p.wy[i]) + hb * detail::load(&p.ty[i]) * ii);
      detail::store(&p.wz[i], detail::load(&p.wz[i]) + hb * detail::load(&p.tz[i]) * ii);
      const Batch x = detail::load(&p.x[i]) + d * vx, y = detail::load(&p.y[i]) + d * vy;
      const Batch z = detail::load(&p.z[i]) + d * vz;
      detail::store(&p.x[i], x), detail::store(&p.y[i], y), detail::store(&p.z[i], z);
      for (double* f : {&p.fx[i], &p.fy[i], &p.fz[i], &p.tx[i], &p.ty[i], &p.tz[i]}) detail::store(f, zero);
      fastest = detail::max(fastest, vx * vx + vy * vy + vz * vz);
      probe += x + y + z;  // carries any NaN position to the result
    }
    chunk_fastest_[k] = detail::reduce_max(fastest), chunk_probe_[k] = detail::reduce_add(probe);
    });
    return detail::with_nan_of_chunks(chunk_fastest_, chunk_probe_);
  }

  static void drift(core::ParticleStore& p, double dt) {
    using detail::Batch;
    const Batch d(dt);
    for (std::size_t i = 0; i < p.padded_size(); i += detail::kBatchSize) {
      detail::store(&p.x[i], detail::load(&p.x[i]) + d * detail::load(&p.vx[i]));
      detail::store(&p.y[i], detail::load(&p.y[i]) + d * detail::load(&p.vy[i]));
      detail::store(&p.z[i], detail::load(&p.z[i]) + d * detail::load(&p.vz[i]));
    }
  }
  /// Half of −F·Δx for each fixed particle, with F the force on it at either end of the step.
  void book_constraint_work(const core::ParticleStore& p, double dt) {
    if (p.clumps.size()) constraint_work_ += 0.5 * dt * clump_motion::fixed_clump_power(p);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.fixed[i] != core::kFixed) continue;
      constraint_work_ -= 0.5 * dt * (p.fx[i] * p.vx[i] + p.fy[i] * p.vy[i] + p.fz[i] * p.vz[i] +
                                      p.tx[i] * p.wx[i] + p.ty[i] * p.wy[i] + p.tz[i] * p.wz[i]);
    }
  }

  double constraint_work_ = 0.0;
  double max_speed_squared_ = 0.0;
  int threads_ = 1;
  std::vector<double> chunk_fastest_, chunk_probe_;  ///< per-chunk partials (scratch)
};

}  // namespace sfrcdem::integrator
