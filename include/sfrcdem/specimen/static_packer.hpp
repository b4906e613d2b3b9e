#pragma once
// The builder's static relaxation (builder.hpp, step 4 and the aggregate growth of step 1): FIRE
// on the contacts' elastic energy over matrix balls and rigid clumps in the fixed mould, which
// rearranges a jammed packing at a fraction of a DEM run's cost (docs/specimen.md §1).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

#include "sfrcdem/core/mass_properties.hpp"
#include "sfrcdem/core/rigid_body.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/specimen/domain.hpp"
#include "sfrcdem/specimen/sphere_grid.hpp"

namespace sfrcdem::specimen::builder_detail {

/// Brings matrix balls, aggregate clumps and fibre clumps to a mechanical equilibrium in the fixed
/// mould by minimising the elastic energy of frictionless linear contacts, E = Σ ½ kn δ², with the
/// DEM's own normal stiffness kn = π r̄² E*/(R1 + R2) (r̄ = min(R1, R2); walls: π R E*), so its
/// minimum is an equilibrium of the DEM run that follows. Minimiser: FIRE (Bitzek et al. 2006,
/// Phys. Rev. Lett. 97:170201) in its 2.0 form (Guénolé et al. 2020, Comput. Mater. Sci.
/// 175:109584: semi-implicit Euler, half-step back-off when the power turns negative), over the
/// translations of all bodies and the rotations of the clumps, in the kinetic-energy metric.
/// Frictionless central forces put no torque on a ball, so free balls have no rotation here.
/// The matrix radii are scaled by one factor s (set_scale), so the porosity is a function of s.
class StaticPacker {
 public:
  struct Result {
    int iterations = 0;
    double ratio = 0.0;        ///< mean |ΣF| over bodies / mean contact force (as in the DEM runs)
    double pressure = 0.0;     ///< Love–Weber mean stress of the contacts [Pa]
    double max_overlap = 0.0;  ///< max δ / min(r) over contacts
    std::size_t contacts = 0;
  };

  explicit StaticPacker(const Domain& domain, double modulus) : domain_(domain), modulus_(modulus) {}

  /// A rigid clump at centre of mass x, body → world rotation q (body frame = t's principal frame).
  /// A held clump does not move (and, like a wall, is not counted among the free bodies).
  /// Between two clumps with margins, contacts act `margin_a + margin_b` before their pebbles touch:
  /// an aggregate's polyhedron reaches up to its surface gap outside its pebbles, so this keeps
  /// the polyhedra apart.
  /// A growing clump (`grows`) has its pebble offsets, radii and margin scaled by the clump scale
  /// (set_clump_scale) about its centre of mass: t is its full size.
  void add_clump(const core::ClumpTemplate& t, const Vec3& x, const Quat& q, bool held = false, double margin = 0.0,
                 bool grows = false) {
    add_clump(t, x, q, held, std::vector<double>(t.offsets.size(), margin), grows);
  }
  /// The same with one margin per pebble (t's order, at full size): an aggregate's pebble acts
  /// only the surface gap of the part of the polyhedron surface it covers (pebble_margins), so
  /// the margins hold the polyhedra apart without inflating the whole clump by the worst gap.
  /// The margins act between two clumps that both have some (> 0), and against the walls.
  void add_clump(const core::ClumpTemplate& t, const Vec3& x, const Quat& q, bool held, const std::vector<double>& margins,
                 bool grows) {
    Body b;
    b.x = x, b.q = q, b.mass = t.properties.mass, b.inertia = t.principal.moments, b.rigid = true, b.held = held;
    b.grows = grows;
    b.first = static_cast<std::uint32_t>(sphere_body_.size());
    b.count = static_cast<std::uint32_t>(t.offsets.size());
    for (std::size_t k = 0; k < t.offsets.size(); ++k) {
      offset_.push_back(t.offsets[k]);
      r0_.push_back(t.radii[k]);
      const double m = k < margins.size() ? std::max(0.0, margins[k]) : 0.0;
      m0_.push_back(m);
      b.margined = b.margined || m > 0;
      margin_max_ = std::max(margin_max_, m);
      scaled_.push_back(grows ? 2 : 0);
      sphere_body_.push_back(static_cast<std::uint32_t>(bodies_.size()));
    }
    bodies_.push_back(b);
  }
  /// A free ball whose radius follows the scale.
  void add_ball(const Vec3& x, double r, double density) {
    Body b;
    b.x = x, b.mass = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    b.first = static_cast<std::uint32_t>(sphere_body_.size());
    b.count = 1;
    offset_.push_back(Vec3::Zero());
    r0_.push_back(r);
    m0_.push_back(0.0);
    scaled_.push_back(1);
    sphere_body_.push_back(static_cast<std::uint32_t>(bodies_.size()));
    bodies_.push_back(b);
  }

