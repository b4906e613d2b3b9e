#pragma once
// The separating-axis test between convex polyhedra (builder.hpp, step 1): how the builder keeps
// placed aggregates at least min_gap apart, and how its report measures their penetration. Only
// projections on candidate axes, so no distance or hull computation per pair.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/specimen/polyhedron.hpp"

namespace sfrcdem::specimen::builder_detail {

/// What the separating-axis test needs of a convex polyhedron: vertices, distinct face normals
/// (with plane offsets) and distinct edge directions.
struct ConvexShape {
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals;
  std::vector<double> offsets;  ///< n·x = d on each face plane
  std::vector<Vec3> edges;      ///< unit edge directions
  Vec3 center = Vec3::Zero();   ///< the polyhedron centroid
  double bounding_radius = 0.0; ///< max |v − center|

  /// max_f (n_f·x − d_f): the exact signed distance inside, a lower bound of it outside.
  double max_plane_distance(const Vec3& x) const {
    double s = -std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < normals.size(); ++f) s = std::max(s, normals[f].dot(x) - offsets[f]);
    return s;
  }
};

/// The SAT data of a (unit) polyhedron: coplanar triangles give one normal, each edge one direction.
inline ConvexShape convex_shape(const Polyhedron& p) {
  ConvexShape s;
  s.vertices = p.vertices();
  s.center = p.centroid();
  for (const Vec3& v : s.vertices) s.bounding_radius = std::max(s.bounding_radius, (v - s.center).norm());
  auto parallel = [](const std::vector<Vec3>& list, const Vec3& d, bool sign_matters) {
    for (const Vec3& e : list) {
      const double c = e.dot(d);
      if ((sign_matters ? c : std::abs(c)) > 1.0 - 1e-10) return true;
    }
    return false;
  };
  for (std::size_t f = 0; f < p.face_count(); ++f) {
    const Vec3& n = p.face_normal(f);
    if (n.squaredNorm() == 0.0 || parallel(s.normals, n, true)) continue;
    s.normals.push_back(n);
    s.offsets.push_back(p.face_offset(f));
  }
  for (const auto& f : p.faces())
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      if (a > b) continue;  // each edge once (it appears in two faces, opposite directions)
      const Vec3 d = (s.vertices[b] - s.vertices[a]).normalized();
      if (!parallel(s.edges, d, false)) s.edges.push_back(d);
    }
  return s;
}

/// The shape under x ↦ p + q·(D·x).
inline ConvexShape transformed(const ConvexShape& u, double scale, const Quat& q, const Vec3& p) {
  ConvexShape s;
  const Mat3 r = q.toRotationMatrix();
  s.vertices.reserve(u.vertices.size());
  for (const Vec3& v : u.vertices) s.vertices.push_back(p + r * (scale * v));
  s.normals.reserve(u.normals.size());
  s.offsets.reserve(u.normals.size());
  for (std::size_t f = 0; f < u.normals.size(); ++f) {
    const Vec3 n = r * u.normals[f];
    s.normals.push_back(n);
    s.offsets.push_back(scale * u.offsets[f] + n.dot(p));
  }
  s.edges.reserve(u.edges.size());
  for (const Vec3& e : u.edges) s.edges.push_back(r * e);
  s.center = p + r * (scale * u.center);
  s.bounding_radius = scale * u.bounding_radius;
  return s;
}

/// Gap between the projections of a and b on `axis` (unit): > 0 separated by that much.
inline double axis_gap(const ConvexShape& a, const ConvexShape& b, const Vec3& axis) {
  double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo, b_lo = a_lo, b_hi = -a_lo;
  for (const Vec3& v : a.vertices) {
    const double t = v.dot(axis);
    a_lo = std::min(a_lo, t), a_hi = std::max(a_hi, t);
  }
  for (const Vec3& v : b.vertices) {
    const double t = v.dot(axis);
    b_lo = std::min(b_lo, t), b_hi = std::max(b_hi, t);
  }
  return std::max(b_lo - a_hi, a_lo - b_hi);
}

/// Calls f(axis) for the separating-axis candidates of two convex polyhedra, cheapest first,
/// until f returns true: the centre line, the face normals of both, the edge–edge cross products.
template <class F>
bool for_each_axis(const ConvexShape& a, const ConvexShape& b, F&& f) {
  const Vec3 d = b.center - a.center;
  if (d.norm() > 0 && f(d.normalized().eval())) return true;
  for (const Vec3& n : a.normals)
    if (f(n)) return true;
  for (const Vec3& n : b.normals)
    if (f(n)) return true;
  for (const Vec3& ea : a.edges)
    for (const Vec3& eb : b.edges) {
      const Vec3 c = ea.cross(eb);
      const double len = c.norm();
      if (len > 1e-9 && f((c / len).eval())) return true;
    }
  return false;
}

/// True if some candidate axis separates a and b by at least `gap` (so their distance is ≥ gap).
inline bool separated(const ConvexShape& a, const ConvexShape& b, double gap) {
  if ((b.center - a.center).norm() >= a.bounding_radius + b.bounding_radius + gap) return true;
  return for_each_axis(a, b, [&](const Vec3& n) { return axis_gap(a, b, n) >= gap; });
}

/// Max over the candidate axes of the projection gap: > 0 the polyhedra are apart (a lower bound
/// of their distance); ≤ 0 they intersect and −value is the penetration depth (for convex
/// polyhedra the minimal overlap over these axes is exact).
inline double separation(const ConvexShape& a, const ConvexShape& b) {
  double best = -std::numeric_limits<double>::infinity();
  for_each_axis(a, b, [&](const Vec3& n) {
    best = std::max(best, axis_gap(a, b, n));
    return false;
  });
  return best;
}

}  // namespace sfrcdem::specimen::builder_detail
