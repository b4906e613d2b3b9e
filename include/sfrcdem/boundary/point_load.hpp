#pragma once
// Applied forces (and moments) on chosen particles, constant or set between steps (a tip load
// on a cantilever, a pull on a fibre end). Work is booked as body work with the trapezoidal
// force of the step, ½(Fⁿ + Fⁿ⁺¹)·v^{n+½}·dt (docs/model.md §5; Δx = dt·v^{n+½} in both
// integrators), so a load that changes between steps keeps the ledger closed.
#include <cstdint>
#include <vector>

#include "sfrcdem/core/particle_store.hpp"

namespace sfrcdem::boundary {

class PointLoads {
 public:
  static constexpr bool is_body_force = true;
  static constexpr bool has_contacts = false;

  /// Adds (or replaces) the load on particle i.
  void set(std::uint32_t i, const Vec3& force, const Vec3& moment = Vec3::Zero()) {
    for (int k = 0; k < 3; ++k) {
      require_finite("point_load.force", force[k]);
      require_finite("point_load.moment", moment[k]);
    }
    for (Load& l : loads_)
      if (l.particle == i) {
        l.force = force, l.moment = moment;
        return;
      }
    // A new load starts from zero: its first step books half of it.
    loads_.push_back({i, force, moment, Vec3::Zero(), Vec3::Zero()});
  }
  void clear() { loads_.clear(); }
  void set_threads(int) {}  // a few particles: serial

  void apply(core::ParticleStore& p, double /*t*/, double dt) {
    for (const Load& l : loads_) {
      if (l.particle >= p.size()) throw InputError("point_load: no particle " + std::to_string(l.particle));
      p.add_force(l.particle, l.force);
      p.add_torque(l.particle, l.moment);
      const Vec3 f = 0.5 * (l.force + l.previous_force), m = 0.5 * (l.moment + l.previous_moment);
      work_ += (f.dot(p.velocity(l.particle)) + m.dot(p.angular_velocity(l.particle))) * dt;
    }
    for (Load& l : loads_) l.previous_force = l.force, l.previous_moment = l.moment;
  }
  void prime(core::ParticleStore& p, double /*dt*/) {
    const double saved = work_;
    for (Load& l : loads_) l.previous_force = l.force, l.previous_moment = l.moment;
    apply(p, 0.0, 0.0);
    work_ = saved;
  }
  double work() const { return work_; }
  // No contacts: nothing to refresh at rebuilds, nothing for the time-step estimate.
  void on_neighbor_rebuild(const core::ParticleStore&, double) {}
  void add_stiffness(const core::ParticleStore&, std::vector<double>&, std::vector<double>&) const {}
  template <class Writer>
  void save(Writer& w) const { w.vector(loads_), w.value(work_); }
  template <class Reader>
  void load(Reader& r) { r.vector(loads_), r.value(work_); }
  std::size_t bytes() const { return loads_.capacity() * sizeof(Load); }

 private:
  struct Load {
    std::uint32_t particle;
    Vec3 force, moment;
    Vec3 previous_force, previous_moment;  ///< as applied on the last step
  };
  std::vector<Load> loads_;
  double work_ = 0.0;
};

}  // namespace sfrcdem::boundary