  std::size_t body_count() const { return bodies_.size(); }
  const Vec3& position(std::size_t b) const { return bodies_[b].x; }
  const Quat& orientation(std::size_t b) const { return bodies_[b].q; }
  double ball_radius(std::size_t b) const { return r_[bodies_[b].first]; }
  double scale() const { return s_; }

  /// Scales the matrix radii; the neighbour lists stay valid while radii and displacements
  /// together stay within the skin (moved()).
  void set_scale(double s) {
    s_ = s;
    r_ = r0_;
    for (std::size_t k = 0; k < r_.size(); ++k)
      if (scaled_[k] == 1) r_[k] *= s;
      else if (scaled_[k] == 2) r_[k] *= g_;
  }
  /// Scales the growing clumps (add_clump) to g × their full size; the lists are rebuilt.
  void set_clump_scale(double g) {
    g_ = g;
    set_scale(s_);
    listed_ = false;
  }
  /// With wall margins, a clump's margin acts against the walls too, not only against clumps
  /// with margins of their own (add_clump).
  void set_wall_margins(bool on) { all_margins_ = on; }

  /// Radius servo of minimize(): every `interval` iterations the matrix radii are scaled by
  /// Δs = gain·(p_target − p), within [s_min, s_max], until p is within `tolerance`·p_target.
  struct PressureControl {
    double target = 0.0;     ///< p_t [Pa]
    double s_min = 1.0, s_max = 1.0;
    double gain = 0.0;       ///< [1/Pa]; about 1/(dp/ds)
    int interval = 200;
    double tolerance = 0.25;
  };

