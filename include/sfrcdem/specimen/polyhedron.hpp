#pragma once
// A closed, outward-oriented triangulated surface (a solid polyhedron): exact mass properties,
// point-in-polyhedron and signed distance.
//
// Mass properties: the divergence theorem turns each volume integral ∫ x^a y^b z^c dV (a+b+c ≤ 2)
// into a sum over triangles of polynomials in the vertex coordinates, exact for a flat-faced
// solid (Mirtich 1996, "Fast and accurate computation of polyhedral mass properties", J. Graph.
// Tools 1(2):31–50, in the simplified form of Eberly 2002, "Polyhedral mass properties
// (revisited)", Geometric Tools). Per triangle (p₀, p₁, p₂), d = (p₁ − p₀) × (p₂ − p₀):
//   ∫1 = Σ d_x f₁(x)/6,   ∫x = Σ d_x f₂(x)/24,   ∫x² = Σ d_x f₃(x)/60,
//   ∫xy = Σ d_x (y₀g₀(x) + y₁g₁(x) + y₂g₂(x))/120   (and cyclic),
// f₁(w) = w₀+w₁+w₂, f₂ = w₀² + w₀w₁ + w₁² + w₂f₁, f₃ = w₀³ + w₀²w₁ + w₀w₁² + w₁³ + w₂f₂,
// gᵢ = f₂ + wᵢ(f₁ + wᵢ). The coordinates are taken relative to the vertex mean first, so a body
// far from the origin loses no digits to cancellation. I about the centroid follows from the
// second moments by the parallel-axis theorem.
//
// Inside test: the generalised winding number w(p) = Σ Ωᵢ(p)/4π, with the solid angle of each
// triangle from Van Oosterom & Strackee (1983), IEEE Trans. Biomed. Eng. 30(2):125–126:
//   tan(Ω/2) = a·(b × c) / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|),  a, b, c = vertices − p;
// w = 1 inside, 0 outside, for any closed surface. A convex polyhedron (detected at
// construction) uses its face planes instead: inside iff max_f(n_f·p − d_f) ≤ 0, and for an
// inside point that maximum is the exact signed distance (the nearest boundary point lies on the
// nearest face plane). Elsewhere the distance is the minimum over triangles of the point–triangle
// distance (Ericson 2005, Real-Time Collision Detection, §5.1.5).
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/specimen/mass_properties.hpp"

namespace sfrcdem::specimen {

namespace polyhedron_detail {

/// Closest point to p on triangle (a, b, c) (Ericson §5.1.5, Voronoi regions of the triangle).
inline Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

inline void subexpressions(double w0, double w1, double w2, double& f1, double& f2, double& f3, double& g0,
                           double& g1, double& g2) {
  const double t0 = w0 + w1;
  f1 = t0 + w2;
  const double t1 = w0 * w0;
  const double t2 = t1 + w1 * t0;
  f2 = t2 + w2 * f1;
  f3 = w0 * t1 + w1 * t2 + w2 * f2;
  g0 = f2 + w0 * (f1 + w0);
  g1 = f2 + w1 * (f1 + w1);
  g2 = f2 + w2 * (f1 + w2);
}

}  // namespace polyhedron_detail

class Polyhedron {
 public:
  using Face = std::array<int, 3>;  ///< vertex indices, counter-clockwise seen from outside

  /// Validates that `faces` close an outward-oriented 2-manifold over `vertices` (every edge
  /// shared by exactly two faces, in opposite directions, positive enclosed volume) and throws
  /// InputError naming `<context>vertices[i]` or `<context>faces[i]` otherwise.
  Polyhedron(std::vector<Vec3> vertices, std::vector<Face> faces, std::string_view context = "")
      : vertices_(std::move(vertices)), faces_(std::move(faces)) {
    validate_topology(std::string(context));
    compute_planes();
    compute_mass_properties();
    if (!(unit_.volume > 0)) {
      throw InputError(std::string(context) + "faces must be oriented outward (counter-clockwise seen from "
                       "outside) and enclose a volume, got signed volume " + detail::format_value(unit_.volume));
    }
    compute_convexity();
  }

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Face>& faces() const { return faces_; }
  std::size_t vertex_count() const { return vertices_.size(); }
  std::size_t face_count() const { return faces_.size(); }
  std::size_t edge_count() const { return 3 * faces_.size() / 2; }  // closed triangulation
  /// Unit outward normal of face f (zero for a degenerate, zero-area face).
  const Vec3& face_normal(std::size_t f) const { return normals_[f]; }
  /// Plane offset d_f of face f: the plane is n_f·x = d_f (+∞ for a zero-area face).
  double face_offset(std::size_t f) const { return offsets_[f]; }

