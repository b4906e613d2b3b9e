#pragma once
// Uniform body force m_g·g on every free particle (fixed ones have their motion imposed).
// Its work is booked as E_body += m_g·g·v^{n+½}·dt, which is exact because the step's
// displacement is dt·v^{n+½} in both integrators (MODEL.md §5).
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::boundary {

class Gravity {
 public:
  static constexpr const char* name = "gravity";
  explicit Gravity(Vec3 acceleration = Vec3(0, 0, -9.81)) : g_(acceleration) {
    for (int k = 0; k < 3; ++k) require_finite("gravity.acceleration", g_[k]);
  }

  void apply(core::ParticleStore& p, double /*t*/, double dt) {
    double power = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.fixed[i]) continue;
      const double m = p.mass[i];
      p.fx[i] += m * g_.x();
      p.fy[i] += m * g_.y();
      p.fz[i] += m * g_.z();
      power += m * (g_.x() * p.vx[i] + g_.y() * p.vy[i] + g_.z() * p.vz[i]);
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
  template <class Writer>
  void save(Writer& w) const { w.value(g_), w.value(work_); }
  template <class Reader>
  void load(Reader& r) { r.value(g_), r.value(work_); }
  /// Gravity is a body force: the ledger books it as E_body, not E_boundary.
  static constexpr bool is_body_force = true;
  const Vec3& acceleration() const { return g_; }

 private:
  Vec3 g_;
  double work_ = 0.0;
};

}  // namespace sfrcdem::boundary
