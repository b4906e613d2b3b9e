#pragma once
// A rigid platen driven by the end of a 1-D FD bar (shpb/bar.hpp): the coupling wall between
// an SHPB bar and the DEM specimen (docs/targets.md §3.7; docs/shpb.md §6, §8).
//
// Geometry: an infinite plane through `face_point + axis·u_end(t)`, u_end the bar end's
// displacement, with `axis` the bar line's +x direction in particle coordinates. Its inward
// normal (towards the particles) is +axis on a bar's right end (the incident bar: the specimen
// lies beyond it) and −axis on a left end (the transmitted bar). The specimen must lie within
// the bar's section; the plane does not end at the bar's rim.
//
// One coupled step (the ordering SplitHopkinsonBar uses; the bar steps first):
//   1. the bar steps t^n → t^{n+1} under the platen force F^n it was given (ForceMode::sampled
//      when one bar step = one DEM step);
//   2. the Simulation steps: particles drift to x^{n+1}; apply() moves the platen to
//      u_end^{n+1} with the velocity Δu/Δt = v_end^{n+1/2}, loads its contacts and sums the
//      force of the particles on it, F^{n+1};
//   3. apply() hands F^{n+1}·axis (along the bar's +x) to the bar end: bar.set_force(end, ·).
// With one bar step per DEM step this is one leapfrog for bars + particles together: the
// massless platen rides on the end node, so the end node takes the contact force itself.
// A bar that was not stepped by exactly the DEM step before apply() is an error (the platen
// would stand still or jump).
//
// Energy. work() is the work of the platen on the particles, −½(Fⁿ + Fⁿ⁺¹)·Δx (trapezoidal,
// like boundary::Wall, which is what the integrators' work identity needs for the DEM ledger,
// docs/energy.md). The bar books on the end node ½F^m(Δu^{m−1/2} + Δu^{m+1/2}) per step
// (Bar::end_work). Summing both by parts, with one bar step per DEM step and sampled forces:
//     work() + bar_end_work() + pending_bar_work() = 0      (to round-off)
// where pending_bar_work() = ½F^{now}·Δu^{last} is the half of the current force's work the
// bar books on its next step. So nothing is created or lost across the platen; the tests
// check this identity. With sub-cycled bars (held forces) it holds only to O(Δt_macro).
//
// Priming (first Simulation step): the initial contact forces are computed with the platen at
// the bar end's current position and zero increments. They are handed to the bar, but the bar
// has already taken its step for this DEM step, so start the DEM while the bar end is at rest
// and the contacts unloaded (SplitHopkinsonBar starts it two steps before the incident front
// reaches the end node), or the first step of the bar misses the priming force.
//
// Contacts as in boundary::Wall, by the same code (wall_contacts.hpp): candidates are the balls
// within the skin of the plane, refreshed when the simulation rebuilds its neighbour list or the
// platen has moved more than half the skin since; each keeps its law state while it stays a
// candidate.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sfrcdem/boundary/wall_contacts.hpp"
#include "sfrcdem/boundary/wall_shapes.hpp"
#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/shpb/bar.hpp"

namespace sfrcdem::shpb {

template <ContactLaw Law>
class BarInterface {
 public:
  using Params = typename Law::Params;
  using ContactLawType = Law;
  static constexpr bool is_body_force = false;
  static constexpr bool has_contacts = true;  ///< its contacts form a group of the energy ledger

  explicit BarInterface(Params params, std::string name = "platen") : params_(params), name_(std::move(name)) {
    params_.validate(name_ + "." + std::string(Law::name) + ".");
  }

  // ---- coupling -----------------------------------------------------------------------
  /// Couples the platen to `end` of `bar` (which must outlive the coupling). `face_point` [m]
  /// is where the end face is, in particle coordinates, when the bar end's displacement is
  /// zero; `axis` is the bar's +x direction in particle coordinates. `mode`: sampled when the
  /// bar takes one step per DEM step, held when it sub-cycles (docs/shpb.md §2.3).
  void attach(shpb::Bar& bar, shpb::End end, const Vec3& face_point, const Vec3& axis,
              ForceMode mode = ForceMode::sampled) {
    for (int k = 0; k < 3; ++k) {
      require_finite(name_ + ".face_point", face_point[k]);
      require_finite(name_ + ".axis", axis[k]);
    }
    require(axis.norm() > 0, name_ + ".axis", "a non-zero vector", axis.norm());
    bar_ = &bar;
    end_ = end;
    mode_ = mode;
    axis_ = axis.normalized();
    face_point_ = face_point;
    offset_ = bar.end_displacement(end);
    plane_.normal = end == shpb::End::right ? axis_ : (-axis_).eval();
    plane_.point = face_point_ + axis_ * offset_;
    bar_time_ = bar.time();
    bar_work_at_attach_ = bar.end_work(end);
    bar_work_ = 0.0;
    attached_ = configured_ = true;
    // Whatever force the end had is replaced by the platen's (none yet).
    bar.set_force(end, axial_force(), mode_);
  }