  double volume() const { return unit_.volume; }  ///< V [m³]
  const Vec3& centroid() const { return unit_.centroid; }
  double surface_area() const { return area_; }  ///< A [m²]
  /// Mass, centroid and inertia tensor about the centroid at density `density` [kg/m³].
  MassProperties mass_properties(double density = 1.0) const { return unit_.with_density(density); }
  /// Every vertex on or below every face plane (within 1e-9 of the diameter).
  bool is_convex() const { return convex_; }

  Eigen::AlignedBox3d bounding_box() const {
    Eigen::AlignedBox3d box;
    for (const Vec3& v : vertices_) box.extend(v);
    return box;
  }
  /// max − min of the vertices' projections on the (unit) direction.
  double extent_along(const Vec3& direction) const {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec3& v : vertices_) {
      const double s = v.dot(direction);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    return hi - lo;
  }

  /// Generalised winding number: 1 inside, 0 outside, ½ on a face.
  double winding_number(const Vec3& p) const {
    double total = 0.0;
    for (const Face& f : faces_) {
      const Vec3 a = vertices_[f[0]] - p, b = vertices_[f[1]] - p, c = vertices_[f[2]] - p;
      const double la = a.norm(), lb = b.norm(), lc = c.norm();
      const double num = a.dot(b.cross(c));
      const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
      total += 2.0 * std::atan2(num, den);
    }
    return total / (4.0 * std::numbers::pi);
  }

  /// Inside or on the surface.
  bool contains(const Vec3& p) const {
    if (convex_) return max_plane_distance(p) <= 0.0;
    return winding_number(p) > 0.5;
  }

  /// max_f (n_f·p − d_f): ≤ 0 inside a convex polyhedron; the exact signed distance there.
  double max_plane_distance(const Vec3& p) const {
    double s = -std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < faces_.size(); ++f) s = std::max(s, normals_[f].dot(p) - offsets_[f]);
    return s;
  }

