#pragma once
// A bound on the energy ledger's `transition` term (EnergyTally::transition, EnergyReport::transition)
// from the physics. That term closes the balance, so a test that checks only the residual (or
// work − stored − tally.total()) would pass whatever amount the laws booked into it, so every
// balance test also bounds it.
//
// What is booked (contact/linear.hpp, LinearPart::force and LinearPart::release; the bonded laws
// book their linear part through the same two functions and nothing else into `transition`,
// apart from the moment springs of soft_bond.hpp's unbonded contact, see below). D = |Δd| of the
// step, kn, ks [N/m] and μ of the linear part, E the springs' stored energy:
//  * onset (springs off after the last step, engaged now): T = −½F·Δd − E − slipped. The
//    surfaces were apart one step before, so the overlap δ ≤ |Δd_n| ≤ D; Fn ≤ kn·D and the
//    trial shear is corr·ks·Δd_s with corr ≤ 1, so |Fs| ≤ ks·D. Then ½|F·Δd| ≤ ½(kn + ks)D²,
//    E ≤ ½(kn + ks)D² and the slip booked, ½|Fs|·|corr·Δd_s + Fs/ks| ≤ ks·D²: |T| ≤ (kn + 2ks)D².
//  * release (engaged after the last step, apart now): T = E − ½F·Δd with the last step's force.
//    The surfaces part within the step, so that step's overlap was ≤ |Δd_n| ≤ D: Fn ≤ kn·D
//    (incremental mode too: the reference overlap only grows) and |Fs| ≤ μFn (Coulomb):
//    |T| ≤ (kn + ½μkn + ½μ²kn²/ks)D².
// Both are ≤ 2κD² with κ = kn + ks + μ²kn²/ks (as ½μkn ≤ ¼(ks + μ²kn²/ks)), which leaves a
// factor of at least 2 for what the estimates neglect: the gap changes by Δd_n only to first
// order (the normal turns within the step, O(D²/R)), and in the engine Δd comes from the
// half-step velocities while a test samples them at whole steps. Not covered: the moment
// springs of SoftBond's unbonded contact (their onset books nothing, as they start from zero with
// no correction, but their release books E_M − ½M·Δθ), and springs handed over by a soft bond
// that was installed at a positive gap g0 (they carry kn·g0 more than kn·δ).
#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/core/particle_store.hpp"

namespace sfrcdem::testing {

/// κ = kn + ks + μ²kn²/ks [N/m] of a linear part (the μ term only with shear springs: ks = 0
/// carries no shear force).
inline double transition_stiffness(double kn, double ks, double friction) {
  return kn + ks + (ks > 0.0 ? friction * friction * kn * kn / ks : 0.0);
}

/// 2κD²: what one onset or release of a linear part may book, D = |Δd| of its step [J].
inline double onset_release_bound(double kappa, double step) { return 2.0 * kappa * step * step; }

/// The linear part of a law's state (the state itself for the linear law).
template <class State>
const contact::LinearState& linear_part(const State& s) {
  if constexpr (std::is_same_v<State, contact::LinearState>) return s;
  else return s.linear;
}

/// One contact driven by a unit test: after each force call, record() the linear part's
/// `active` flag before the call, its state after it and the step's Δd. bound() is
/// events × 2κ·max|Δd|² over the steps where the flag changed (0 when it never did).
class OnsetReleaseCount {
 public:
  void record(bool was_active, const contact::LinearState& now, const Vec3& increment, double friction) {
    if (was_active == now.active) return;
    ++events_;
    largest_ = std::max(largest_, increment.norm());
    kappa_ = std::max(kappa_, transition_stiffness(now.kn, now.ks, friction));
  }
  int events() const { return events_; }
  double largest_increment() const { return largest_; }  ///< max |Δd| of an event step [m]
  double bound() const { return events_ * onset_release_bound(kappa_, largest_); }

 private:
  int events_ = 0;
  double largest_ = 0.0, kappa_ = 0.0;
};

/// The same over a Simulation, observed once before its first step and after every step: the
/// ball–ball contacts of the laws passed to contacts<L>() (their linear part's `active` flag;
/// before the first step, whether the surfaces touch, which is what the priming pass switches
/// on) and the balls touching walls passed to wall() (by the wall's own test, gap ≤ g_r; the
/// wall law is the linear law). Every pair whose state changed between two observations is one
/// event, bounded by 2κD² with D = dt × its contact-point relative speed bound (|v_i − v_j| +
/// |ω_i|r_i + |ω_j|r_j, or against the wall's velocity), the larger of the two observations.
/// A bonded soft bond's removal also flips its linear part (booked as `broken`): counted too,
/// which only loosens the bound. Call contacts()/wall() for each source, then end_observation().
class EngineOnsetCount {
 public:
  template <class L, class Sim>
  void contacts(const Sim& sim) {
    const auto& cl = sim.template contacts<L>();
    const core::ParticleStore& p = sim.particles();
    Source& src = sources_[std::string(L::name)];
    for (std::size_t c = 0; c < cl.size(); ++c) {
      const auto& params = sim.template params_of<L>(c);
      const contact::LinearState& s = linear_part(cl.state[c]);
      const std::uint32_t i = std::min(cl.i[c], cl.j[c]), j = std::max(cl.i[c], cl.j[c]);
      const double gap = (p.position(j) - p.position(i)).norm() - p.radius[i] - p.radius[j];
      const bool on = sim.step_count() == 0 ? gap <= L::reference_gap(params) : s.active;
      if (on) src.now.push_back({(std::uint64_t{i} << 32) | j, transition_stiffness(s.kn, s.ks, params.friction)});
    }
  }

