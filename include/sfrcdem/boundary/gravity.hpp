#pragma once
// Uniform body force m_g·g on every free particle (fixed ones have their motion imposed).
// Its work is booked as E_body += m_g·g·v^{n+½}·dt, which is exact because the step's
// displacement is dt·v^{n+½} in both integrators (docs/model.md §5).
#include <cstddef>
#include <vector>

#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::boundary {

class Gravity {
 public:
  static constexpr const char* name = "gravity";
  explicit Gravity(Vec3 acceleration = Vec3(0, 0, -9.81)) : g_(acceleration) {
    for (int k = 0; k < 3; ++k) require_finite("gravity.acceleration", g_[k]);
  }

  /// Threads of the per-particle pass. It runs on the integrator's particle chunks, so each
  /// thread adds to the force columns it drifts and kicks itself (a serial pass drew the other
  /// thread's lines into its own cache every step, costly on cores without a shared cache).
  void set_threads(int threads) { threads_ = threads; }

  void apply(core::ParticleStore& p, double /*t*/, double dt) {
    // One column at a time, and only the non-zero components (gravity is usually along z);
    // the momentum per chunk, summed in chunk order: the same bits for any thread count.
    const double g[3] = {g_.x(), g_.y(), g_.z()};
    double* f[3] = {p.fx.data(), p.fy.data(), p.fz.data()};
    const double* v[3] = {p.vx.data(), p.vy.data(), p.vz.data()};
    const double* m = p.mass.data();
    const std::uint8_t* fixed = p.fixed.data();
    const std::size_t n = p.size(), chunks = core::chunk_count(n);
    chunk_momentum_.assign(3 * chunks, 0.0);
    core::for_each_chunk(chunks, threads_, [&](std::size_t c) {
      const core::ChunkRange r = core::chunk_range(c, n);
      for (int k = 0; k < 3; ++k) {
        if (g[k] == 0.0) continue;
        // Local copies: a store through f[k] could otherwise alias the captured pointers,
        // and the loop would not vectorise.
        double* const fk = f[k];
        const double* const vk = v[k];
        const double* const mass = m;
        const std::uint8_t* const fixed_flag = fixed;
        const double gk = g[k];
        double momentum = 0.0;
        for (std::size_t i = r.first; i < r.last; ++i) {
          const double mi = fixed_flag[i] ? 0.0 : mass[i];
          fk[i] += mi * gk;
          momentum += mi * vk[i];
        }
        chunk_momentum_[3 * c + k] = momentum;
      }
    });
    double power = 0.0;
    for (int k = 0; k < 3; ++k) {
      double momentum = 0.0;
      for (std::size_t c = 0; c < chunks; ++c) momentum += chunk_momentum_[3 * c + k];
      power += g[k] * momentum;
    }
    core::ClumpStore& c = p.clumps;
    for (std::size_t b = 0; b < c.size(); ++b) {
      if (c.fixed[b]) continue;
      c.direct_force[b] += c.real_mass[b] * g_;
      power += c.real_mass[b] * g_.dot(c.body[b].velocity);
    }
    work_ += power * dt;
  }
  /// Initial forces, before the first step (no work: nothing moves).
  void prime(core::ParticleStore& p, double /*dt*/) {
    const double saved = work_;
    apply(p, 0.0, 0.0);
    work_ = saved;
  }
  double work() const { return work_; }
  // No contacts: nothing to refresh at rebuilds, nothing for the time-step estimate.
  void on_neighbor_rebuild(const core::ParticleStore&, double) {}
  void add_stiffness(const core::ParticleStore&, std::vector<double>&, std::vector<double>&) const {}
  std::size_t bytes() const { return 0; }
  template <class Writer>
  void save(Writer& w) const { w.value(g_), w.value(work_); }
  template <class Reader>
  void load(Reader& r) { r.value(g_), r.value(work_); }
  /// Gravity is a body force: the ledger books it as E_body, not E_boundary.
  static constexpr bool is_body_force = true;
  static constexpr bool has_contacts = false;
  const Vec3& acceleration() const { return g_; }

 private:
  Vec3 g_;
  double work_ = 0.0;
  int threads_ = 1;
  std::vector<double> chunk_momentum_;  ///< per chunk and component (scratch)
};

}  // namespace sfrcdem::boundary