  /// Unsigned distance from p to the surface [m].
  double distance_to_surface(const Vec3& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Face& f : faces_) {
      const Vec3 q = polyhedron_detail::closest_point_on_triangle(p, vertices_[f[0]], vertices_[f[1]], vertices_[f[2]]);
      best = std::min(best, (q - p).squaredNorm());
    }
    return std::sqrt(best);
  }

  /// Signed distance to the surface [m]: negative inside, positive outside.
  double signed_distance(const Vec3& p) const {
    if (convex_) {
      const double s = max_plane_distance(p);
      if (s <= 0.0) return s;
      return distance_to_surface(p);
    }
    const double d = distance_to_surface(p);
    return winding_number(p) > 0.5 ? -d : d;
  }

  /// The image under x ↦ translation + R(rotation)·(scale·x).
  Polyhedron transformed(double scale, const Quat& rotation = Quat::Identity(),
                         const Vec3& translation = Vec3::Zero()) const {
    require_positive("scale", scale);
    const Mat3 r = rotation.normalized().toRotationMatrix();
    std::vector<Vec3> v;
    v.reserve(vertices_.size());
    for (const Vec3& x : vertices_) v.push_back(translation + r * (scale * x));
    return Polyhedron(std::move(v), faces_);
  }

 private:
  void validate_topology(const std::string& c) {
    if (vertices_.size() < 4) {
      throw InputError(c + "vertices must hold at least 4 points, got " + std::to_string(vertices_.size()));
    }
    if (faces_.size() < 4) throw InputError(c + "faces must hold at least 4 triangles, got " + std::to_string(faces_.size()));
    for (std::size_t i = 0; i < vertices_.size(); ++i) {
      const std::string where = c + "vertices[" + std::to_string(i) + "]";
      for (int k = 0; k < 3; ++k) require_finite(where, vertices_[i][k]);
    }
    const int n = static_cast<int>(vertices_.size());
    // Each directed edge (a, b) once; its twin (b, a) must also be present.
    std::map<std::pair<int, int>, std::size_t> directed;
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      const Face& t = faces_[f];
      const std::string where = c + "faces[" + std::to_string(f) + "]";
      for (int k = 0; k < 3; ++k) {
        require(t[k] >= 0 && t[k] < n, where, "vertex indices in [0, vertex count)", t[k]);
      }
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        throw InputError(where + " must name three distinct vertices");
      }
      for (int k = 0; k < 3; ++k) {
        const auto [it, inserted] = directed.emplace(std::pair{t[k], t[(k + 1) % 3]}, f);
        if (!inserted) {
          throw InputError(where + " repeats the directed edge (" + std::to_string(t[k]) + ", " +
                           std::to_string(t[(k + 1) % 3]) + ") of faces[" + std::to_string(it->second) +
                           "]: orientation inconsistent or surface not manifold");
        }
      }
    }
    for (const auto& [edge, f] : directed) {
      if (!directed.count({edge.second, edge.first})) {
        throw InputError(c + "faces[" + std::to_string(f) + "] has the edge (" + std::to_string(edge.first) + ", " +
                         std::to_string(edge.second) + ") that no face shares: the surface is not closed");
      }
    }
  }

  void compute_planes() {
    normals_.resize(faces_.size());
    offsets_.resize(faces_.size());
    area_ = 0.0;
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      const Vec3& a = vertices_[faces_[f][0]];
      const Vec3& b = vertices_[faces_[f][1]];
      const Vec3& c = vertices_[faces_[f][2]];
      const Vec3 cross = (b - a).cross(c - a);
      const double twice_area = cross.norm();
      area_ += 0.5 * twice_area;
      normals_[f] = twice_area > 0 ? Vec3(cross / twice_area) : Vec3::Zero();
      // A zero-area face has no plane; +∞ keeps it out of every max over planes.
      offsets_[f] = twice_area > 0 ? normals_[f].dot((a + b + c) / 3.0) : std::numeric_limits<double>::infinity();
    }
  }

  void compute_mass_properties() {
    using polyhedron_detail::subexpressions;
    Vec3 origin = Vec3::Zero();
    for (const Vec3& v : vertices_) origin += v;
    origin /= static_cast<double>(vertices_.size());
    double in[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};  // ∫1, ∫x, ∫y, ∫z, ∫x², ∫y², ∫z², ∫xy, ∫yz, ∫zx
    for (const Face& t : faces_) {
      const Vec3 p0 = vertices_[t[0]] - origin, p1 = vertices_[t[1]] - origin, p2 = vertices_[t[2]] - origin;
      const Vec3 d = (p1 - p0).cross(p2 - p0);
      double f1x, f2x, f3x, g0x, g1x, g2x, f1y, f2y, f3y, g0y, g1y, g2y, f1z, f2z, f3z, g0z, g1z, g2z;
      subexpressions(p0.x(), p1.x(), p2.x(), f1x, f2x, f3x, g0x, g1x, g2x);
      subexpressions(p0.y(), p1.y(), p2.y(), f1y, f2y, f3y, g0y, g1y, g2y);
      subexpressions(p0.z(), p1.z(), p2.z(), f1z, f2z, f3z, g0z, g1z, g2z);
      in[0] += d.x() * f1x;
      in[1] += d.x() * f2x;
      in[2] += d.y() * f2y;
      in[3] += d.z() * f2z;
      in[4] += d.x() * f3x;
      in[5] += d.y() * f3y;
      in[6] += d.z() * f3z;
      in[7] += d.x() * (p0.y() * g0x + p1.y() * g1x + p2.y() * g2x);
      in[8] += d.y() * (p0.z() * g0y + p1.z() * g1y + p2.z() * g2y);
      in[9] += d.z() * (p0.x() * g0z + p1.x() * g1z + p2.x() * g2z);
    }
    constexpr double mult[10] = {1.0 / 6,  1.0 / 24, 1.0 / 24, 1.0 / 24,  1.0 / 60,
                                 1.0 / 60, 1.0 / 60, 1.0 / 120, 1.0 / 120, 1.0 / 120};
    for (int i = 0; i < 10; ++i) in[i] *= mult[i];
    const double v = in[0];
    unit_.volume = v;
    unit_.mass = v;
    if (!(v > 0)) return;
    const Vec3 cm(in[1] / v, in[2] / v, in[3] / v);
    // Second moments about the centroid (parallel-axis shift from `origin`).
    const double xx = in[4] - v * cm.x() * cm.x(), yy = in[5] - v * cm.y() * cm.y(), zz = in[6] - v * cm.z() * cm.z();
    const double xy = in[7] - v * cm.x() * cm.y(), yz = in[8] - v * cm.y() * cm.z(), zx = in[9] - v * cm.z() * cm.x();
    Mat3 inertia;
    inertia << yy + zz, -xy, -zx,
               -xy, zz + xx, -yz,
               -zx, -yz, xx + yy;
    unit_.inertia = inertia;
    unit_.centroid = cm + origin;
  }

  void compute_convexity() {
    const double tol = 1e-9 * bounding_box().diagonal().norm();
    convex_ = true;
    for (std::size_t f = 0; f < faces_.size() && convex_; ++f) {
      if (normals_[f].isZero()) continue;
      for (const Vec3& v : vertices_) {
        if (normals_[f].dot(v) - offsets_[f] > tol) {
          convex_ = false;
          break;
        }
      }
    }
  }

  std::vector<Vec3> vertices_;
  std::vector<Face> faces_;
  std::vector<Vec3> normals_;
  std::vector<double> offsets_;
  double area_ = 0.0;
  MassProperties unit_;  ///< at unit density: mass = volume
  bool convex_ = false;
};

}  // namespace sfrcdem::specimen
