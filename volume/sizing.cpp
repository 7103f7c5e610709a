#include "volume/sizing.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/topology.h"

namespace arbor {
namespace {

// A chord whose midpoint is nearer the wall than this share of its half length did
// not cross its vessel (a coarse hexagonal tube gives cos 30° = 0.87, a junction far less).
constexpr double kOffAxis = 0.5;

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = K::Triangle_3;
using TriIt = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriIt>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 pt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// The wall alone, for distance tests that need no exact predicates.
using KD = CGAL::Simple_cartesian<double>;
using WallTriIt = std::vector<KD::Triangle_3>::const_iterator;
using WallTree =
    CGAL::AABB_tree<CGAL::AABB_traits<KD, CGAL::AABB_triangle_primitive<KD, WallTriIt>>>;
KD::Point_3 dpt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Vertex 1-rings as a flat CSR array (neighbour lists built once).
struct Rings {
  std::vector<int32_t> start, nbr;
};
Rings one_rings(const TriMesh& m) {
  Rings r;
  const int32_t nv = m.num_vertices();
  std::vector<int32_t> count(nv + 1, 0);
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++count[t[k] + 1];  // each triangle gives the edge v -> next
  r.start.assign(nv + 1, 0);
  for (int32_t v = 0; v < nv; ++v) r.start[v + 1] = r.start[v] + count[v + 1];
  r.nbr.resize(r.start[nv]);
  std::vector<int32_t> fill(r.start.begin(), r.start.end() - 1);
  // On a closed manifold surface each outgoing edge v -> w appears once: the ring.
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) r.nbr[fill[t[k]]++] = t[(k + 1) % 3];
  return r;
}

}  // namespace

SizingField anatomy_sizing(const TriMesh& m, const SizingParams& p) {
  if (!m.has_labels()) throw InvalidInput("volume sizing: the surface has no face labels");
  if (!(p.cells_per_radius > 0) || !std::isfinite(p.cells_per_radius))
    throw InvalidInput("volume.cells_per_radius: must be > 0, got " +
                       std::to_string(p.cells_per_radius));
  if (!(p.min_edge >= 0) || !(p.max_edge >= 0) || (p.max_edge > 0 && p.min_edge > p.max_edge))
    throw InvalidInput(
        "volume.min_edge / volume.max_edge: need 0 ≤ min_edge ≤ max_edge (0 = unbounded)");
  if (!(p.gradation > 0)) throw InvalidInput("volume sizing: gradation must be > 0");

  const int32_t nv = m.num_vertices(), nt = m.num_triangles();
  std::vector<Triangle> tris;
  tris.reserve(nt);
  for (const Tri& t : m.triangles)
    tris.emplace_back(pt(m.points[t[0]]), pt(m.points[t[1]]), pt(m.points[t[2]]));

  // Cap radii from cap areas; a vertex on a cap (or its rim) takes the cap's radius.
  int32_t max_label = 1;
  for (int32_t l : m.face_labels) max_label = std::max(max_label, l);
  std::vector<double> cap_area(max_label + 1, 0.0);
  for (int32_t t = 0; t < nt; ++t)
    if (m.face_labels[t] >= 2) cap_area[m.face_labels[t]] += triangle_area(m, t);
  std::vector<double> cap_r(nv, 0.0);
  std::vector<Vec3> normal(nv, Vec3::Zero());
  for (int32_t t = 0; t < nt; ++t) {
    const Vec3 n2 = triangle_normal2(m, t);
    for (int32_t v : m.triangles[t]) {
      if (m.face_labels[t] >= 2) {
        const double r = std::sqrt(cap_area[m.face_labels[t]] / M_PI);
        cap_r[v] = cap_r[v] > 0 ? std::min(cap_r[v], r) : r;
      } else {
        normal[v] += n2;
      }
    }
  }

  Tree tree(tris.begin(), tris.end());
  tree.build();  // built here, not lazily by the first of the threads below
  // The clearance of a chord's midpoint is measured to the wall alone: next to a cap
  // the vessel is as wide as elsewhere.
  std::vector<KD::Triangle_3> wall_tris;
  for (int32_t t = 0; t < nt; ++t)
    if (m.face_labels[t] == 1) {
      const Tri& f = m.triangles[t];
      wall_tris.emplace_back(dpt(m.points[f[0]]), dpt(m.points[f[1]]), dpt(m.points[f[2]]));
    }
  WallTree wall(wall_tris.begin(), wall_tris.end());
  wall.build();
  const double miss =
      0.25 * bounding_box(m).diagonal();  // a ray that leaves (never on a closed surface)
  std::vector<double> raw(nv, miss);
  const Rings rings = one_rings(m);
#pragma omp parallel for schedule(dynamic, 256)
  for (int32_t v = 0; v < nv; ++v) {
    if (cap_r[v] > 0) {
      raw[v] = cap_r[v];
      continue;
    }
    const double len = normal[v].norm();
    if (len == 0) continue;
    const Vec3 dir = -normal[v] / len;
    const Vec3& o = m.points[v];
    const K::Ray_3 ray(pt(o), K::Vector_3(dir.x(), dir.y(), dir.z()));
    // Skip the triangles that touch v (the ray starts on them).
    const auto skip = [&](const TriIt& it) {
      const Tri& t = m.triangles[static_cast<size_t>(it - tris.begin())];
      return t[0] == v || t[1] == v || t[2] == v;
    };
    const auto hit = tree.first_intersection(ray, skip);
    if (!hit) continue;
    if (const K::Point_3* q = boost::get<K::Point_3>(&hit->first)) {
      const double half = 0.5 * (Vec3(q->x(), q->y(), q->z()) - o).norm();
      // Across a vessel the chord's midpoint is on its axis, as far from the wall as
      // from v. A midpoint much nearer the wall means the ray ran down a junction into
      // another branch: the value is then twice that distance (less than the half chord).
      const Vec3 mid = o + half * dir;
      raw[v] = half;
      const double near = kOffAxis * half;
      if (wall.do_intersect(KD::Sphere_3(dpt(mid), near * near))) {  // cheap: rarely true
        const double clearance = std::sqrt(wall.squared_distance(dpt(mid), dpt(o)));
        raw[v] = clearance / kOffAxis;
      }
    }
  }
  // Median over the 1-ring, three passes (outliers from rays that slip along junctions).
  std::vector<double> r = raw, next(nv);
  std::vector<double> buf;
  for (int pass = 0; pass < 3; ++pass) {
    for (int32_t v = 0; v < nv; ++v) {
      if (cap_r[v] > 0) {
        next[v] = r[v];
        continue;
      }
      buf.assign(1, r[v]);
      for (int32_t i = rings.start[v]; i < rings.start[v + 1]; ++i) buf.push_back(r[rings.nbr[i]]);
      std::nth_element(buf.begin(), buf.begin() + buf.size() / 2, buf.end());
      next[v] = buf[buf.size() / 2];
    }
    std::swap(r, next);
  }

  SizingField out;
  out.radius = r;
  out.edge.resize(nv);
  for (int32_t v = 0; v < nv; ++v) {
    double h = r[v] / p.cells_per_radius;
    if (p.min_edge > 0) h = std::max(h, p.min_edge);
    if (p.max_edge > 0) h = std::min(h, p.max_edge);
    out.edge[v] = h;
  }
  limit_gradation(m, out.edge, p.gradation);
  return out;
}

