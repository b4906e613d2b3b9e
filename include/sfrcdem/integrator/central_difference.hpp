#pragma once
// PFC's centred-difference scheme with local non-viscous damping (docs/model.md §4.2, §4.4).
// Velocities live at half steps: v^{n+½} = v^{n−½} + dt·(F + F_d)/m_i, x^{n+1} = x^n + dt·v^{n+½},
// with the damping force per degree of freedom F_d = −α·|F|·sign(v̂), v̂ = v^{n−½} + ½dt·F/m_i
// (YADE's estimate of v^n). The same for moments and angular velocities. Damping energy
// E_damp += −F_d·v^{n+½}·dt (≥ 0). With α = 0 the trajectory is that of velocity Verlet; the
// velocities held between steps are the half-step ones.
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/detail/simd.hpp"
#include "sfrcdem/integrator/clump_motion.hpp"

namespace sfrcdem::integrator {

class CentralDifference {
 public:
  static constexpr bool synchronized_velocities = false;
  static constexpr const char* name = "central_difference";

  explicit CentralDifference(double local_damping = 0.0) : alpha_(local_damping) {
    require(local_damping >= 0 && local_damping < 1, "integrator.local_damping", "in [0, 1)", local_damping);
  }
  double local_damping() const { return alpha_; }

