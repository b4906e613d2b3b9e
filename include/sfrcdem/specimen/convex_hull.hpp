#pragma once
// Convex hull of a 3-D point set: a triangulated, outward-oriented closed surface.
//
// Method: Quickhull (Barber, Dobkin & Huhdanpaa 1996, "The Quickhull algorithm for convex
// hulls", ACM TOMS 22(4):469–483). Start from a tetrahedron of extreme points; give every
// other point to a face it lies above ("outside set"); repeatedly take the farthest point of a
// face (the eye), find the faces it sees, replace them by a cone of new faces from the horizon
// to the eye, and hand the orphaned points to the new faces.
//
// Robustness, in two separate decisions:
//   • Which points become vertices: a point is outside a face only if it lies more than ε above
//     the face plane, ε = max(relative_tolerance·ℓ, 64·u·(max|x| + max|y| + max|z|)), ℓ the
//     bounding-box diagonal, u the unit round-off. So points within ε of the hull (coplanar with a
//     face, near-duplicates of a vertex, on an edge) never become vertices, and no sliver faces
//     of size ~ε appear.
//   • Which faces the eye sees: the exact orientation predicate (orientation.hpp). Visibility is
//     then that of the exact hull of the chosen vertices, so the visible region is always a
//     topological disc with one simple horizon loop, and the result is exactly convex with
//     respect to its own vertices — no face merging or repair needed.
// Processing order can still leave a vertex that is not extreme (a point on an edge taken before
// the edge's ends). A clean-up pass groups adjacent triangles that are coplanar within ε; a
// true vertex of a polytope touches at least three facets, so vertices touching fewer are
// dropped and the hull recomputed; the smaller hull is kept only if every input point stays
// within ε of it (dropping a near-coplanar vertex can move a facet inwards by up to ε).
//
// Result: V − E + F = 2 with E = 3F/2; every input point lies within ε of the hull
// (max over face planes of n·p − d ≤ ε) — a discarded point was within ε of the faces that
// replaced its own, which the tests confirm over thousands of random, coplanar, duplicated and
// near-flat sets.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <numeric>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/specimen/orientation.hpp"
#include "sfrcdem/specimen/polyhedron.hpp"

namespace sfrcdem::specimen {

struct ConvexHullOptions {
  /// ε/ℓ [-]: points within ε = ℓ·relative_tolerance of the hull (ℓ: bounding-box diagonal)
  /// are treated as on or inside it.
  double relative_tolerance = 1e-10;

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    return std::tuple{field("relative_tolerance", &ConvexHullOptions::relative_tolerance, Bound::non_negative, "-")};
  }
  void validate(std::string_view context = "") const {
    detail::check_fields(*this, context);
    require(relative_tolerance < 1e-2, std::string(context) + "relative_tolerance", "< 0.01", relative_tolerance);
  }
};

namespace hull_detail {

struct Plane {
  Vec3 normal;
  double offset;
};

/// Plane of triangle (a, b, c), normal along (b − a) × (c − a). The cross product is taken of
/// the two shorter edges, which loses the fewest digits for a thin triangle.
inline Plane plane_of(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e0 = b - a, e1 = c - b, e2 = a - c;
  const double l0 = e0.squaredNorm(), l1 = e1.squaredNorm(), l2 = e2.squaredNorm();
  Vec3 n;
  if (l0 >= l1 && l0 >= l2) n = e1.cross(e2);
  else if (l1 >= l0 && l1 >= l2) n = e2.cross(e0);
  else n = e0.cross(e1);
  const double len = n.norm();
  n = len > 0 ? Vec3(n / len) : Vec3::Zero();
  return {n, n.dot((a + b + c) / 3.0)};
}

struct OutsidePoint {
  int index;
  double distance;
};

/// Triangles and, for each, the triangle across edge (v[k], v[k+1]).
struct HullMesh {
  std::vector<std::array<int, 3>> faces;
  std::vector<std::array<int, 3>> adjacency;
};

struct Face {
  std::array<int, 3> v;
  std::array<int, 3> adj{-1, -1, -1};  ///< face across edge (v[k], v[k+1])
  Plane plane;
  std::vector<OutsidePoint> outside;
  bool alive = true;
};

class Quickhull {
 public:
  Quickhull(std::span<const Vec3> points, double eps)
      : p_(points), eps_(eps), next_of_(points.size(), -1) {}

