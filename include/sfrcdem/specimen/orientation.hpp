#pragma once
// Exact orientation of four points: on which side of the plane through a, b, c lies d.
//
// The convex hull decides visibility with this predicate, so its combinatorics are those of
// the exact hull of the vertices it keeps and can never become inconsistent (a face seen and
// its neighbour not seen across a "crease" that floating point invented). Method: Shewchuk
// (1997), "Adaptive precision floating-point arithmetic and fast robust geometric predicates",
// Discrete Comput. Geom. 18:305–363 — a floating-point evaluation with his a-priori error bound
// (stage A); only when the result is within the bound is the determinant evaluated exactly with
// floating-point expansions (two_sum, two_product via fma, grow/scale expansion with zero
// elimination). The exact stage allocates; it runs only for (nearly) coplanar quadruples.
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "sfrcdem/core/vec.hpp"

namespace sfrcdem::specimen {

namespace orientation_detail {

/// A nonoverlapping expansion: components in increasing magnitude, their sum is the value.
using Expansion = std::vector<double>;

inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  y = (a - av) + (b - bv);
}

inline void fast_two_sum(double a, double b, double& x, double& y) {  // needs |a| ≥ |b|
  x = a + b;
  y = b - (x - a);
}

inline void two_product(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);  // fma rounds once, so this is the exact error of the product
}

inline Expansion from_difference(double a, double b) {  // exact a − b
  const double x = a - b;
  const double bv = a - x;
  const double av = x + bv;
  const double y = (a - av) + (bv - b);
  Expansion e;
  if (y != 0.0) e.push_back(y);
  e.push_back(x);
  return e;
}

/// e + b (Shewchuk's grow_expansion_zeroelim).
inline Expansion grow(const Expansion& e, double b) {
  Expansion h;
  h.reserve(e.size() + 1);
  double q = b;
  for (double ei : e) {
    double s, t;
    two_sum(q, ei, s, t);
    if (t != 0.0) h.push_back(t);
    q = s;
  }
  if (q != 0.0 || h.empty()) h.push_back(q);
  return h;
}

inline Expansion add(const Expansion& e, const Expansion& f) {
  Expansion h = e;
  for (double fi : f) h = grow(h, fi);
  return h;
}

inline Expansion negate(Expansion e) {
  for (double& x : e) x = -x;
  return e;
}

/// e·b (Shewchuk's scale_expansion_zeroelim).
inline Expansion scale(const Expansion& e, double b) {
  Expansion h;
  h.reserve(2 * e.size());
  double q, t;
  two_product(e[0], b, q, t);
  if (t != 0.0) h.push_back(t);
  for (std::size_t i = 1; i < e.size(); ++i) {
    double p1, p0, sum;
    two_product(e[i], b, p1, p0);
    two_sum(q, p0, sum, t);
    if (t != 0.0) h.push_back(t);
    fast_two_sum(p1, sum, q, t);
    if (t != 0.0) h.push_back(t);
  }
  if (q != 0.0 || h.empty()) h.push_back(q);
  return h;
}

inline Expansion multiply(const Expansion& e, const Expansion& f) {
  Expansion h{0.0};
  for (double fi : f) h = add(h, scale(e, fi));
  return h;
}

inline int sign(const Expansion& e) {
  const double top = e.back();  // largest component decides the sign of a nonoverlapping sum
  return (top > 0) - (top < 0);
}

/// Exact sign of Shewchuk's orient3d(a, b, c, d) = det[a−d; b−d; c−d].
inline int orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Expansion adx = from_difference(a.x(), d.x()), ady = from_difference(a.y(), d.y()),
                  adz = from_difference(a.z(), d.z());
  const Expansion bdx = from_difference(b.x(), d.x()), bdy = from_difference(b.y(), d.y()),
                  bdz = from_difference(b.z(), d.z());
  const Expansion cdx = from_difference(c.x(), d.x()), cdy = from_difference(c.y(), d.y()),
                  cdz = from_difference(c.z(), d.z());
  const Expansion bc = add(multiply(bdx, cdy), negate(multiply(cdx, bdy)));
  const Expansion ca = add(multiply(cdx, ady), negate(multiply(adx, cdy)));
  const Expansion ab = add(multiply(adx, bdy), negate(multiply(bdx, ady)));
  return sign(add(add(multiply(adz, bc), multiply(bdz, ca)), multiply(cdz, ab)));
}

}  // namespace orientation_detail

/// +1 if d lies on the side of the plane (a, b, c) into which (b − a) × (c − a) points
/// ("above" a counter-clockwise triangle), −1 below, 0 exactly coplanar. Exact for all inputs
/// (finite doubles, no overflow).
inline int orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double adx = a.x() - d.x(), bdx = b.x() - d.x(), cdx = c.x() - d.x();
  const double ady = a.y() - d.y(), bdy = b.y() - d.y(), cdy = c.y() - d.y();
  const double adz = a.z() - d.z(), bdz = b.z() - d.z(), cdz = c.z() - d.z();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * std::abs(adz) +
                           (std::abs(cdxady) + std::abs(adxcdy)) * std::abs(bdz) +
                           (std::abs(adxbdy) + std::abs(bdxady)) * std::abs(cdz);
  constexpr double eps = std::numeric_limits<double>::epsilon() / 2;  // 2⁻⁵³, Shewchuk's ε
  constexpr double bound_a = (7.0 + 56.0 * eps) * eps;                 // o3derrboundA
  const double bound = bound_a * permanent;
  // Shewchuk's det is positive when d is *below*; we report the opposite convention.
  if (det > bound) return -1;
  if (-det > bound) return +1;
  return -orientation_detail::orient3d_exact(a, b, c, d);
}

}  // namespace sfrcdem::specimen
