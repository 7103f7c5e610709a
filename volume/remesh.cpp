#include "volume/remesh.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.h"
#include "core/log.h"

namespace arbor {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using SM = CGAL::Surface_mesh<Point>;
using V = SM::Vertex_index;
using H = SM::Halfedge_index;
using E = SM::Edge_index;
using F = SM::Face_index;
using TriIt = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriIt>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

Vec3 vec(const Point& p) { return {p.x(), p.y(), p.z()}; }
Point pt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

double min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 p[3] = {a, b, c};
  double lo = 180;
  for (int i = 0; i < 3; ++i) {
    const Vec3 u = p[(i + 1) % 3] - p[i], w = p[(i + 2) % 3] - p[i];
    const double nu = u.norm(), nw = w.norm();
    if (nu == 0 || nw == 0) return 0;
    lo = std::min(lo, std::acos(std::clamp(u.dot(w) / (nu * nw), -1.0, 1.0)) * 180.0 / M_PI);
  }
  return lo;
}

// The input wall as a projection target with the sizing field on it.
class Target {
 public:
  Target(const TriMesh& m, const std::vector<double>& edge) : m_(m), edge_(edge) {
    for (int32_t t = 0; t < m.num_triangles(); ++t) {
      if (m.face_labels[t] != 1) continue;
      const Tri& f = m.triangles[t];
      tris_.emplace_back(pt(m.points[f[0]]), pt(m.points[f[1]]), pt(m.points[f[2]]));
      index_.push_back(t);
    }
    tree_.insert(tris_.begin(), tris_.end());
    tree_.build();
    tree_.accelerate_distance_queries();
  }
  bool empty() const { return tris_.empty(); }
  // Closest point on the input wall and the target edge length there.
  void project(const Vec3& p, Vec3& q, double& h) const {
    const auto cp = tree_.closest_point_and_primitive(pt(p));
    q = vec(cp.first);
    const Tri& f = m_.triangles[index_[static_cast<size_t>(cp.second - tris_.begin())]];
    const Vec3 &a = m_.points[f[0]], &b = m_.points[f[1]], &c = m_.points[f[2]];
    // Barycentric coordinates of q in (a, b, c).
    const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
    const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0),
                 d21 = v2.dot(v1), den = d00 * d11 - d01 * d01;
    double w1 = den > 0 ? (d11 * d20 - d01 * d21) / den : 1.0 / 3;
    double w2 = den > 0 ? (d00 * d21 - d01 * d20) / den : 1.0 / 3;
    w1 = std::clamp(w1, 0.0, 1.0), w2 = std::clamp(w2, 0.0, 1.0 - w1);
    h = (1 - w1 - w2) * edge_[f[0]] + w1 * edge_[f[1]] + w2 * edge_[f[2]];
  }

 private:
  const TriMesh& m_;
  const std::vector<double>& edge_;
  std::vector<Triangle> tris_;
  std::vector<int32_t> index_;
  Tree tree_;
};

class Remesher {
 public:
  Remesher(const TriMesh& in, const std::vector<double>& edge, const Target& target,
           const RemeshParams& p)
      : target_(target), p_(p) {
    std::vector<V> vs;
    vs.reserve(in.points.size());
    for (const Vec3& p : in.points) vs.push_back(sm_.add_vertex(pt(p)));
    label_ = sm_.add_property_map<F, int32_t>("f:label", 1).first;
    fixed_ = sm_.add_property_map<V, bool>("v:fixed", false).first;
    size_ = sm_.add_property_map<V, double>("v:size", 0.0).first;
    for (int32_t t = 0; t < in.num_triangles(); ++t) {
      const Tri& f = in.triangles[t];
      const F face = sm_.add_face(vs[f[0]], vs[f[1]], vs[f[2]]);
      if (face == SM::null_face())
        throw InvalidInput("volume remeshing: triangle " + std::to_string(t) +
                           " cannot be added (non-manifold surface)");
      label_[face] = in.face_labels[t];
      if (in.face_labels[t] != 1)
        for (int k = 0; k < 3; ++k) fixed_[vs[f[k]]] = true;
    }
    for (size_t v = 0; v < vs.size(); ++v) size_[vs[v]] = edge[v];
  }

