#pragma once
// Geometry types at interfaces. Hot columns are plain double arrays (core/particle_store.hpp);
// Eigen types are used where a value is a vector in the physics sense.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sfrcdem {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
}  // namespace sfrcdem