  /// Ends the coupling: the bar end becomes free (a held force is released the way
  /// Bar::set_free blends it) and the platen stays where it is, at rest, as a fixed wall.
  void detach() {
    if (!attached_) return;
    bar_work_ = bar_->end_work(end_) - bar_work_at_attach_;
    bar_->set_free(end_);
    bar_ = nullptr;
    attached_ = false;
  }

  bool attached() const { return attached_; }
  const std::string& name() const { return name_; }
  const Params& params() const { return params_; }
  const boundary::Plane& plane() const { return plane_; }
  const Vec3& axis() const { return axis_; }
  shpb::End end() const { return end_; }

  // ---- what it reports ------------------------------------------------------------------
  /// Force of the particles on the platen at the last step [N].
  const Vec3& force() const { return force_; }
  /// Its component along the bar's +x: what the bar end node receives [N].
  double axial_force() const { return force_.dot(axis_); }
  /// Compressive force on the specimen [N], > 0 when the platen pushes the particles.
  double compressive_force() const { return -force_.dot(plane_.normal); }
  /// Platen velocity along the bar's +x over the last step, Δu/Δt [m/s] (= v_end^{n+1/2}).
  double axial_velocity() const { return velocity_; }
  /// Displacement of the platen along the bar's +x since u_end = 0 [m].
  double axial_displacement() const { return offset_; }
  /// Work of the platen on the particles [J] (trapezoidal; header comment).
  double work() const { return work_; }
  /// Work done on the bar through this end since attach() [J].
  double bar_end_work() const { return attached_ ? bar_->end_work(end_) - bar_work_at_attach_ : bar_work_; }
  /// ½F^{now}·Δu^{last} [J]: the part of the current force's work the bar books on its next
  /// step (work() + bar_end_work() + pending_bar_work() = 0; header comment).
  double pending_bar_work() const { return attached_ ? 0.5 * axial_force() * last_step_ : 0.0; }
  const contact::EnergyTally& tally() const { return tally_; }
  double strain_energy() const { return contacts_.strain_energy(params_); }
  std::size_t contact_count() const { return contacts_.count(); }
  /// Σ translational stiffness of the active contacts at the last step [N/m]: the extra
  /// stiffness on the bar's end node (Bar::stable_time_step_with_end_stiffness).
  double contact_stiffness() const { return contacts_.stiffness_sum; }

  /// Translational stiffness [N/m] a fresh contact of ball i with this platen would have (the
  /// law's own initialisation at zero gap; a wall contact's stiffness does not depend on the
  /// direction): SplitHopkinsonBar sums it over the face balls to size the bar cells before
  /// any contact exists.
  double fresh_contact_stiffness(const core::ParticleStore& p, std::size_t i) const {
    contact::ContactGeometry g;
    g.normal = -plane_.normal;
    g.gap = 0.0;
    g.point = p.position(i) + p.radius[i] * g.normal;
    g.radius1 = p.radius[i];
    g.radius2 = contact::kWallRadius;
    g.effective_mass = p.inertial_mass(i);
    typename Law::State s;
    Law::initialize(params_, g, s);
    return Law::stiffness(params_, s).translational;
  }

  // ---- Boundary policy ------------------------------------------------------------------
  void on_neighbor_rebuild(const core::ParticleStore& p, double skin) { contacts_.rebuild(plane_, params_, p, skin); }

  /// Initial contact forces before the first step: platen at the bar end, zero increments;
  /// onset bookings are not energy flows (as boundary::Wall::prime).
  void prime(core::ParticleStore& p, double dt) {
    const contact::EnergyTally kept = tally_;
    priming_ = true;
    increment_scale_ = 0.0;
    apply(p, 0.0, dt);
    increment_scale_ = 1.0;
    priming_ = false;
    tally_ = kept;
    // The bar has already taken the step of this DEM step (bar first): the particles' initial
    // state belongs to the bar clock one step back.
    if (attached_) bar_time_ = bar_->time() - dt;
  }

  /// Threads of the contact loop (WallContacts::load: same bits for any count).
  void set_threads(int threads) { threads_ = threads; }
  void apply(core::ParticleStore& p, double /*t*/, double dt) {
    if (!configured_)
      throw SimulationError(name_ + ": attach() the platen to a bar end before stepping the simulation");
    double step = 0.0;
    if (attached_) {
      const double bar_time = bar_->time();
      if (!priming_) {
        const double advanced = bar_time - bar_time_;
        if (std::abs(advanced - dt) > 1e-6 * dt + 1e-12 * std::abs(bar_time))
          throw SimulationError(name_ + ": the bar '" + bar_->name() + "' advanced " +
                                sfrcdem::detail::format_value(advanced) + " s since the last DEM step of " +
                                sfrcdem::detail::format_value(dt) +
                                " s; step the bar by the DEM step before each Simulation::step");
      }
      bar_time_ = bar_time;
      const double u = bar_->end_displacement(end_);
      step = priming_ ? 0.0 : u - offset_;
      offset_ = u;
      plane_.point = face_point_ + axis_ * offset_;
    }
    // A detached platen stands still (step = 0): a fixed wall where the bar end last was.
    velocity_ = dt > 0 ? step / dt : 0.0;
    last_step_ = step;
    contacts_.follow(plane_, params_, p, std::abs(step));
    const Vec3 total = contacts_.load(plane_, params_, p, axis_ * velocity_, increment_scale_ * dt, dt, tally_, threads_);
    work_ -= 0.5 * (force_ + total).dot(axis_ * step);
    force_ = total;
    if (attached_) bar_->set_force(end_, axial_force(), mode_);
  }