  void split_long_edges() {
    std::vector<E> todo;
    for (E e : sm_.edges())
      if (is_wall_edge(e) && sq_len(e) > sq(4.0 / 3.0 * edge_size(e))) todo.push_back(e);
    for (E e : todo) {
      const H h = sm_.halfedge(e);
      const V a = sm_.source(h), b = sm_.target(h);
      const Vec3 mid = 0.5 * (p(a) + p(b));
      const double hm = 0.5 * (size_[a] + size_[b]);
      const H hnew = CGAL::Euler::split_edge(h, sm_);
      const V m = sm_.target(hnew);
      sm_.point(m) = pt(mid);
      fixed_[m] = false;
      size_[m] = hm;
      const H ho = sm_.opposite(h), hop = sm_.opposite(hnew);
      const H n1 = CGAL::Euler::split_face(hnew, sm_.next(h), sm_);
      label_[sm_.face(n1)] = 1, label_[sm_.face(sm_.opposite(n1))] = 1;
      const H n2 = CGAL::Euler::split_face(ho, sm_.next(hop), sm_);
      label_[sm_.face(n2)] = 1, label_[sm_.face(sm_.opposite(n2))] = 1;
    }
  }

  void collapse_short_edges() {
    std::vector<E> todo;
    for (E e : sm_.edges())
      if (is_wall_edge(e) && sq_len(e) < sq(0.8 * edge_size(e))) todo.push_back(e);
    // Shortest first, so the worst edges go before their neighbours block them.
    std::vector<double> key(todo.size());
    for (size_t i = 0; i < todo.size(); ++i) key[i] = sq_len(todo[i]) / sq(edge_size(todo[i]));
    std::vector<size_t> order(todo.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t x, size_t y) { return key[x] < key[y]; });
    for (size_t i : order) {
      const E e = todo[i];
      if (sm_.is_removed(e) || !is_wall_edge(e)) continue;
      if (sq_len(e) >= sq(0.8 * edge_size(e))) continue;
      try_collapse(e, 4.0 / 3.0, 0.0);
    }
  }

  void equalize_valences() {
    for (E e : sm_.edges()) {
      if (!is_wall_edge(e)) continue;
      const H h = sm_.halfedge(e);
      const V a = sm_.source(h), b = sm_.target(h);
      const V c = sm_.target(sm_.next(h)), d = sm_.target(sm_.next(sm_.opposite(h)));
      if (c == d || sm_.halfedge(c, d) != SM::null_halfedge()) continue;
      auto dev = [&](V v, int delta) {
        if (fixed_[v]) return 0;
        return std::abs(static_cast<int>(sm_.degree(v)) + delta - 6);
      };
      const int before = dev(a, 0) + dev(b, 0) + dev(c, 0) + dev(d, 0);
      const int after = dev(a, -1) + dev(b, -1) + dev(c, 1) + dev(d, 1);
      if (after >= before) continue;
      if (!flip_keeps_shape(a, b, c, d, 0.0)) continue;
      CGAL::Euler::flip_edge(h, sm_);
    }
  }

  // Tangential smoothing, one vertex at a time: each move is checked against where its
  // neighbours are now (moved all at once, two neighbours' moves could together fold the
  // wall, e.g. on the coarse phantom's trunk).
  void relax() {
    for (V v : sm_.vertices()) {
      if (fixed_[v]) continue;
      Vec3 c = Vec3::Zero(), n = Vec3::Zero();
      double wsum = 0;
      for (H h : CGAL::halfedges_around_target(sm_.halfedge(v), sm_)) {
        const Vec3 a = p(sm_.source(h)), b = p(sm_.target(sm_.next(h))), o = p(v);
        const Vec3 n2 = (a - o).cross(b - o);
        const double area = 0.5 * n2.norm();
        c += area * (o + a + b) / 3.0;
        wsum += area;
        n += n2;
      }
      if (wsum <= 0 || n.norm() == 0) continue;
      c /= wsum;
      n.normalize();
      const Vec3 o = p(v);
      Vec3 q = c + n * n.dot(o - c);  // tangential move only
      Vec3 onto;
      double h;
      target_.project(q, onto, h);
      if (!star_stays_valid(v, onto)) continue;
      sm_.point(v) = pt(onto);
      size_[v] = h;
    }
  }

  // Flips the longest edge of obtuse slivers and collapses the shortest edge of needles.
  int repair(double min_angle) {
    int fixed_count = 0;
    std::vector<F> bad;
    for (F f : sm_.faces())
      if (label_[f] == 1 && face_min_angle(f) < min_angle) bad.push_back(f);
    for (F f : bad) {
      if (sm_.is_removed(f) || label_[f] != 1 || face_min_angle(f) >= min_angle) continue;
      std::vector<V> corners;
      for (V v : CGAL::vertices_around_face(sm_.halfedge(f), sm_)) corners.push_back(v);
      for (V v : corners) fixed_count += optimize_vertex(v);
      if (face_min_angle(f) >= min_angle) continue;
      // Edges of f by length.
      H hs[3];
      int k = 0;
      for (H h : CGAL::halfedges_around_face(sm_.halfedge(f), sm_)) hs[k++] = h;
      std::sort(hs, hs + 3, [&](H x, H y) { return sq_len(sm_.edge(x)) < sq_len(sm_.edge(y)); });
      // Flip the longest edge when that raises the smallest angle of the pair.
      const H lh = hs[2];
      if (is_wall_edge(sm_.edge(lh))) {
        const V a = sm_.source(lh), b = sm_.target(lh);
        const V c = sm_.target(sm_.next(lh)), d = sm_.target(sm_.next(sm_.opposite(lh)));
        if (c != d && sm_.halfedge(c, d) == SM::null_halfedge() &&
            flip_keeps_shape(a, b, c, d, 1e-9)) {
          CGAL::Euler::flip_edge(lh, sm_);
          ++fixed_count;
          continue;
        }
      }
      const E se = sm_.edge(hs[0]);
      if (is_wall_edge(se) && try_collapse(se, 1.6, min_angle * 0.5)) ++fixed_count;
    }
    return fixed_count;
  }

  // Flips of wall edges that raise the smallest angle of the two triangles (nearly
  // coplanar pairs only, so the shape stays).
  void improve_angles() {
    for (int pass = 0; pass < 3; ++pass) {
      int flips = 0;
      for (E e : sm_.edges()) {
        if (!is_wall_edge(e)) continue;
        const H h = sm_.halfedge(e);
        const V a = sm_.source(h), b = sm_.target(h);
        const V c = sm_.target(sm_.next(h)), d = sm_.target(sm_.next(sm_.opposite(h)));
        if (c == d || sm_.halfedge(c, d) != SM::null_halfedge()) continue;
        if (flip_keeps_shape(a, b, c, d, 1e-9)) {
          CGAL::Euler::flip_edge(h, sm_);
          ++flips;
        }
      }
      if (flips == 0) break;
    }
  }

  // Bad wall triangles (< 10°) by their number of fixed corners, for --verbose.
  std::string bad_census() const {
    int n[4] = {0, 0, 0, 0};
    for (F f : sm_.faces()) {
      if (label_[f] != 1 || face_min_angle(f) >= 10.0) continue;
      int k = 0;
      for (V v : CGAL::vertices_around_face(sm_.halfedge(f), sm_)) k += fixed_[v];
      ++n[k];
    }
    return std::to_string(n[0]) + "/" + std::to_string(n[1]) + "/" + std::to_string(n[2]) + "/" +
           std::to_string(n[3]);
  }

  double min_wall_angle() const {
    double lo = 180;
    for (F f : sm_.faces())
      if (label_[f] == 1) lo = std::min(lo, face_min_angle(f));
    return lo;
  }

  RemeshResult result() {
    RemeshResult r;
    std::vector<int32_t> id(sm_.number_of_vertices() + sm_.number_of_removed_vertices(), -1);
    for (V v : sm_.vertices()) {
      id[v.idx()] = static_cast<int32_t>(r.mesh.points.size());
      r.mesh.points.push_back(p(v));
      r.edge.push_back(size_[v]);
    }
    for (F f : sm_.faces()) {
      Tri t;
      int k = 0;
      for (V v : CGAL::vertices_around_face(sm_.halfedge(f), sm_)) t[k++] = id[v.idx()];
      r.mesh.triangles.push_back(t);
      r.mesh.face_labels.push_back(label_[f]);
    }
    r.min_wall_angle_deg = min_wall_angle();
    return r;
  }

 private:
  static double sq(double x) { return x * x; }
  Vec3 p(V v) const { return vec(sm_.point(v)); }
  double sq_len(E e) const {
    const H h = sm_.halfedge(e);
    return (p(sm_.source(h)) - p(sm_.target(h))).squaredNorm();
  }
  double edge_size(E e) const {
    const H h = sm_.halfedge(e);
    return 0.5 * (size_[sm_.source(h)] + size_[sm_.target(h)]);
  }
  bool is_wall_edge(E e) const {
    const H h = sm_.halfedge(e);
    const F f0 = sm_.face(h), f1 = sm_.face(sm_.opposite(h));
    return f0 != SM::null_face() && f1 != SM::null_face() && label_[f0] == 1 && label_[f1] == 1;
  }
  double face_min_angle(F f) const {
    Vec3 q[3];
    int k = 0;
    for (V v : CGAL::vertices_around_face(sm_.halfedge(f), sm_)) q[k++] = p(v);
    return min_angle_deg(q[0], q[1], q[2]);
  }

  // Edge a-b with triangles (a, b, c) and (b, a, d): would (c, d, ...) be better shaped?
  // With `gain` 0 it only asks that the flip keeps the shape (coplanar enough, no
  // smaller smallest angle than 0.5·before); with gain > 0 the smallest angle must grow.
  bool flip_keeps_shape(V a, V b, V c, V d, double gain) const {
    const Vec3 A = p(a), B = p(b), C = p(c), D = p(d);
    const Vec3 n1 = (B - A).cross(C - A), n2 = (A - B).cross(D - B);
    const Vec3 m1 = (D - C).cross(B - C), m2 = (C - D).cross(A - D);  // (c, d, b), (d, c, a)
    if (n1.norm() == 0 || n2.norm() == 0 || m1.norm() == 0 || m2.norm() == 0) return false;
    // The two old triangles nearly coplanar (≤ 20°), the new ones too and facing the same way.
    const double cos_lim = std::cos(20.0 * M_PI / 180.0);
    if (n1.normalized().dot(n2.normalized()) < cos_lim) return false;
    if (m1.normalized().dot(m2.normalized()) < cos_lim) return false;
    if (m1.dot(n1 + n2) <= 0 || m2.dot(n1 + n2) <= 0) return false;
    const double before = std::min(min_angle_deg(A, B, C), min_angle_deg(B, A, D));
    const double after = std::min(min_angle_deg(C, D, B), min_angle_deg(D, C, A));
    if (gain > 0) return after > before + gain;
    return after >= 0.5 * before && after > 5.0;
  }

  // Smallest angle of the triangles around v (v at q when given).
  double star_min_angle(V v, const Vec3* q = nullptr) const {
    double lo = 180;
    const Vec3 o = q ? *q : p(v);
    for (H h : CGAL::halfedges_around_target(sm_.halfedge(v), sm_))
      lo = std::min(lo, min_angle_deg(p(sm_.source(h)), o, p(sm_.target(sm_.next(h)))));
    return lo;
  }

  // Unit normal of face f with vertex v at q (v's own position when q is null).
  Vec3 face_normal(F f, V v, const Vec3* q) const {
    Vec3 c[3];
    int k = 0;
    for (V w : CGAL::vertices_around_face(sm_.halfedge(f), sm_)) c[k++] = (q && w == v) ? *q : p(w);
    const Vec3 n = (c[1] - c[0]).cross(c[2] - c[0]);
    const double len = n.norm();
    return len > 0 ? Vec3(n / len) : Vec3::Zero();
  }

  // The largest angles (degrees) between the normals of two edge-adjacent triangles
  // among the triangles around v and their neighbours across the link (v at q when
  // given), wall to wall and wall to cap: a move that folds the surface over itself
  // turns such a pair by nearly 180 degrees.
  struct Folds {
    double wall = 0, rim = 0;
  };
  Folds star_folds(V v, const Vec3* q = nullptr) const {
    double wall = 1.0, rim = 1.0;
    for (H h : CGAL::halfedges_around_target(sm_.halfedge(v), sm_)) {
      const F f = sm_.face(h);
      const Vec3 n = face_normal(f, v, q);
      for (H across : {sm_.opposite(h), sm_.opposite(sm_.next(sm_.next(h)))}) {
        const F g = sm_.face(across);
        if (g == SM::null_face()) continue;
        double& lo = (label_[f] == 1 && label_[g] == 1) ? wall : rim;
        lo = std::min(lo, n.dot(face_normal(g, v, q)));
      }
    }
    auto deg = [](double c) { return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI; };
    return {deg(wall), deg(rim)};
  }

  // Would v at q fold the surface more than it is: a wall pair turned beyond
  // max(its largest turn now, fold_wall_deg), or a wall-cap pair beyond
  // max(now, fold_rim_deg)? A cap meets the wall at about 90 degrees. The turns now are
  // measured only when those after the move exceed the bounds.
  bool folds_more(V v, const Vec3& q) const {
    const Folds after = star_folds(v, &q);
    if (after.wall <= p_.fold_wall_deg && after.rim <= p_.fold_rim_deg) return false;
    const Folds now = star_folds(v);
    return after.wall > std::max(now.wall, p_.fold_wall_deg) ||
           after.rim > std::max(now.rim, p_.fold_rim_deg);
  }

  // Would moving v to q flip or degenerate a triangle around it, or take the smallest
  // angle around it below min(its current value, 15°)?
  bool star_stays_valid(V v, const Vec3& q) const {
    for (H h : CGAL::halfedges_around_target(sm_.halfedge(v), sm_)) {
      const Vec3 a = p(sm_.source(h)), b = p(sm_.target(sm_.next(h))), o = p(v);
      const Vec3 n_old = (a - o).cross(b - o), n_new = (a - q).cross(b - q);
      if (n_new.norm() < 1e-3 * n_old.norm() ||
          n_new.dot(n_old) <= 0.5 * n_old.norm() * n_new.norm())
        return false;
    }
    if (folds_more(v, q)) return false;
    return star_min_angle(v, &q) >= std::min(star_min_angle(v), 15.0);
  }

  // Would the triangles around v, with v at q, cross a triangle of the surface within
  // kCrossRings rings of v (exact predicates; triangles sharing a corner are left to the
  // fold check)? Where two walls are close (a sharp ridge of a coarse input, a narrow
  // crotch) a move that keeps every normal may still push a triangle through the other wall.
  bool star_crosses_nearby(V v, const Vec3& q) const {
    constexpr int kCrossRings = 3;
    std::vector<V> ring{v};
    std::vector<F> near;
    std::vector<V> seen{v};
    auto is_seen = [&](V w) { return std::find(seen.begin(), seen.end(), w) != seen.end(); };
    for (int depth = 0; depth < kCrossRings; ++depth) {
      std::vector<V> next;
      for (V w : ring)
        for (H h : CGAL::halfedges_around_target(sm_.halfedge(w), sm_)) {
          const F f = sm_.face(h);
          if (f != SM::null_face() && std::find(near.begin(), near.end(), f) == near.end())
            near.push_back(f);
          const V s = sm_.source(h);
          if (!is_seen(s)) seen.push_back(s), next.push_back(s);
        }
      ring = std::move(next);
    }
    auto corners = [&](F f, V out[3]) {
      int k = 0;
      for (V w : CGAL::vertices_around_face(sm_.halfedge(f), sm_)) out[k++] = w;
    };
    auto tri = [&](const V c[3]) {
      auto at = [&](V w) { return w == v ? pt(q) : sm_.point(w); };
      return Triangle(at(c[0]), at(c[1]), at(c[2]));
    };
    for (H h : CGAL::halfedges_around_target(sm_.halfedge(v), sm_)) {
      const F f = sm_.face(h);
      if (f == SM::null_face()) continue;
      V a[3];
      corners(f, a);
      const Triangle ta = tri(a);
      if (ta.is_degenerate()) continue;
      for (F g : near) {
        V b[3];
        corners(g, b);
        bool shares = false;
        for (V x : a)
          for (V y : b) shares |= x == y;
        if (shares) continue;
        const Triangle tb = tri(b);
        if (tb.is_degenerate()) continue;
        if (CGAL::do_intersect(ta, tb)) return true;
      }
    }
    return false;
  }

  // Pattern search of a free vertex's position on the input wall for the largest
  // smallest angle around it (8 tangent directions, 5 step sizes).
  bool optimize_vertex(V v) {
    if (fixed_[v]) return false;
    Vec3 n = Vec3::Zero();
    double shortest = 1e300;
    for (H h : CGAL::halfedges_around_target(sm_.halfedge(v), sm_)) {
      const Vec3 a = p(sm_.source(h)), b = p(sm_.target(sm_.next(h))), o = p(v);
      n += (a - o).cross(b - o);
      shortest = std::min(shortest, (a - o).norm());
    }
    if (n.norm() == 0) return false;
    n.normalize();
    const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    Vec3 best = p(v);
    double best_val = star_min_angle(v), size = size_[v];
    const double start = best_val;
    double step = 0.3 * shortest;
    for (int shrink = 0; shrink < 5; ++shrink, step *= 0.5) {
      bool improved = true;
      for (int guard = 0; improved && guard < 20; ++guard) {
        improved = false;
        const Vec3 base = best;
        for (int k = 0; k < 8; ++k) {
          const double phi = k * M_PI / 4;
          Vec3 c = base + step * (std::cos(phi) * t1 + std::sin(phi) * t2), onto;
          double hs;
          target_.project(c, onto, hs);
          bool valid = true;
          for (H h : CGAL::halfedges_around_target(sm_.halfedge(v), sm_)) {
            const Vec3 a = p(sm_.source(h)), b = p(sm_.target(sm_.next(h))), o = p(v);
            const Vec3 n_old = (a - o).cross(b - o), n_new = (a - onto).cross(b - onto);
            if (n_new.dot(n_old) <= 0.5 * n_old.norm() * n_new.norm()) valid = false;
          }
          if (!valid) continue;
          if (folds_more(v, onto)) continue;
          const double val = star_min_angle(v, &onto);
          if (val > best_val + 1e-9) best_val = val, best = onto, size = hs, improved = true;
        }
      }
    }
    if (best_val <= start) return false;
    if (star_crosses_nearby(v, best)) return false;
    sm_.point(v) = pt(best);
    size_[v] = size;
    return true;
  }

  // Collapses e when the link condition holds, no new edge exceeds high·h, no triangle
  // turns by more than 45° and none gets a smallest angle below min_angle.
  bool try_collapse(E e, double high, double min_angle) {
    H h = sm_.halfedge(e);
    V v0 = sm_.source(h), v1 = sm_.target(h);
    if (fixed_[v0] && fixed_[v1]) return false;
    if (fixed_[v0]) {
      std::swap(v0, v1);
      h = sm_.opposite(h);
    }
    // v0 goes, v1 stays; a free pair meets at the midpoint.
    const Vec3 q = fixed_[v1] ? p(v1) : 0.5 * (p(v0) + p(v1));
    if (!CGAL::Euler::does_satisfy_link_condition(e, sm_)) return false;
    const double hq = 0.5 * (size_[v0] + size_[v1]);
    const F fa = sm_.face(h), fb = sm_.face(sm_.opposite(h));
    const double star_min_before = std::min(star_min_angle(v0), star_min_angle(v1));
    for (V moved : {v0, v1}) {
      for (H g : CGAL::halfedges_around_target(sm_.halfedge(moved), sm_)) {
        const F f = sm_.face(g);
        if (f == fa || f == fb) continue;
        const V s = sm_.source(g), t = sm_.target(sm_.next(g));
        const Vec3 a = p(s), b = p(t), o = p(moved);
        if ((a - q).squaredNorm() > sq(high * hq) && s != v0 && s != v1) return false;
        const Vec3 n_old = (a - o).cross(b - o), n_new = (a - q).cross(b - q);
        const double no = n_old.norm(), nn = n_new.norm();
        if (nn < 1e-6 * no || n_old.dot(n_new) < std::cos(M_PI / 4) * no * nn) return false;
        const double need = fixed_[v1] ? std::max(min_angle, 15.0) : min_angle;
        if (need > 0 && min_angle_deg(q, a, b) < std::min(need, star_min_before)) return false;
      }
    }
    const bool fix = fixed_[v0] || fixed_[v1];
    const V kept = CGAL::Euler::collapse_edge(e, sm_);
    sm_.point(kept) = pt(q);
    fixed_[kept] = fix;
    if (!fix) {
      Vec3 onto;
      double hs;
      target_.project(q, onto, hs);
      size_[kept] = hs;
    } else {
      size_[kept] = hq;
    }
    return true;
  }

  const Target& target_;
  const RemeshParams& p_;
  SM sm_;
  SM::Property_map<F, int32_t> label_;
  SM::Property_map<V, bool> fixed_;
  SM::Property_map<V, double> size_;
};

}  // namespace