  /// Hull faces (indices into the point span) of the points `candidates`, with their adjacency.
  HullMesh run(const std::vector<int>& candidates) {
    faces_.clear();
    stamp_.clear();
    pending_ = nullptr;  // the simplex's four faces are queued below
    initial_simplex(candidates);
    std::vector<int> pending;
    for (int f = 0; f < 4; ++f) pending.push_back(f);
    pending_ = &pending;  // a face that gains its first outside point is queued by assign()
    std::vector<int> visible, new_faces;
    std::vector<std::tuple<int, int, int, int>> horizon;  // from, to, outer face, outer edge
    std::vector<OutsidePoint> orphans;
    while (!pending.empty()) {
      const int f0 = pending.back();
      pending.pop_back();
      if (!faces_[f0].alive || faces_[f0].outside.empty()) continue;
      // The eye: the farthest outside point (the first assigned among equals).
      auto& out = faces_[f0].outside;
      std::size_t best = 0;
      for (std::size_t k = 1; k < out.size(); ++k)
        if (out[k].distance > out[best].distance) best = k;
      const int eye = out[best].index;
      if (!sees(f0, eye)) {  // floating point said "above by > ε", exactness says no: treat as on
        out.erase(out.begin() + static_cast<std::ptrdiff_t>(best));
        pending.push_back(f0);
        continue;
      }
      find_visible(f0, eye, visible);
      horizon.clear();
      for (int f : visible) {
        for (int k = 0; k < 3; ++k) {
          const int g = faces_[f].adj[k];
          if (stamp_[g] == seen_) continue;
          const int from = faces_[f].v[k], to = faces_[f].v[(k + 1) % 3];
          int back = 0;
          while (faces_[g].adj[back] != f || faces_[g].v[back] != to) ++back;
          horizon.emplace_back(from, to, g, back);
        }
      }
      order_horizon(horizon);
      orphans.clear();
      for (int f : visible) {
        for (const OutsidePoint& o : faces_[f].outside)
          if (o.index != eye) orphans.push_back(o);
        faces_[f].outside.clear();
        faces_[f].outside.shrink_to_fit();
        faces_[f].alive = false;
      }
      new_faces.clear();
      const int first = static_cast<int>(faces_.size());
      const int m = static_cast<int>(horizon.size());
      for (int j = 0; j < m; ++j) {
        const auto [from, to, g, back] = horizon[j];
        Face face;
        face.v = {from, to, eye};
        face.plane = plane_of(p_[from], p_[to], p_[eye]);
        face.adj = {g, first + (j + 1) % m, first + (j + m - 1) % m};
        faces_[g].adj[back] = first + j;
        faces_.push_back(std::move(face));
        stamp_.push_back(0);
        new_faces.push_back(first + j);
      }
      for (const OutsidePoint& o : orphans) assign(o.index, new_faces);
    }
    pending_ = nullptr;
    HullMesh result;
    std::vector<int> compact(faces_.size(), -1);
    for (std::size_t f = 0; f < faces_.size(); ++f)
      if (faces_[f].alive) {
        compact[f] = static_cast<int>(result.faces.size());
        result.faces.push_back(faces_[f].v);
      }
    for (const Face& f : faces_)
      if (f.alive) result.adjacency.push_back({compact[f.adj[0]], compact[f.adj[1]], compact[f.adj[2]]});
    return result;
  }

 private:
  bool sees(int f, int point) const {
    const auto& v = faces_[f].v;
    return orientation(p_[v[0]], p_[v[1]], p_[v[2]], p_[point]) > 0;
  }

  double distance(int f, int point) const {
    return faces_[f].plane.normal.dot(p_[point]) - faces_[f].plane.offset;
  }

  /// Gives the point to the face among `faces` it lies farthest above, if by more than ε.
  bool assign(int point, const std::vector<int>& faces) {
    int best = -1;
    double best_distance = eps_;
    for (int f : faces) {
      const double d = distance(f, point);
      if (d > best_distance) {
        best_distance = d;
        best = f;
      }
    }
    if (best < 0) return false;
    const bool was_empty = faces_[best].outside.empty();
    faces_[best].outside.push_back({point, best_distance});
    if (was_empty && pending_ != nullptr) pending_->push_back(best);
    return true;
  }