  /// This platen's contact stiffness in the per-particle sums of the time-step estimate.
  void add_stiffness(const core::ParticleStore& p, std::vector<double>& k_translation,
                     std::vector<double>& k_rotation) const {
    contacts_.add_stiffness(params_, p, k_translation, k_rotation);
  }

  /// A checkpoint of the Simulation alone would resume with the bars missing, so the platen
  /// refuses to be saved unless its owner saves the bars too (SplitHopkinsonBar::save_checkpoint
  /// turns this on around its own save). The bar pointer is not saved: the owner attaches the
  /// platen to the same bar end before loading.
  void allow_checkpoint(bool allowed) { checkpoint_allowed_ = allowed; }
  template <class Writer>
  void save(Writer& w) const {
    if (!checkpoint_allowed_)
      throw SimulationError(name_ + ": a simulation coupled to SHPB bars cannot be checkpointed alone (the bars are "
                            "not part of its checkpoint): use SplitHopkinsonBar::save_checkpoint");
    w.string("bar_interface:" + name_);
    w.value(end_), w.value(mode_), w.value(axis_), w.value(face_point_), w.value(plane_);
    w.value(attached_), w.value(configured_), w.value(offset_), w.value(velocity_), w.value(last_step_);
    w.value(bar_time_), w.value(bar_work_at_attach_), w.value(bar_work_), w.value(force_), w.value(work_);
    w.value(tally_), w.value(contacts_.skin), w.value(contacts_.moved_since_build), w.value(contacts_.stiffness_sum);
    w.value(static_cast<std::uint64_t>(contacts_.built_for));
    w.vector(contacts_.candidates), w.vector(contacts_.states), w.vector(contacts_.active);
  }
  template <class Reader>
  void load(Reader& r) {
    if (!checkpoint_allowed_)
      throw SimulationError(name_ + ": a simulation coupled to SHPB bars cannot be resumed alone: use "
                            "SplitHopkinsonBar::load_checkpoint");
    r.expect("bar_interface:" + name_);
    r.value(end_), r.value(mode_), r.value(axis_), r.value(face_point_), r.value(plane_);
    r.value(attached_), r.value(configured_), r.value(offset_), r.value(velocity_), r.value(last_step_);
    r.value(bar_time_), r.value(bar_work_at_attach_), r.value(bar_work_), r.value(force_), r.value(work_);
    r.value(tally_), r.value(contacts_.skin), r.value(contacts_.moved_since_build), r.value(contacts_.stiffness_sum);
    std::uint64_t built = 0;
    r.value(built);
    contacts_.built_for = static_cast<std::size_t>(built);
    r.vector(contacts_.candidates), r.vector(contacts_.states), r.vector(contacts_.active);
    if (attached_ && bar_ == nullptr) r.fail(name_ + " was attached to a bar when saved: attach it before loading");
    if (!attached_) bar_ = nullptr;
  }
  /// Simulation::load, once the particles are read: the contact candidates are its particles.
  template <class Reader>
  void check_loaded(std::size_t particles, Reader& r) const {
    contacts_.check_loaded(particles, r, name_);
  }

  std::size_t bytes() const { return contacts_.bytes(); }

 private:
  Params params_;
  std::string name_;
  shpb::Bar* bar_ = nullptr;
  shpb::End end_ = shpb::End::right;
  ForceMode mode_ = ForceMode::sampled;
  Vec3 axis_ = Vec3::UnitX();
  Vec3 face_point_ = Vec3::Zero();
  boundary::Plane plane_;
  bool attached_ = false, configured_ = false, priming_ = false, checkpoint_allowed_ = false;
  double offset_ = 0.0;      // u_end the platen is at [m]
  double velocity_ = 0.0;    // along axis [m/s]
  double last_step_ = 0.0;   // Δu of the last step [m]
  double bar_time_ = 0.0;    // bar clock at the last apply [s]
  double bar_work_at_attach_ = 0.0, bar_work_ = 0.0;
  Vec3 force_ = Vec3::Zero();
  double work_ = 0.0;
  double increment_scale_ = 1.0;
  contact::EnergyTally tally_;
  boundary::WallContacts<Law> contacts_;
  int threads_ = 1;
};

}  // namespace sfrcdem::shpb
