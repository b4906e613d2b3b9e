#pragma once
// Small scenes shared by the physics tests.
#include <sfrcdem/engine.hpp>

namespace sfrcdem::testing {

using LinearOnly = ContactLaws<contact::Linear>;

/// One phase ("ball") whose self-group uses the linear law with `params`.
inline core::GroupTable<contact::Linear> linear_table(const contact::LinearParams& params) {
  core::GroupTable<contact::Linear> table({"ball"});
  table.set_unbonded<contact::Linear>(0, 0, params);
  return table;
}

inline core::BallSpec ball(Vec3 position, double radius, double density = 2500.0, Vec3 velocity = Vec3::Zero()) {
  core::BallSpec b;
  b.position = position;
  b.radius = radius;
  b.density = density;
  b.velocity = velocity;
  return b;
}

}  // namespace sfrcdem::testing
