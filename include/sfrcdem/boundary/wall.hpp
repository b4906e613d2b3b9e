#pragma once
// A rigid wall of a given shape (wall_shapes.hpp) that touches balls through a contact law.
// Motion: a prescribed translation velocity, or a servo that moves the wall along its normal
// to hold a target compressive stress (PFC servo: v = G·(σ_target − σ), G from the contact
// stiffness, |v| capped). It reports the force the particles exert on it, its displacement and
// the work it has done on the particles, W += −½(F^n + F^{n+1})·Δx_wall (trapezoidal, like the
// integrators' own work identity, docs/energy.md).
//
// Contacts: candidates are the balls within skin of the wall, refreshed when the simulation
// rebuilds its neighbour list or the wall has moved more than half the skin since; each
// candidate keeps its law state, so shear history persists while the ball stays near.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/boundary/wall_shapes.hpp"

namespace sfrcdem::boundary {

/// Servo control of a wall along its normal to a target compressive stress.
struct Servo {
  double target_stress = 0.0;  ///< σ_target [Pa], compression positive
  double area = 0.0;           ///< area over which the wall force is averaged [m²]
  double gain_factor = 0.5;    ///< α in G = α·A/(Σk_n·dt) [-] (PFC's relaxation factor)
  double max_speed = 1.0;      ///< |v| cap [m/s]
};

template <class Shape, ContactLaw Law>
class Wall {
 public:
  using Params = typename Law::Params;
  static constexpr bool is_body_force = false;

  Wall(Shape shape, Params params, std::string name = "wall") : shape_(shape), params_(params), name_(std::move(name)) {
    shape_.validate(name_ + ".");
    shape_.normalize();
    params_.validate(name_ + "." + std::string(Law::name) + ".");
  }

  const std::string& name() const { return name_; }
  const Shape& shape() const { return shape_; }
  void set_velocity(const Vec3& v) {
    for (int k = 0; k < 3; ++k) require_finite(name_ + ".velocity", v[k]);
    velocity_ = v;
    servo_enabled_ = false;
  }
  void set_servo(const Servo& s) {
    require_finite(name_ + ".servo.target_stress", s.target_stress);
    require_positive(name_ + ".servo.area", s.area);
    require_positive(name_ + ".servo.gain_factor", s.gain_factor);
    require_positive(name_ + ".servo.max_speed", s.max_speed);
    servo_ = s;
    servo_enabled_ = true;
  }
  const Vec3& velocity() const { return velocity_; }

  /// Force of the particles on the wall at the last step [N].
  const Vec3& force() const { return force_; }
  /// Compressive stress on the wall over `area` [Pa] (force along the wall's inward normal).
  double normal_stress(double area) const { return -force_.dot(inward_normal()) / area; }
  const Vec3& displacement() const { return displacement_; }
  double work() const { return work_; }
  const contact::EnergyTally& tally() const { return tally_; }
  std::size_t contact_count() const {
    return static_cast<std::size_t>(std::count(active_.begin(), active_.end(), 1));
  }
  double strain_energy() const {
    double e = 0.0;
    for (std::size_t k = 0; k < states_.size(); ++k)
      if (active_[k]) e += Law::strain_energy(params_, states_[k]);
    return e;
  }

  /// Called by the simulation after it rebuilt its neighbour list.
  void on_neighbor_rebuild(const core::ParticleStore& p, double skin) { rebuild_candidates(p, skin); }

  /// Initial contact forces before the first step: contacts found and loaded with zero
  /// increments; their onset bookings are not energy flows.
  void prime(core::ParticleStore& p, double dt) {
    const contact::EnergyTally kept = tally_;
    const Vec3 v = velocity_;
    const bool servo = servo_enabled_;
    velocity_.setZero();
    servo_enabled_ = false;
    increment_scale_ = 0.0;
    apply(p, 0.0, dt);
    increment_scale_ = 1.0;
    velocity_ = v;
    servo_enabled_ = servo;
    tally_ = kept;
  }

  void apply(core::ParticleStore& p, double /*t*/, double dt) {
    if (servo_enabled_) update_servo_velocity(dt);
    const Vec3 step = velocity_ * dt;
    shape_.translate(step);
    displacement_ += step;
    moved_since_build_ += step.norm();
    if (built_for_ != p.size() || moved_since_build_ > 0.5 * skin_) rebuild_candidates(p, skin_);

    Vec3 total = Vec3::Zero();
    stiffness_sum_ = 0.0;
    for (std::size_t k = 0; k < candidates_.size(); ++k) {
      const std::uint32_t i = candidates_[k];
      const Vec3 c = p.position(i);
      const double r = p.radius[i];
      const WallPoint w = shape_.contact(c, r);
      // Most candidates are near the wall but not on it: reject them before building geometry.
      if (!active_[k] && w.gap > reference_gap()) continue;
      contact::ContactGeometry g;
      g.normal = w.normal;
      g.gap = w.gap;
      g.point = c + (r + 0.5 * w.gap) * w.normal;
      const Vec3 omega = p.angular_velocity(i);
      const Vec3 v_ball = p.velocity(i) + omega.cross(g.point - c);
      const double h = increment_scale_ * dt;
      g.displacement_increment = (velocity_ - v_ball) * h;
      g.rotation_increment = -omega * h;
      g.twist_angle = 0.5 * h * omega.dot(w.normal);
      g.radius1 = r;
      g.radius2 = contact::kWallRadius;
      g.effective_mass = p.inertial_mass(i);
      if (!active_[k]) {
        // A new contact starts when the notional surfaces touch (same test as ball–ball).
        if (!touching(g)) continue;
        Law::initialize(params_, g, states_[k]);
        active_[k] = 1;
      } else if (!Law::keeps_contact(params_, g, states_[k])) {
        if constexpr (requires { Law::release(params_, g, states_[k], tally_); })
          Law::release(params_, g, states_[k], tally_);
        active_[k] = 0;
        continue;
      }
      const contact::ContactForce f = Law::force(params_, g, states_[k], dt, tally_);
      // f acts on the wall (piece 2); the ball (piece 1) receives the opposite.
      p.add_force(i, -f.force);
      p.add_torque(i, -f.moment - (g.point - c).cross(f.force));
      total += f.force;
      stiffness_sum_ += Law::stiffness(params_, states_[k]).translational;
    }
    work_ -= 0.5 * (force_ + total).dot(step);
    force_ = total;
  }