  /// FIRE until the unbalanced-force ratio is below `tol` (and, with `control`, the pressure is
  /// on target or the scale at the end of its window it is pushed against), nothing touches, no
  /// overlap is above `overlap_tol` (fraction of the smaller radius), or `max_iterations`.
  Result minimize(double tol, int max_iterations, const PressureControl* control = nullptr, double overlap_tol = 0.0) {
    Result res;
    if (bodies_.empty()) return res;
    if (r_.size() != r0_.size()) set_scale(s_);
    // FIRE's constants (Bitzek et al. 2006), with a 10-step delay before dt grows (measured a
    // little faster than 5 on dense packings).
    constexpr int n_min = 10;
    constexpr double f_inc = 1.1, f_dec = 0.5, alpha0 = 0.1, f_alpha = 0.99;
    const std::size_t nb = bodies_.size();
    for (Body& b : bodies_) b.v.setZero(), b.w.setZero();
    place();
    if (moved()) build_lists();
    double dt = 0.2 * dt_max_, alpha = alpha0;
    int positive = 0;
    evaluate(res);
    auto pressure_done = [&] {
      if (!control) return true;
      const double miss = res.pressure - control->target;
      if (std::abs(miss) <= control->tolerance * control->target) return true;
      return miss > 0 ? s_ <= control->s_min : s_ >= control->s_max;  // pushed against the window
    };
    for (int it = 0; it < max_iterations; ++it) {
      if (control && it > 0 && it % control->interval == 0 && !pressure_done()) {
        const double next = std::clamp(s_ + control->gain * (control->target - res.pressure), control->s_min, control->s_max);
        set_scale(next);
        for (Body& b : bodies_) b.v.setZero(), b.w.setZero();
        if (moved()) build_lists();
        dt = 0.2 * dt_max_, alpha = alpha0, positive = 0;
        evaluate(res);
      }
      if (res.contacts == 0 && control && !pressure_done()) {
        // Nothing touches yet: grow straight to the next servo update.
      } else if (res.contacts == 0 || (res.ratio < tol && pressure_done()) ||
                 (overlap_tol > 0 && res.max_overlap <= overlap_tol && pressure_done())) {
        break;
      }
      double power = 0.0, vv = 0.0, ff = 0.0;
      for (std::size_t k = 0; k < nb; ++k) {
        Body& b = bodies_[k];
        if (b.held) continue;
        power += b.f.dot(b.v);
        vv += b.mass * b.v.squaredNorm();
        ff += b.f.squaredNorm() / b.mass;
        if (b.rigid) {
          b.inv_world = core::space_inverse_inertia(b.q, b.inertia);
          power += b.t.dot(b.w);
          vv += b.w.dot(core::space_inertia(b.q, b.inertia) * b.w);
          ff += b.t.dot(b.inv_world * b.t);
        }
      }
      if (power > 0) {
        // Turn the velocity toward the acceleration, keeping its kinetic-energy norm.
        const double c = ff > 0 ? std::sqrt(vv / ff) : 0.0;
        for (Body& b : bodies_) {
          if (b.held) continue;
          b.v = (1.0 - alpha) * b.v + alpha * c * b.f / b.mass;
          if (b.rigid) b.w = (1.0 - alpha) * b.w + alpha * c * (b.inv_world * b.t);
        }
        if (++positive > n_min) {
          dt = std::min(dt * f_inc, dt_max_);
          alpha *= f_alpha;
        }
      } else {
        for (Body& b : bodies_) {
          b.x -= 0.5 * dt * b.v;
          if (b.rigid) b.q = (rotation(-0.5 * dt * b.w) * b.q).normalized();
          b.v.setZero(), b.w.setZero();
        }
        dt *= f_dec;
        alpha = alpha0;
        positive = 0;
      }
      for (Body& b : bodies_) {
        if (b.held) continue;
        b.v += dt * b.f / b.mass;
        b.x += dt * b.v;
        if (b.rigid) {
          b.w += dt * (b.inv_world * b.t);
          b.q = (rotation(dt * b.w) * b.q).normalized();
        }
      }
      place();
      if (moved()) build_lists();
      evaluate(res);
      res.iterations = it + 1;
    }
    return res;
  }

 private:
  struct Body {
    Vec3 x = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero(), f = Vec3::Zero(), t = Vec3::Zero();
    Quat q = Quat::Identity();
    Vec3 inertia = Vec3::Ones();
    Mat3 inv_world = Mat3::Identity();
    double mass = 1.0;
    bool rigid = false, held = false, grows = false, margined = false;
    std::uint32_t first = 0, count = 0;
  };
  struct Pair {
    std::uint32_t a, b;  ///< spheres
  };
  /// The contact margin of spheres a and b (add_clump).
  double extra(std::size_t a, std::size_t b) const {
    const Body& x = bodies_[sphere_body_[a]];
    const Body& y = bodies_[sphere_body_[b]];
    return x.margined && y.margined ? margin_of(a) + margin_of(b) : 0.0;
  }
  /// The margin of sphere a at the current clump scale.
  double margin_of(std::size_t a) const { return scaled_[a] == 2 ? g_ * m0_[a] : m0_[a]; }
  /// The margin of sphere a against the walls (set_margins_between_all_clumps).
  double wall_extra(std::size_t a) const {
    const Body& x = bodies_[sphere_body_[a]];
    return all_margins_ && x.rigid ? margin_of(a) : 0.0;
  }
  /// kn = π r̄² E*/(R1 + R2) [N/m] of the current radii.
  double stiffness(std::size_t a, std::size_t b) const {
    const double rbar = std::min(r_[a], r_[b]);
    return std::numbers::pi * rbar * rbar * modulus_ / (r_[a] + r_[b]);
  }

  static Quat rotation(const Vec3& phi) {
    const double angle = phi.norm();
    return angle > 0 ? Quat(Eigen::AngleAxisd(angle, phi / angle)) : Quat::Identity();
  }