  /// Balls against a wall whose `shape` has contact(centre, radius).gap, moving at `velocity`.
  template <class Shape>
  void wall(const std::string& name, const Shape& shape, const contact::LinearParams& params, const Vec3& velocity,
            const core::ParticleStore& p) {
    Source& src = sources_[name];
    src.wall = true;
    src.velocity = velocity;
    for (std::uint32_t i = 0; i < p.size(); ++i) {
      if (shape.contact(p.position(i), p.radius[i]).gap > params.reference_gap) continue;
      contact::ContactGeometry g;
      g.radius1 = p.radius[i];
      g.radius2 = contact::kWallRadius;
      g.effective_mass = p.inertial_mass(i);
      contact::LinearState s;
      contact::LinearPart::initialize(params, g, s);
      src.now.push_back({i, transition_stiffness(s.kn, s.ks, params.friction)});
    }
  }

  /// A platen (shpb::BarInterface): its plane, moving along its axis.
  template <class Platen>
  void platen(const Platen& pl, const core::ParticleStore& p) {
    wall(pl.name(), pl.plane(), pl.params(), pl.axial_velocity() * pl.axis(), p);
  }

  /// One whole observation of a shpb::SplitHopkinsonBar: its specimen's contacts of the laws Ls
  /// and its two platens.
  template <class... Ls, class Shpb>
  void observe_shpb(const Shpb& s) {
    const auto& dem = s.specimen();
    (contacts<Ls>(dem), ...);
    platen(s.incident_platen(), dem.particles());
    platen(s.transmitted_platen(), dem.particles());
    end_observation(dem.particles(), s.time_step());
  }

  /// Closes one observation: counts what changed since the last one (nothing on the first).
  void end_observation(const core::ParticleStore& p, double dt) {
    for (auto& [name, src] : sources_) {
      std::sort(src.now.begin(), src.now.end());
      if (started_) {
        std::size_t a = 0, b = 0;
        while (a < src.prev.size() || b < src.now.size()) {
          if (b == src.now.size() || (a < src.prev.size() && src.prev[a].first < src.now[b].first)) {
            event(src, src.prev[a++], p, dt);
          } else if (a == src.prev.size() || src.now[b].first < src.prev[a].first) {
            event(src, src.now[b++], p, dt);
          } else {
            ++a, ++b;
          }
        }
      }
      src.prev.swap(src.now);
      src.now.clear();
      src.prev_velocity = src.velocity;
    }
    v_.resize(p.size());
    w_.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) v_[i] = p.velocity(i), w_[i] = p.angular_velocity(i);
    started_ = true;
  }

  int events() const { return events_; }
  double largest_increment() const { return largest_; }  ///< max D of an event [m]
  double bound() const { return bound_; }                ///< Σ 2κD² over the events [J]

 private:
  using Entry = std::pair<std::uint64_t, double>;  // pair key (i << 32 | j, or the ball for a wall), κ
  struct Source {
    std::vector<Entry> prev, now;
    bool wall = false;
    Vec3 velocity = Vec3::Zero(), prev_velocity = Vec3::Zero();
  };

  void event(const Source& src, const Entry& e, const core::ParticleStore& p, double dt) {
    const auto speed = [&](const Vec3& vi, const Vec3& wi, std::size_t i, const Vec3& vj, const Vec3& wj, std::size_t j) {
      return (vi - vj).norm() + wi.norm() * p.radius[i] + (src.wall ? 0.0 : wj.norm() * p.radius[j]);
    };
    const std::size_t i = src.wall ? e.first : e.first >> 32, j = src.wall ? i : e.first & 0xffffffffu;
    const Vec3 vj_now = src.wall ? src.velocity : p.velocity(j), vj_then = src.wall ? src.prev_velocity : v_[j];
    const double now = speed(p.velocity(i), p.angular_velocity(i), i, vj_now, p.angular_velocity(j), j);
    const double then = speed(v_[i], w_[i], i, vj_then, w_[j], j);
    const double d = dt * std::max(now, then);
    ++events_;
    largest_ = std::max(largest_, d);
    bound_ += onset_release_bound(e.second, d);
  }

  std::map<std::string, Source> sources_;
  std::vector<Vec3> v_, w_;
  bool started_ = false;
  int events_ = 0;
  double largest_ = 0.0, bound_ = 0.0;
};

}  // namespace sfrcdem::testing