void limit_gradation(const TriMesh& m, std::vector<double>& edge, double gradation) {
  const int32_t nv = m.num_vertices();
  const Rings rings = one_rings(m);
  // Each vertex is settled once, at its smallest reachable bound.
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (int32_t v = 0; v < nv; ++v) queue.push({edge[v], v});
  std::vector<char> done(nv, 0);
  while (!queue.empty()) {
    const auto [h, v] = queue.top();
    queue.pop();
    if (done[v] || h > edge[v]) continue;
    done[v] = 1;
    for (int32_t i = rings.start[v]; i < rings.start[v + 1]; ++i) {
      const int32_t w = rings.nbr[i];
      const double bound = h + gradation * (m.points[w] - m.points[v]).norm();
      if (bound < edge[w]) {
        edge[w] = bound;
        queue.push({bound, w});
      }
    }
  }
}

void match_rims(const TriMesh& m, std::vector<double>& edge, double gradation) {
  const int32_t nv = m.num_vertices();
  // The half-edges of the cap triangles. One with a wall triangle across is a rim edge
  // (seen once); the others are inside a cap (seen from both sides). A rim vertex takes
  // the mean of its rim edges, a cap's own vertex the mean of its cap edges: the caps are
  // kept as they are, and are as fine as their rims. (Sized by the vessel's radius
  // instead, TetGen filled a 24 k-triangle cap of 0.06 mm edges, the 3.5 mm root of a
  // 927-outlet tree with h 0.88 mm, with slivers the sliver pass could not raise.)
  const Topology topo = build_topology(m);
  std::vector<double> rim_sum(nv, 0.0), cap_sum(nv, 0.0);
  std::vector<int32_t> rim_cnt(nv, 0), cap_cnt(nv, 0);
  for (int32_t h = 0; h < 3 * m.num_triangles(); ++h) {
    if (m.face_labels[he_face(h)] == 1) continue;
    const int32_t o = topo.opposite[h];
    const bool rim = o >= 0 && m.face_labels[he_face(o)] == 1;
    std::vector<double>& sum = rim ? rim_sum : cap_sum;
    std::vector<int32_t>& cnt = rim ? rim_cnt : cap_cnt;
    const int32_t a = he_origin(m, h), b = he_target(m, h);
    const double len = (m.points[a] - m.points[b]).norm();
    sum[a] += len, sum[b] += len, ++cnt[a], ++cnt[b];
  }
  for (int32_t v = 0; v < nv; ++v) {
    if (rim_cnt[v] > 0)
      edge[v] = std::min(edge[v], rim_sum[v] / rim_cnt[v]);
    else if (cap_cnt[v] > 0)
      edge[v] = std::min(edge[v], cap_sum[v] / cap_cnt[v]);
  }
  limit_gradation(m, edge, gradation);
}

namespace {
constexpr double kTetGenRatio =
    0.7;  // TetGen tets per ideal regular-tet count (measured 0.66–0.72)
double regular_tet_volume(double h) { return h * h * h / (6.0 * std::sqrt(2.0)); }
}  // namespace

double estimate_tets(const TriMesh& m, const SizingField& s) {
  double n = 0;
  for (int32_t t = 0; t < m.num_triangles(); ++t) {
    if (m.has_labels() && m.face_labels[t] != 1) continue;
    const Tri& f = m.triangles[t];
    const double r = (s.radius[f[0]] + s.radius[f[1]] + s.radius[f[2]]) / 3.0;
    const double h = (s.edge[f[0]] + s.edge[f[1]] + s.edge[f[2]]) / 3.0;
    n += triangle_area(m, t) * 0.5 * r / regular_tet_volume(h);
  }
  return kTetGenRatio * n;
}

double estimate_tets_uniform(double volume, double h) {
  return kTetGenRatio * std::abs(volume) / regular_tet_volume(h);
}

}  // namespace arbor
