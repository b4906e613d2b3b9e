#pragma once
// A rigid wall of a given shape (wall_shapes.hpp) that touches balls through a contact law.
// Motion: a prescribed translation velocity, or a servo that moves the wall along its normal
// to hold a target compressive stress (PFC servo: v = G·(σ_target − σ), G from the contact
// stiffness, |v| capped). It reports the force the particles exert on it, its displacement and
// the work it has done on the particles, W += −½(F^n + F^{n+1})·Δx_wall (trapezoidal, like the
// integrators' own work identity, docs/energy.md).
//
// Contacts (wall_contacts.hpp, shared with shpb/bar_interface.hpp): candidates are the balls within
// skin of the wall, refreshed when the simulation rebuilds its neighbour list or the wall has
// moved more than half the skin since; each candidate keeps its law state, so shear history
// persists while the ball stays near.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sfrcdem/boundary/wall_contacts.hpp"
#include "sfrcdem/boundary/wall_shapes.hpp"
#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/core/particle_store.hpp"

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
  static constexpr bool has_contacts = true;  ///< its contacts form a group of the energy ledger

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
  std::size_t contact_count() const { return contacts_.count(); }
  double strain_energy() const { return contacts_.strain_energy(params_); }

  /// Called by the simulation after it rebuilt its neighbour list.
  void on_neighbor_rebuild(const core::ParticleStore& p, double skin) { contacts_.rebuild(shape_, params_, p, skin); }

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

  /// Threads of the contact loop (WallContacts::load: same bits for any count).
  void set_threads(int threads) { threads_ = threads; }
  void apply(core::ParticleStore& p, double /*t*/, double dt) {
    if (servo_enabled_) update_servo_velocity(dt);
    const Vec3 step = velocity_ * dt;
    shape_.translate(step);
    displacement_ += step;
    contacts_.follow(shape_, params_, p, step.norm());
    const Vec3 total = contacts_.load(shape_, params_, p, velocity_, increment_scale_ * dt, dt, tally_, threads_);
    work_ -= 0.5 * (force_ + total).dot(step);
    force_ = total;
  }

  /// Adds this wall's contact stiffness to the per-particle sums of the time-step estimate.
  void add_stiffness(const core::ParticleStore& p, std::vector<double>& k_translation,
                     std::vector<double>& k_rotation) const {
    contacts_.add_stiffness(params_, p, k_translation, k_rotation);
  }

  template <class Writer>
  void save(Writer& w) const {
    w.string("wall:" + name_);
    w.value(shape_), w.value(velocity_), w.value(servo_), w.value(servo_enabled_), w.value(force_);
    w.value(displacement_), w.value(work_), w.value(contacts_.skin), w.value(contacts_.moved_since_build);
    w.value(contacts_.stiffness_sum), w.value(static_cast<std::uint64_t>(contacts_.built_for)), w.value(tally_);
    w.vector(contacts_.candidates), w.vector(contacts_.states), w.vector(contacts_.active);
  }
  template <class Reader>
  void load(Reader& r) {
    r.expect("wall:" + name_);
    r.value(shape_), r.value(velocity_), r.value(servo_), r.value(servo_enabled_), r.value(force_);
    r.value(displacement_), r.value(work_), r.value(contacts_.skin), r.value(contacts_.moved_since_build);
    r.value(contacts_.stiffness_sum);
    std::uint64_t built = 0;
    r.value(built);
    contacts_.built_for = static_cast<std::size_t>(built);
    r.value(tally_);
    r.vector(contacts_.candidates), r.vector(contacts_.states), r.vector(contacts_.active);
  }
  /// Simulation::load, once the particles are read: the contact candidates are its particles.
  template <class Reader>
  void check_loaded(std::size_t particles, Reader& r) const {
    contacts_.check_loaded(particles, r, name_);
  }

  std::size_t bytes() const { return contacts_.bytes(); }

 private:
  Vec3 inward_normal() const {
    if constexpr (requires { shape_.normal; }) return shape_.normal;
    else return Vec3::Zero();
  }

  void update_servo_velocity(double dt) {
    const Vec3 n = inward_normal();
    const double stress = -force_.dot(n) / servo_.area;
    // Stiffness of the contacts on the wall sets the gain; with none yet, advance at full speed.
    const double k = std::max(contacts_.stiffness_sum, 1e-300);
    const double gain = servo_.gain_factor * servo_.area / (k * dt);
    const double speed = std::clamp(gain * (servo_.target_stress - stress), -servo_.max_speed, servo_.max_speed);
    velocity_ = speed * n;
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
  double increment_scale_ = 1.0;  ///< 0 while priming the initial forces
  contact::EnergyTally tally_;
  WallContacts<Law> contacts_;
  int threads_ = 1;
};

template <ContactLaw Law>
using PlaneWall = Wall<Plane, Law>;
template <ContactLaw Law>
using CylinderWall = Wall<CylinderInside, Law>;

}  // namespace sfrcdem::boundary