  /// Faces the eye sees, by breadth-first search from f0 over faces that see it (they are connected).
  void find_visible(int f0, int eye, std::vector<int>& visible) {
    seen_ = round_ + 1;  // stamp_[f] == seen_: visible in this round
    const int checked = round_ + 2;  // examined and not visible
    round_ += 2;
    visible.clear();
    visible.push_back(f0);
    stamp_[f0] = seen_;
    for (std::size_t i = 0; i < visible.size(); ++i) {
      for (int g : faces_[visible[i]].adj) {
        if (stamp_[g] == seen_ || stamp_[g] == checked) continue;
        if (sees(g, eye)) {
          stamp_[g] = seen_;
          visible.push_back(g);
        } else {
          stamp_[g] = checked;
        }
      }
    }
  }

  /// Puts the horizon edges head to tail. With exact visibility the visible faces form a disc,
  /// so the horizon is one simple loop; anything else is a bug, not an input problem.
  void order_horizon(std::vector<std::tuple<int, int, int, int>>& horizon) {
    for (std::size_t e = 0; e < horizon.size(); ++e) {
      const int from = std::get<0>(horizon[e]);
      if (next_of_[from] != -1) throw std::logic_error("convex hull: horizon vertex repeated (internal error)");
      next_of_[from] = static_cast<int>(e);
    }
    std::vector<std::tuple<int, int, int, int>> loop;
    loop.reserve(horizon.size());
    int e = 0;
    for (std::size_t count = 0; count < horizon.size(); ++count) {
      loop.push_back(horizon[e]);
      const int to = std::get<1>(horizon[e]);
      e = next_of_[to];
      if (e < 0) break;
    }
    for (const auto& h : horizon) next_of_[std::get<0>(h)] = -1;
    if (loop.size() != horizon.size() || std::get<1>(loop.back()) != std::get<0>(loop.front())) {
      throw std::logic_error("convex hull: horizon is not a simple loop (internal error)");
    }
    horizon.swap(loop);
  }

  void initial_simplex(const std::vector<int>& candidates) {
    // Extremes along the axes, then the farthest pair, the farthest from their line, the
    // farthest from their plane.
    std::array<int, 6> ext;
    ext.fill(candidates.front());
    for (int i : candidates) {
      for (int k = 0; k < 3; ++k) {
        if (p_[i][k] < p_[ext[2 * k]][k]) ext[2 * k] = i;
        if (p_[i][k] > p_[ext[2 * k + 1]][k]) ext[2 * k + 1] = i;
      }
    }
    int i0 = ext[0], i1 = ext[1];
    double best = -1;
    for (int a = 0; a < 6; ++a)
      for (int b = a + 1; b < 6; ++b) {
        const double d = (p_[ext[a]] - p_[ext[b]]).squaredNorm();
        if (d > best) {
          best = d;
          i0 = ext[a];
          i1 = ext[b];
        }
      }
    if (std::sqrt(best) <= eps_) throw_degenerate("coincident");
    const Vec3 axis = (p_[i1] - p_[i0]).normalized();
    int i2 = -1;
    best = eps_;
    for (int i : candidates) {
      const Vec3 r = p_[i] - p_[i0];
      const double d = (r - axis * axis.dot(r)).norm();
      if (d > best) {
        best = d;
        i2 = i;
      }
    }
    if (i2 < 0) throw_degenerate("collinear");
    const Plane base = plane_of(p_[i0], p_[i1], p_[i2]);
    int i3 = -1;
    best = eps_;
    for (int i : candidates) {
      const double d = std::abs(base.normal.dot(p_[i]) - base.offset);
      if (d > best) {
        best = d;
        i3 = i;
      }
    }
    if (i3 < 0 || orientation(p_[i0], p_[i1], p_[i2], p_[i3]) == 0) throw_degenerate("coplanar");
    if (orientation(p_[i0], p_[i1], p_[i2], p_[i3]) > 0) std::swap(i1, i2);  // i3 below (i0, i1, i2)
    // Outward faces of the tetrahedron with i3 below (i0, i1, i2).
    const std::array<std::array<int, 3>, 4> tet = {{{i0, i1, i2}, {i0, i3, i1}, {i1, i3, i2}, {i2, i3, i0}}};
    for (const auto& t : tet) {
      Face face;
      face.v = t;
      face.plane = plane_of(p_[t[0]], p_[t[1]], p_[t[2]]);
      faces_.push_back(std::move(face));
      stamp_.push_back(0);
    }
    for (int f = 0; f < 4; ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = faces_[f].v[k], b = faces_[f].v[(k + 1) % 3];
        for (int g = 0; g < 4; ++g)
          for (int l = 0; l < 3; ++l)
            if (faces_[g].v[l] == b && faces_[g].v[(l + 1) % 3] == a) faces_[f].adj[k] = g;
      }
    const std::vector<int> all = {0, 1, 2, 3};
    for (int i : candidates)
      if (i != i0 && i != i1 && i != i2 && i != i3) assign(i, all);
  }