  /// World positions of all spheres.
  void place() {
    xs_.resize(r0_.size());
    for (const Body& b : bodies_) {
      if (!b.rigid) {
        xs_[b.first] = b.x;
        continue;
      }
      const Mat3 rot = b.q.toRotationMatrix();
      if (b.grows) {
        for (std::uint32_t k = 0; k < b.count; ++k) xs_[b.first + k] = b.x + rot * (g_ * offset_[b.first + k]);
        continue;
      }
      for (std::uint32_t k = 0; k < b.count; ++k) xs_[b.first + k] = b.x + rot * offset_[b.first + k];
    }
  }
  /// A pair not listed can touch only after one of its spheres moved, or grew, by half the skin.
  bool moved() const {
    if (!listed_ || xs_ref_.size() != xs_.size()) return true;
    const double half = 0.5 * skin_;
    for (std::size_t k = 0; k < xs_.size(); ++k) {
      const double grow = r_[k] - r_ref_[k];
      if (grow > half) return true;
      const double room = half - std::max(0.0, grow);
      if ((xs_[k] - xs_ref_[k]).squaredNorm() > room * room) return true;
    }
    return false;
  }

  void build_lists() {
    const std::size_t n = xs_.size();
    xs_ref_ = xs_;
    r_ref_ = r_;
    pairs_.clear();
    near_wall_.clear();
    // Skin and cells from the matrix balls (pebbles can be much smaller or larger).
    double r_min = 1e300, r_small = 0.0, r_any = 1e300;
    double r_big = 0.0, r_mean = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      r_any = std::min(r_any, r_[k]);
      r_big = std::max(r_big, r_[k]), r_mean += r_[k] / static_cast<double>(n);
      if (scaled_[k] == 1) r_min = std::min(r_min, r_[k]), r_small = std::max(r_small, r_[k]);
    }
    if (r_small == 0.0 && all_margins_) {
      // Clumps alone (the aggregate growth): cells of the largest pebble, skin of the mean one.
      r_small = r_big, r_min = r_mean;
    } else if (r_small == 0.0) {
      r_small = r_min = r_any;
    }
    skin_ = 0.3 * r_min;
    // The grid is kept between builds (its cells keep their capacity): rebuilds are frequent
    // while the balls still move far, and allocating it each time dominated the packing.
    const double cell = 2.0 * r_small + skin_;
    if (!(std::abs(cell - grid_cell_) <= 0.05 * cell)) {
      grid_.reset(domain_.box(), cell);
      grid_cell_ = cell;
    } else {
      grid_.clear();
    }
    SphereGrid& grid = grid_;
    for (std::size_t k = 0; k < n; ++k) grid.insert(static_cast<std::uint32_t>(k), xs_[k], r_[k]);
    std::vector<double> k_sum(n, 0.0);
    for (std::size_t a = 0; a < n; ++a) {
      grid.each(xs_[a], r_[a] + skin_ + 2.0 * margin_max_, [&](std::uint32_t b) {
        if (b <= a || sphere_body_[a] == sphere_body_[b]) return;
        const double reach = r_[a] + r_[b] + extra(a, b) + skin_;
        if ((xs_[b] - xs_[a]).squaredNorm() >= reach * reach) return;
        const double k = stiffness(a, b);
        pairs_.push_back({static_cast<std::uint32_t>(a), b});
        k_sum[a] += k, k_sum[b] += k;
      });
      if (domain_.wall_overlap(xs_[a], r_[a] + wall_extra(a) + skin_) > 0) {
        near_wall_.push_back(static_cast<std::uint32_t>(a));
        k_sum[a] += 3.0 * std::numbers::pi * r_[a] * modulus_;
      }
    }
    // Semi-implicit Euler is stable for dt < 2/ω_max; bound ω² per body by Gershgorin (balls:
    // 2Σk/m; clumps: translation and each principal rotation with the levers ⊥ that axis).
    double w2 = 0.0;
    for (const Body& b : bodies_) {
      double kt = 0.0;
      Vec3 kr = Vec3::Zero();
      const Mat3 axes = b.q.toRotationMatrix();
      for (std::uint32_t k = 0; k < b.count; ++k) {
        const std::size_t s = b.first + k;
        kt += k_sum[s];
        if (!b.rigid) continue;
        const Vec3 d = xs_[s] - b.x;
        for (int ax = 0; ax < 3; ++ax) {
          const double lever = axes.col(ax).cross(d).norm();
          kr[ax] += k_sum[s] * lever * lever;
        }
      }
      w2 = std::max(w2, 2.0 * kt / b.mass);
      if (b.rigid)
        for (int ax = 0; ax < 3; ++ax) w2 = std::max(w2, 2.0 * kr[ax] / b.inertia[ax]);
    }
    // The Gershgorin bound is loose (it counts every listed pair as a contact, and three walls);
    // FIRE's back-off keeps it stable beyond 2/ω of the bound: 2.5/ω measured fastest on dense
    // packings (1.0/ω takes about twice the iterations).
    dt_max_ = w2 > 0 ? 2.5 / std::sqrt(w2) : 1.0;
    listed_ = true;
  }