  /// Adds this wall's contact stiffness to the per-particle sums of the time-step estimate.
  void add_stiffness(const core::ParticleStore& p, std::vector<double>& k_translation,
                     std::vector<double>& k_rotation) const {
    for (std::size_t k = 0; k < candidates_.size(); ++k) {
      if (!active_[k]) continue;
      const std::uint32_t i = candidates_[k];
      const contact::ContactStiffness s = Law::stiffness(params_, states_[k]);
      k_translation[i] += s.translational;
      k_rotation[i] += s.rotational + s.shear * p.radius[i] * p.radius[i];
    }
  }

  template <class Writer>
  void save(Writer& w) const {
    w.string("wall:" + name_);
    w.value(shape_), w.value(velocity_), w.value(servo_), w.value(servo_enabled_), w.value(force_);
    w.value(displacement_), w.value(work_), w.value(skin_), w.value(moved_since_build_), w.value(stiffness_sum_);
    w.value(static_cast<std::uint64_t>(built_for_)), w.value(tally_);
    w.vector(candidates_), w.vector(states_), w.vector(active_);
  }
  template <class Reader>
  void load(Reader& r) {
    r.expect("wall:" + name_);
    r.value(shape_), r.value(velocity_), r.value(servo_), r.value(servo_enabled_), r.value(force_);
    r.value(displacement_), r.value(work_), r.value(skin_), r.value(moved_since_build_), r.value(stiffness_sum_);
    std::uint64_t built = 0;
    r.value(built);
    built_for_ = static_cast<std::size_t>(built);
    r.value(tally_);
    r.vector(candidates_), r.vector(states_), r.vector(active_);
  }

  std::size_t bytes() const {
    return candidates_.capacity() * sizeof(std::uint32_t) + states_.capacity() * sizeof(typename Law::State) +
           active_.capacity();
  }

 private:
  double reference_gap() const {
    if constexpr (requires { params_.reference_gap; }) return params_.reference_gap;
    else return 0.0;
  }
  bool touching(const contact::ContactGeometry& g) const {
    if constexpr (requires { params_.reference_gap; }) return g.gap - params_.reference_gap <= 0.0;
    else return g.gap <= 0.0;
  }
  Vec3 inward_normal() const {
    if constexpr (requires { shape_.normal; }) return shape_.normal;
    else return Vec3::Zero();
  }

  void update_servo_velocity(double dt) {
    const Vec3 n = inward_normal();
    const double stress = -force_.dot(n) / servo_.area;
    // Stiffness of the contacts on the wall sets the gain; with none yet, advance at full speed.
    const double k = std::max(stiffness_sum_, 1e-300);
    const double gain = servo_.gain_factor * servo_.area / (k * dt);
    const double speed = std::clamp(gain * (servo_.target_stress - stress), -servo_.max_speed, servo_.max_speed);
    velocity_ = speed * n;
  }

  void rebuild_candidates(const core::ParticleStore& p, double skin) {
    skin_ = skin;
    moved_since_build_ = 0.0;
    built_for_ = p.size();
    double reach = skin;
    if constexpr (requires { params_.reference_gap; }) reach += std::max(0.0, params_.reference_gap);
    std::vector<std::uint32_t> next;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (shape_.contact(p.position(i), p.radius[i]).gap < reach) next.push_back(static_cast<std::uint32_t>(i));
    // Carry the history of live contacts over (both lists are sorted by particle index).
    std::vector<typename Law::State> next_states(next.size());
    std::vector<std::uint8_t> next_active(next.size(), 0);
    std::size_t old = 0;
    for (std::size_t k = 0; k < next.size(); ++k) {
      while (old < candidates_.size() && candidates_[old] < next[k]) ++old;
      if (old < candidates_.size() && candidates_[old] == next[k] && active_[old]) {
        next_states[k] = states_[old];
        next_active[k] = 1;
      }
    }
    candidates_.swap(next);
    states_.swap(next_states);
    active_.swap(next_active);
  }

  Shape shape_;
  Params params_;
  std::string name_;
  Vec3 velocity_ = Vec3::Zero();
  Servo servo_;
  bool servo_enabled_ = false;
  Vec3 force_ = Vec3::Zero();
  Vec3 displacement_ = Vec3::Zero();
  double work_ = 0.0;
  double skin_ = 0.0;
  double moved_since_build_ = 0.0;
  double stiffness_sum_ = 0.0;
  double increment_scale_ = 1.0;  ///< 0 while priming the initial forces
  std::size_t built_for_ = static_cast<std::size_t>(-1);
  contact::EnergyTally tally_;
  std::vector<std::uint32_t> candidates_;
  std::vector<typename Law::State> states_;
  std::vector<std::uint8_t> active_;
};

template <ContactLaw Law>
using PlaneWall = Wall<Plane, Law>;
template <ContactLaw Law>
using CylinderWall = Wall<CylinderInside, Law>;

}  // namespace sfrcdem::boundary