  [[noreturn]] void throw_degenerate(const char* what) const {
    throw InputError(std::string("points must span three dimensions, got all ") + what +
                     " within the tolerance " + detail::format_value(eps_) + " m");
  }

  std::span<const Vec3> p_;
  double eps_;
  std::vector<Face> faces_;
  std::vector<int> stamp_;
  int round_ = 0;
  int seen_ = 0;
  std::vector<int>* pending_ = nullptr;
  std::vector<int> next_of_;
};

/// Union–find root with path halving.
inline int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

/// Hull vertices that touch fewer than three facets once adjacent triangles coplanar within
/// `eps` are grouped: they lie in a facet or on an edge and are not extreme points.
inline std::vector<int> non_extreme_vertices(std::span<const Vec3> p, const HullMesh& mesh, double eps) {
  const auto& faces = mesh.faces;
  const int nf = static_cast<int>(faces.size());
  std::vector<Plane> planes(nf);
  for (int f = 0; f < nf; ++f) planes[f] = plane_of(p[faces[f][0]], p[faces[f][1]], p[faces[f][2]]);
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int g = mesh.adjacency[f][k];
      if (g < f) continue;
      const int opposite_f = faces[f][(k + 2) % 3];
      int opposite_g = faces[g][0];
      for (int v : faces[g])
        if (v != faces[f][k] && v != faces[f][(k + 1) % 3]) opposite_g = v;
      const bool coplanar = std::abs(planes[f].normal.dot(p[opposite_g]) - planes[f].offset) <= eps &&
                            std::abs(planes[g].normal.dot(p[opposite_f]) - planes[g].offset) <= eps;
      if (coplanar) parent[find_root(parent, f)] = find_root(parent, g);
    }
  }
  // (vertex, facet) pairs, sorted, count distinct facets per vertex.
  std::vector<std::pair<int, int>> incidence;
  incidence.reserve(3 * faces.size());
  for (int f = 0; f < nf; ++f)
    for (int v : faces[f]) incidence.emplace_back(v, find_root(parent, f));
  std::sort(incidence.begin(), incidence.end());
  incidence.erase(std::unique(incidence.begin(), incidence.end()), incidence.end());
  std::vector<int> result;
  for (std::size_t i = 0; i < incidence.size();) {
    std::size_t j = i;
    while (j < incidence.size() && incidence[j].first == incidence[i].first) ++j;
    if (j - i < 3) result.push_back(incidence[i].first);
    i = j;
  }
  return result;
}

}  // namespace hull_detail

class ConvexHull {
 public:
  using Face = std::array<int, 3>;

  /// Hull of `points` (at least four, finite, spanning three dimensions within ε); throws
  /// InputError naming `points[i]` or the degeneracy otherwise.
  explicit ConvexHull(std::span<const Vec3> points, const ConvexHullOptions& options = {}) {
    options.validate("convex hull: ");
    if (points.size() < 4) {
      throw InputError("points must hold at least 4 points, got " + std::to_string(points.size()));
    }
    Eigen::AlignedBox3d box;
    Vec3 max_abs = Vec3::Zero();
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string where = "points[" + std::to_string(i) + "]";
      for (int k = 0; k < 3; ++k) require_finite(where, points[i][k]);
      box.extend(points[i]);
      max_abs = max_abs.cwiseMax(points[i].cwiseAbs());
    }
    tolerance_ = std::max(options.relative_tolerance * box.diagonal().norm(),
                          64.0 * std::numeric_limits<double>::epsilon() * max_abs.sum());