  /// Called once with the initial forces: the first drift needs v^{½} = v⁰ + ½dt·F⁰/m_i, so
  /// that the scheme is centred from the first step.
  void start(core::ParticleStore& p, double dt) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vx[i] += 0.5 * dt * p.fx[i] * p.inv_mass[i];
      p.vy[i] += 0.5 * dt * p.fy[i] * p.inv_mass[i];
      p.vz[i] += 0.5 * dt * p.fz[i] * p.inv_mass[i];
      p.wx[i] += 0.5 * dt * p.tx[i] * p.inv_inertia[i];
      p.wy[i] += 0.5 * dt * p.ty[i] * p.inv_inertia[i];
      p.wz[i] += 0.5 * dt * p.tz[i] * p.inv_inertia[i];
    }
    if (p.clumps.size()) clump_motion::leapfrog_start(p, dt);
  }

  /// Threads of the particle passes (chunked, core/parallel.hpp: same bits for any count).
  void set_threads(int threads) { threads_ = threads; }

  /// Drift and zero the force columns (used up by the last post_force) in one pass.
  void pre_force(core::ParticleStore& p, double dt) {
    using detail::Batch;
    const Batch d(dt), zero(0.0);
    const std::size_t n = p.padded_size(), chunks = core::chunk_count(n);
    chunk_fastest_.resize(chunks), chunk_probe_.resize(chunks);
    core::for_each_chunk(chunks, threads_, [&](std::size_t k) {
    Batch fastest(0.0), probe(0.0);
    const core::ChunkRange r = core::chunk_range(k, n);
    for (std::size_t i = r.first; i < r.last; i += detail::kBatchSize) {
      const Batch vx = detail::load(&p.vx[i]), vy = detail::load(&p.vy[i]), vz = detail::load(&p.vz[i]);
      const Batch x = detail::load(&p.x[i]) + d * vx, y = detail::load(&p.y[i]) + d * vy;
      const Batch z = detail::load(&p.z[i]) + d * vz;
      detail::store(&p.x[i], x), detail::store(&p.y[i], y), detail::store(&p.z[i], z);
      for (double* f : {&p.fx[i], &p.fy[i], &p.fz[i], &p.tx[i], &p.ty[i], &p.tz[i]}) detail::store(f, zero);
      fastest = detail::max(fastest, vx * vx + vy * vy + vz * vz);
      probe += x + y + z;  // carries any NaN position to the result
    }
    chunk_fastest_[k] = detail::reduce_max(fastest), chunk_probe_[k] = detail::reduce_add(probe);
    });
    max_speed_squared_ = detail::with_nan_of_chunks(chunk_fastest_, chunk_probe_);
    if (p.clumps.size()) clump_motion::drift(p, dt);
  }
  static constexpr bool clears_forces = true;
  double max_speed_squared() const { return max_speed_squared_; }

  void post_force(core::ParticleStore& p, double dt) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.fixed[i] != core::kFixed) continue;
      constraint_work_ -= dt * (p.fx[i] * p.vx[i] + p.fy[i] * p.vy[i] + p.fz[i] * p.vz[i] +
                                p.tx[i] * p.wx[i] + p.ty[i] * p.wy[i] + p.tz[i] * p.wz[i]);
    }
    using detail::Batch;
    const Batch d(dt), half(0.5 * dt), alpha(alpha_);
    const std::size_t n = p.padded_size(), chunks = core::chunk_count(n);
    chunk_dissipated_.resize(chunks);
    core::for_each_chunk(chunks, threads_, [&](std::size_t k) {
    Batch dissipated(0.0), own(0.0);
    alignas(64) double own_lanes[detail::kBatchSize];
    auto update = [&](double* v, const double* f, const Batch& inv) {
      const Batch force = detail::load(f);
      const Batch v_old = detail::load(v);
      const Batch damping = -alpha * detail::abs(force) * detail::sign(v_old + half * force * inv);
      const Batch v_new = v_old + d * (force + damping) * inv;
      detail::store(v, v_new);
      dissipated -= damping * v_new * d * own;
    };
    const core::ChunkRange r = core::chunk_range(k, n);
    for (std::size_t i = r.first; i < r.last; i += detail::kBatchSize) {
      // Only free balls book their damping here: a fixed ball's velocity is imposed, and a
      // pebble keeps its clump's inverse mass (for the contact laws) but its kick is overwritten
      // by the clump, whose own damping damped_kick books. Counting pebbles too booked the
      // damping of every pebble force, not of the clump's net force (found by the specimen
      // history test: with aggregates and local damping the ledger's residual was −1.3 × input).
      for (std::size_t k = 0; k < detail::kBatchSize; ++k) own_lanes[k] = p.fixed[i + k] == core::kFree ? 1.0 : 0.0;
      own = detail::load(own_lanes);
      const Batch im = detail::load(&p.inv_mass[i]), ii = detail::load(&p.inv_inertia[i]);
      update(&p.vx[i], &p.fx[i], im);
      update(&p.vy[i], &p.fy[i], im);
      update(&p.vz[i], &p.fz[i], im);
      update(&p.wx[i], &p.tx[i], ii);
      update(&p.wy[i], &p.ty[i], ii);
      update(&p.wz[i], &p.tz[i], ii);
    }
    chunk_dissipated_[k] = detail::reduce_add(dissipated);
    });
    for (const double e : chunk_dissipated_) damping_energy_ += e;  // chunk order: same sum for any thread count
    if (p.clumps.size()) {
      damping_energy_ += clump_motion::damped_kick(p, dt, alpha_);
      constraint_work_ += dt * clump_motion::fixed_clump_power(p);
    }
  }

  template <class Writer>
  void save(Writer& w) const { w.value(alpha_), w.value(damping_energy_), w.value(constraint_work_); }
  template <class Reader>
  void load(Reader& r) { r.value(alpha_), r.value(damping_energy_), r.value(constraint_work_); }

  /// Energy removed by local damping so far [J].
  double dissipated_energy() const { return damping_energy_; }
  double constraint_work() const { return constraint_work_; }

 private:
  double alpha_ = 0.0;
  double damping_energy_ = 0.0;
  double constraint_work_ = 0.0;
  double max_speed_squared_ = 0.0;
  int threads_ = 1;
  std::vector<double> chunk_fastest_, chunk_probe_, chunk_dissipated_;  ///< per-chunk partials (scratch)
};

}  // namespace sfrcdem::integrator
