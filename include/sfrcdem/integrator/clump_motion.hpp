#pragma once
// Moving rigid clumps inside the two integrators (docs/clumps.md). Translation of the centre
// of mass follows the particle scheme; rotation uses integrator/rigid_rotation.hpp with the
// full inertia tensor (angular momentum form). After each update the pebbles are placed on
// the body: x_p = x_cm + R d_p, v_p = v + ω × (x_p − x_cm), ω_p = ω.
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/integrator/rigid_rotation.hpp"

namespace sfrcdem::integrator::clump_motion {

/// Runs `rotate` (a rotation step of body b); a solve that fails is rethrown naming the body,
/// its pebbles, mass, inertia and spin, so that a user can find it in the specimen.
template <class Rotate>
void rotate_naming_failure(const core::ClumpStore& c, std::size_t b, Rotate&& rotate) {
  try {
    rotate();
  } catch (const SimulationError& e) {
    const core::RigidBody& rb = c.body[b];
    const Vec3& inertia = rb.principal_inertia;
    throw SimulationError("clump " + std::to_string(b) + " (pebbles " + std::to_string(c.first_pebble[b]) + " to " +
                          std::to_string(c.first_pebble[b] + c.pebble_count[b] - 1) + ", mass " +
                          detail::format_value(rb.mass) + " kg, principal inertia " + detail::format_value(inertia.x()) +
                          ", " + detail::format_value(inertia.y()) + ", " + detail::format_value(inertia.z()) +
                          " kg m^2, at " + detail::format_value(rb.position.x()) + ", " +
                          detail::format_value(rb.position.y()) + ", " + detail::format_value(rb.position.z()) +
                          " m, |L| " + detail::format_value(rb.angular_momentum.norm()) + " kg m^2/s): " + e.what());
  }
}

inline void place_pebbles(core::ParticleStore& p, bool positions) {
  core::ClumpStore& c = p.clumps;
  for (std::size_t b = 0; b < c.size(); ++b) {
    const core::RigidBody& rb = c.body[b];
    const Mat3 r = rb.rotation();
    for (std::uint32_t k = 0; k < c.pebble_count[b]; ++k) {
      const std::size_t i = c.first_pebble[b] + k;
      if (positions) p.set_position(i, rb.position + r * c.offset[c.first_offset[b] + k]);
      p.set_velocity(i, rb.velocity + rb.angular_velocity.cross(p.position(i) - rb.position));
      p.set_angular_velocity(i, rb.angular_velocity);
    }
  }
}

/// F = F_direct + ΣF_p, M = Σ(M_p + (x_p − x_cm) × F_p), in pebble order.
inline void gather_loads(core::ParticleStore& p) {
  core::ClumpStore& c = p.clumps;
  for (std::size_t b = 0; b < c.size(); ++b) {
    Vec3 f = c.direct_force[b], m = Vec3::Zero();
    const Vec3& x_cm = c.body[b].position;
    for (std::uint32_t k = 0; k < c.pebble_count[b]; ++k) {
      const std::size_t i = c.first_pebble[b] + k;
      const Vec3 fp = p.force(i);
      f += fp;
      m += p.torque(i) + (p.position(i) - x_cm).cross(fp);
    }
    c.force[b] = f;
    c.moment[b] = m;
  }
}

/// −F·v − M·ω over dt for clumps whose motion is imposed (their share of boundary work).
inline double fixed_clump_power(const core::ParticleStore& p) {
  const core::ClumpStore& c = p.clumps;
  double power = 0.0;
  for (std::size_t b = 0; b < c.size(); ++b)
    if (c.fixed[b]) power -= c.force[b].dot(c.body[b].velocity) + c.moment[b].dot(c.body[b].angular_velocity);
  return power;
}

// ---- velocity Verlet ------------------------------------------------------------------------
inline void verlet_first_half(core::ParticleStore& p, double dt) {
  core::ClumpStore& c = p.clumps;
  for (std::size_t b = 0; b < c.size(); ++b) {
    core::RigidBody& rb = c.body[b];
    if (c.fixed[b]) {
      rotate_by_angular_velocity(rb.orientation, rb.angular_velocity, dt);
    } else {
      rb.velocity += 0.5 * dt * c.force[b] / rb.mass;
      rotate_naming_failure(c, b, [&] { rotate_first_half(rb, c.moment[b], dt); });
    }
    rb.position += dt * rb.velocity;
  }
  place_pebbles(p, true);
}

inline void verlet_second_half(core::ParticleStore& p, double dt) {
  gather_loads(p);
  core::ClumpStore& c = p.clumps;
  for (std::size_t b = 0; b < c.size(); ++b) {
    if (c.fixed[b]) continue;
    core::RigidBody& rb = c.body[b];
    rb.velocity += 0.5 * dt * c.force[b] / rb.mass;
    rotate_second_half(rb, c.moment[b], dt);
  }
  place_pebbles(p, false);
}

// ---- centred difference with local damping -----------------------------------------------------
inline void drift(core::ParticleStore& p, double dt) {
  core::ClumpStore& c = p.clumps;
  for (std::size_t b = 0; b < c.size(); ++b) c.body[b].position += dt * c.body[b].velocity;
  place_pebbles(p, true);
}

/// v^{n+½} = v^{n−½} + dt(F + F_d)/m; L^{n+½} = L^{n−½} + dt(M + M_d); q^{n+1}. Local damping (PFC)
/// of the force per space-frame component with v̂ = v^{n−½} + ½dt F/m, of the moment per principal
/// axis with ω̂ likewise. Per principal axis because a clump's moments of inertia can differ by
/// orders (a straight fibre's about its own axis is ~5(r/L)² of the others): a damping moment
/// per space component has a share along the light axis of the large moments about the others,
/// unbounded by the time step there (fibres in a dense packing were spun up to ~1,700 m/s).
/// Returns the damping energy of the step.
inline double damped_kick(core::ParticleStore& p, double dt, double alpha) {
  gather_loads(p);
  core::ClumpStore& c = p.clumps;
  double dissipated = 0.0;
  for (std::size_t b = 0; b < c.size(); ++b) {
    core::RigidBody& rb = c.body[b];
    if (c.fixed[b]) {
      rotate_by_angular_velocity(rb.orientation, rb.angular_velocity, dt);
      continue;
    }
    const Vec3 f = c.force[b], m = c.moment[b];
    const Vec3 v_hat = rb.velocity + 0.5 * dt * f / rb.mass;
    const Quat to_body = rb.orientation.conjugate();
    const Vec3 m_body = to_body * m;
    const Vec3 w_hat_body = to_body * rb.angular_velocity + 0.5 * dt * m_body.cwiseQuotient(rb.principal_inertia);
    auto sign = [](double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); };
    Vec3 fd, md_body;
    for (int k = 0; k < 3; ++k) {
      fd[k] = -alpha * std::abs(f[k]) * sign(v_hat[k]);
      md_body[k] = -alpha * std::abs(m_body[k]) * sign(w_hat_body[k]);
    }
    const Vec3 md = rb.orientation * md_body;
    rb.velocity += dt * (f + fd) / rb.mass;
    rotate_naming_failure(c, b, [&] { leapfrog_rotate(rb, m + md, dt); });
    dissipated -= (fd.dot(rb.velocity) + md.dot(rb.angular_velocity)) * dt;
  }
  place_pebbles(p, false);
  return dissipated;
}

/// Starts the leapfrog from full-step values: v^{½} = v⁰ + ½dt F⁰/m, L^{−½} = L⁰ − ½dt M⁰,
/// then one rotation step gives q¹ and L^{½}.
inline void leapfrog_start(core::ParticleStore& p, double dt) {
  gather_loads(p);
  core::ClumpStore& c = p.clumps;
  for (std::size_t b = 0; b < c.size(); ++b) {
    core::RigidBody& rb = c.body[b];
    if (c.fixed[b]) {
      rotate_by_angular_velocity(rb.orientation, rb.angular_velocity, dt);
      continue;
    }
    rb.velocity += 0.5 * dt * c.force[b] / rb.mass;
    rb.angular_momentum = leapfrog_initial_momentum(rb.angular_momentum, c.moment[b], dt);
    rotate_naming_failure(c, b, [&] { leapfrog_rotate(rb, c.moment[b], dt); });
  }
  place_pebbles(p, false);
}

}  // namespace sfrcdem::integrator::clump_motion