    hull_detail::Quickhull quickhull(points, tolerance_);
    std::vector<int> all(points.size());
    std::iota(all.begin(), all.end(), 0);
    hull_detail::HullMesh mesh = quickhull.run(all);
    for (int pass = 0; pass < 4; ++pass) {
      const std::vector<int> drop = hull_detail::non_extreme_vertices(points, mesh, tolerance_);
      if (drop.empty()) break;
      std::vector<int> keep;
      for (const Face& f : mesh.faces) keep.insert(keep.end(), f.begin(), f.end());
      std::sort(keep.begin(), keep.end());
      keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
      std::vector<int> kept;
      std::set_difference(keep.begin(), keep.end(), drop.begin(), drop.end(), std::back_inserter(kept));
      if (kept.size() < 4) break;
      hull_detail::HullMesh candidate;
      try {
        candidate = quickhull.run(kept);
      } catch (const InputError&) {
        break;
      }
      // Accept only if every input point stays within ε of the smaller hull: dropping vertices
      // that were within ε of a facet can move that facet inwards by up to ε.
      std::vector<hull_detail::Plane> planes;
      for (const Face& f : candidate.faces) planes.push_back(hull_detail::plane_of(points[f[0]], points[f[1]], points[f[2]]));
      bool covered = true;
      for (std::size_t i = 0; i < points.size() && covered; ++i)
        for (const auto& pl : planes)
          if (pl.normal.dot(points[i]) - pl.offset > tolerance_) {
            covered = false;
            break;
          }
      if (!covered) break;
      mesh = std::move(candidate);
    }
    const std::vector<Face>& faces = mesh.faces;

    // Vertices in input order; faces re-indexed to them.
    std::vector<int> used;
    for (const Face& f : faces) used.insert(used.end(), f.begin(), f.end());
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    std::vector<int> new_index(points.size(), -1);
    for (std::size_t k = 0; k < used.size(); ++k) {
      new_index[used[k]] = static_cast<int>(k);
      vertices_.push_back(points[used[k]]);
      source_index_.push_back(static_cast<std::size_t>(used[k]));
    }
    for (const Face& f : faces) {
      faces_.push_back({new_index[f[0]], new_index[f[1]], new_index[f[2]]});
      const auto pl = hull_detail::plane_of(points[f[0]], points[f[1]], points[f[2]]);
      normals_.push_back(pl.normal);
      offsets_.push_back(pl.offset);
    }
  }

  const std::vector<Vec3>& vertices() const { return vertices_; }
  /// Triangles, counter-clockwise seen from outside, indexing vertices().
  const std::vector<Face>& faces() const { return faces_; }
  /// Unit outward normals and plane offsets: face f lies in n_f·x = d_f.
  const std::vector<Vec3>& normals() const { return normals_; }
  const std::vector<double>& offsets() const { return offsets_; }
  /// Index in the input of each hull vertex.
  const std::vector<std::size_t>& source_indices() const { return source_index_; }
  /// ε [m]: the thickness within which points count as on the hull.
  double tolerance() const { return tolerance_; }

  std::size_t vertex_count() const { return vertices_.size(); }
  std::size_t face_count() const { return faces_.size(); }
  std::size_t edge_count() const { return 3 * faces_.size() / 2; }

  /// max_f (n_f·p − d_f): the signed distance for points inside, a lower bound outside.
  double max_plane_distance(const Vec3& p) const {
    double s = -std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < faces_.size(); ++f) s = std::max(s, normals_[f].dot(p) - offsets_[f]);
    return s;
  }
  /// Within `tol` [m] of the hull or inside it (default: the hull's own ε).
  bool contains(const Vec3& p, double tol = -1.0) const {
    return max_plane_distance(p) <= (tol < 0 ? tolerance_ : tol);
  }

  /// The solid polyhedron bounded by the hull (mass properties, signed distance).
  Polyhedron polyhedron() const { return Polyhedron(vertices_, faces_, "convex hull: "); }

 private:
  std::vector<Vec3> vertices_;
  std::vector<Face> faces_;
  std::vector<Vec3> normals_;
  std::vector<double> offsets_;
  std::vector<std::size_t> source_index_;
  double tolerance_ = 0.0;
};

}  // namespace sfrcdem::specimen
