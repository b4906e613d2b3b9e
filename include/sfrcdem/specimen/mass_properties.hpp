#pragma once
// Mass properties of a rigid body (volume, mass, centroid, inertia tensor about the centroid)
// and its principal frame; the common currency of polyhedra (polyhedron.hpp), sphere unions
// (sphere_union.hpp) and the clumps built from them.
//
// Inertia tensor about the centroid x_c: I = ∫ρ (|r|² 𝟙 − r ⊗ r) dV, r = x − x_c.
// Under geometric similarity x → s·x (same density) V → s³V, m → s³m, I → s⁵I; under a
// rotation x → R·x, I → R I Rᵀ. The principal frame diagonalises I: I = Q diag(I₁, I₂, I₃) Qᵀ
// with I₁ ≤ I₂ ≤ I₃; the columns of Q are the principal axes, so Q maps principal (body)
// coordinates into the frame I was given in.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::specimen {

struct MassProperties {
  double volume = 0.0;                ///< V [m³]
  double mass = 0.0;                  ///< m = ρ·V [kg]
  Vec3 centroid = Vec3::Zero();       ///< x_c [m]
  Mat3 inertia = Mat3::Zero();        ///< I about x_c, axes of the input frame [kg·m²]

  double density() const { return volume > 0 ? mass / volume : 0.0; }

  /// The same shape at density `rho` [kg/m³].
  MassProperties with_density(double rho) const {
    require_non_negative("density", rho);
    MassProperties p = *this;
    const double factor = mass > 0 ? rho * volume / mass : 0.0;
    p.mass = rho * volume;
    p.inertia = inertia * factor;
    return p;
  }

  /// The shape scaled by `s` about the origin (similar body, same density).
  MassProperties scaled(double s) const {
    require_positive("scale", s);
    MassProperties p = *this;
    const double s3 = s * s * s;
    p.volume *= s3;
    p.mass *= s3;
    p.centroid *= s;
    p.inertia *= s3 * s * s;
    return p;
  }

  /// The shape rotated by `q` about the origin, then translated by `t`.
  MassProperties transformed(const Quat& q, const Vec3& t = Vec3::Zero()) const {
    MassProperties p = *this;
    const Mat3 r = q.normalized().toRotationMatrix();
    p.centroid = r * centroid + t;
    p.inertia = r * inertia * r.transpose();
    return p;
  }
};

/// Principal moments and axes of an inertia tensor.
struct PrincipalFrame {
  Vec3 moments = Vec3::Zero();  ///< I₁ ≤ I₂ ≤ I₃ [kg·m²]
  Mat3 axes = Mat3::Identity(); ///< columns: unit principal axes; right-handed (det = +1)
  /// The rotation that carries principal (body) coordinates into the input frame: axes = R(q).
  Quat orientation() const { return Quat(axes).normalized(); }
};

/// Diagonalises a symmetric inertia tensor. Each axis is signed so that its largest component is
/// positive and the third is flipped if needed to make the frame right-handed, so the same
/// tensor always gives the same frame. Degenerate moments (a sphere, a cube) leave the axes of
/// the degenerate subspace arbitrary but orthonormal.
inline PrincipalFrame principal_frame(const Mat3& inertia) {
  const Mat3 sym = 0.5 * (inertia + inertia.transpose());
  Eigen::SelfAdjointEigenSolver<Mat3> solver(sym);
  if (solver.info() != Eigen::Success) throw SimulationError("principal_frame: eigen decomposition failed");
  PrincipalFrame f;
  f.moments = solver.eigenvalues();
  f.axes = solver.eigenvectors();
  for (int k = 0; k < 3; ++k) {
    Eigen::Index i = 0;
    f.axes.col(k).cwiseAbs().maxCoeff(&i);
    if (f.axes(i, k) < 0) f.axes.col(k) = -f.axes.col(k);
  }
  if (f.axes.determinant() < 0) f.axes.col(2) = -f.axes.col(2);
  return f;
}

}  // namespace sfrcdem::specimen