  void evaluate(Result& res) {
    fs_.assign(xs_.size(), Vec3::Zero());
    double total = 0.0, virial = 0.0, worst = 0.0;
    std::size_t contacts = 0;
    for (const Pair& p : pairs_) {
      const Vec3 d = xs_[p.b] - xs_[p.a];
      const double dist = d.norm(), ov = r_[p.a] + r_[p.b] + extra(p.a, p.b) - dist;
      if (ov <= 0) continue;
      const Vec3 nrm = dist > 0 ? (d / dist).eval() : Vec3::UnitX().eval();
      const double fn = stiffness(p.a, p.b) * ov;
      fs_[p.a] -= fn * nrm;
      fs_[p.b] += fn * nrm;
      total += fn, virial += fn * dist, ++contacts;
      worst = std::max(worst, ov / std::min(r_[p.a], r_[p.b]));
    }
    for (std::uint32_t k : near_wall_) {
      const Vec3 w = domain_.wall_push(xs_[k], r_[k] + wall_extra(k));  // the wall overlaps, as a vector
      if (w.squaredNorm() > 0) fs_[k] += std::numbers::pi * r_[k] * modulus_ * w;
    }
    double unbalanced = 0.0;
    std::size_t free_bodies = 0;
    for (Body& b : bodies_) {
      b.f.setZero(), b.t.setZero();
      if (b.held) continue;
      for (std::uint32_t k = 0; k < b.count; ++k) {
        const std::size_t s = b.first + k;
        b.f += fs_[s];
        if (b.rigid) b.t += (xs_[s] - b.x).cross(fs_[s]);  // central forces act through the sphere centre
      }
      unbalanced += b.f.norm();
      ++free_bodies;
    }
    res.contacts = contacts;
    res.ratio = contacts && free_bodies
                    ? (unbalanced / static_cast<double>(free_bodies)) / (total / static_cast<double>(contacts))
                    : 0.0;
    res.pressure = virial / (3.0 * domain_.volume());
    res.max_overlap = worst;
  }

  const Domain& domain_;
  double modulus_;
  std::vector<Body> bodies_;
  std::vector<Vec3> offset_;        ///< per sphere, body frame
  std::vector<double> r0_, r_, r_ref_;  ///< per sphere: drawn, current, and at the last list build
  std::vector<double> m0_;              ///< per sphere: contact margin (growing clumps: at full size)
  std::vector<std::uint8_t> scaled_;
  std::vector<std::uint32_t> sphere_body_;
  std::vector<Vec3> xs_, xs_ref_, fs_;
  std::vector<Pair> pairs_;
  std::vector<std::uint32_t> near_wall_;  ///< spheres within the skin of a wall at the last build
  double skin_ = 0.0, dt_max_ = 1.0, s_ = 1.0, g_ = 1.0, margin_max_ = 0.0, grid_cell_ = 0.0;
  SphereGrid grid_;
  bool listed_ = false, all_margins_ = false;
};

}  // namespace sfrcdem::specimen::builder_detail