RemeshResult remesh_wall(const TriMesh& capped, const std::vector<double>& edge,
                         const RemeshParams& p) {
  if (!capped.has_labels()) throw InvalidInput("volume remeshing: the surface has no face labels");
  if (static_cast<int32_t>(edge.size()) != capped.num_vertices())
    throw InvalidInput("volume remeshing: " + std::to_string(edge.size()) + " sizes for " +
                       std::to_string(capped.num_vertices()) + " vertices");
  for (double h : edge)
    if (!(h > 0) || !std::isfinite(h))
      throw InvalidInput("volume remeshing: a target edge length is not > 0");
  const Target target(capped, edge);
  if (target.empty()) {
    RemeshResult r;
    r.mesh = capped;
    r.edge = edge;
    return r;
  }
  Remesher rm(capped, edge, target, p);
  for (int it = 0; it < p.iterations; ++it) {
    rm.split_long_edges();
    rm.collapse_short_edges();
    rm.equalize_valences();
    rm.relax();
  }
  rm.improve_angles();
  for (int pass = 0; pass < 5; ++pass)
    if (rm.repair(p.repair_angle_deg) == 0) break;
  rm.improve_angles();
  log_detail("volume remeshing: wall triangles below 10 deg with 0/1/2/3 cap-rim corners: " +
             rm.bad_census());
  RemeshResult r = rm.result();
  r.iterations = p.iterations;
  return r;
}

}  // namespace arbor
