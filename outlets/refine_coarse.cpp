#include "outlets/refine_coarse.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/geometry.h"

namespace arbor {
namespace {

// Vertex normals more than 60° apart across an edge: a facet edge of a tube of 3–5
// vertices around (the crease share and the long-edge rule).
constexpr double kSharpTurnCos = 0.5;

// Replaces each triangle of m by its pieces where mid[h] >= 0 marks a split edge (the new
// point's id in out.points): three split edges give four triangles, one gives two, two give
// the corner between them and the quad left along its shorter diagonal. Labels carried.
// Each triangle's pieces go to its own slot (offsets from the piece counts), in parallel.
void emit_split(const TriMesh& m, const std::vector<int32_t>& mid, TriMesh& out) {
  const int32_t nt = m.num_triangles();
  auto n_split = [&](int32_t t) {
    return (mid[3 * t] >= 0) + (mid[3 * t + 1] >= 0) + (mid[3 * t + 2] >= 0);
  };
  std::vector<int64_t> first(static_cast<size_t>(nt) + 1, 0);
  for (int32_t t = 0; t < nt; ++t) first[t + 1] = first[t] + 1 + n_split(t);
  out.triangles.resize(static_cast<size_t>(first[nt]));
  out.face_labels.assign(m.has_labels() ? static_cast<size_t>(first[nt]) : 0, 0);
#pragma omp parallel for schedule(static)
  for (int32_t t = 0; t < nt; ++t) {
    int64_t slot = first[t];
    auto emit = [&](int32_t x, int32_t y, int32_t z) {
      out.triangles[slot] = {x, y, z};
      if (m.has_labels()) out.face_labels[slot] = m.face_labels[t];
      ++slot;
    };
    const Tri& f = m.triangles[t];
    const int32_t e[3] = {mid[3 * t], mid[3 * t + 1], mid[3 * t + 2]};  // on edge f[i] → f[i+1]
    const int n = n_split(t);
    if (n == 0) {
      emit(f[0], f[1], f[2]);
    } else if (n == 3) {
      emit(f[0], e[0], e[2]);
      emit(e[0], f[1], e[1]);
      emit(e[2], e[1], f[2]);
      emit(e[0], e[1], e[2]);
    } else if (n == 1) {
      const int i = e[0] >= 0 ? 0 : (e[1] >= 0 ? 1 : 2);
      const int32_t a = f[i], b = f[(i + 1) % 3], c = f[(i + 2) % 3];
      emit(a, e[i], c);
      emit(e[i], b, c);
    } else {
      // Two split edges: the corner between them, then the quad left along its shorter
      // diagonal.
      const int i = e[0] < 0 ? 1 : (e[1] < 0 ? 2 : 0);  // edges i and i+1 are split
      const int32_t a = f[i], b = f[(i + 1) % 3], c = f[(i + 2) % 3];
      const int32_t mab = e[i], mbc = e[(i + 1) % 3];
      emit(mab, b, mbc);
      const double d1 = (out.points[a] - out.points[mbc]).squaredNorm();
      const double d2 = (out.points[mab] - out.points[c]).squaredNorm();
      if (d1 <= d2) {
        emit(a, mab, mbc);
        emit(a, mbc, c);
      } else {
        emit(a, mab, c);
        emit(mab, mbc, c);
      }
    }
  }
}

// Numbers the marked edges (the half-edge h with h < opposite[h], in index order) as new
// points from out.points.size() on, sets mid[] on both half-edges, and places the points
// with `place(h)` in parallel. Returns how many.
template <class Place>
int32_t add_split_points(const Topology& topo, const std::vector<char>& marked,
                         std::vector<int32_t>& mid, TriMesh& out, Place&& place) {
  const int32_t nh = static_cast<int32_t>(marked.size());
  std::vector<int32_t> edges;
  for (int32_t h = 0; h < nh; ++h)
    if (marked[h]) edges.push_back(h);
  const size_t base = out.points.size();
  out.points.resize(base + edges.size());
  const int32_t ne = static_cast<int32_t>(edges.size());
#pragma omp parallel for schedule(static)
  for (int32_t i = 0; i < ne; ++i) {
    const int32_t h = edges[i];
    const int32_t id = static_cast<int32_t>(base) + i;
    mid[h] = mid[topo.opposite[h]] = id;
    out.points[id] = place(h);
  }
  return ne;
}

// One round; returns the number of split edges (0: `out` untouched). Every pass is a
// per-element loop in parallel whose sums run in a fixed order (a vertex's triangles in
// index order), so the result does not depend on the thread count.
int32_t refine_once(const TriMesh& m, const Topology& topo, const RefineCoarseParams& p,
                    TriMesh& out) {
  const int32_t nv = m.num_vertices(), nt = m.num_triangles();
  auto wall = [&](int32_t t) { return !m.has_labels() || m.face_labels[t] == 1; };
  const double cos_turn = std::cos(p.max_normal_turn_deg * M_PI / 180.0);
  const double cos_crease = std::cos(p.crease_deg * M_PI / 180.0);
  // Vertex normals from the wall alone (caps and the fans of open ends are not wall): the
  // area-weighted sum over the vertex's triangles in index order.
  std::vector<Vec3> fn(nt), vn(nv);
#pragma omp parallel for schedule(static)
  for (int32_t t = 0; t < nt; ++t) fn[t] = triangle_normal2(m, t);
#pragma omp parallel
  {
    std::vector<int32_t> fan;  // v's triangles, in index order
#pragma omp for schedule(static)
    for (int32_t v = 0; v < nv; ++v) {
      fan.clear();
      for_each_outgoing(m, topo, v, [&](int32_t h) { fan.push_back(he_face(h)); });
      std::sort(fan.begin(), fan.end());
      Vec3 s = Vec3::Zero();
      for (int32_t t : fan)
        if (wall(t)) s += fn[t];
      vn[v] = s.norm() > 0 ? Vec3(s.normalized()) : Vec3::Zero();
    }
  }
#pragma omp parallel for schedule(static)
  for (int32_t t = 0; t < nt; ++t) {
    Vec3& n = fn[t];
    n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
  }
  // A crease where most edges around turn sharply is the facet edge of a tube of 4–5
  // vertices around (every edge of such a tube turns 70–120°), not a feature. sharp(v): the
  // share of v's edges whose end normals differ by more than 60°; ring_sharp(v): its mean
  // over v and its 1-ring.
  std::vector<float> sharp(nv, 0.0f);
  if (p.coarse_crease_share < 1) {
#pragma omp parallel for schedule(static)
    for (int32_t v = 0; v < nv; ++v) {
      int degree = 0, turning = 0;
      for_each_outgoing(m, topo, v, [&](int32_t h) {
        ++degree;
        turning += vn[v].dot(vn[he_target(m, h)]) < kSharpTurnCos;
      });
      sharp[v] = degree > 0 ? static_cast<float>(turning) / degree : 0.0f;
    }
  }
  auto ring_sharp = [&](int32_t v) {
    double sum = sharp[v];
    int n = 1;
    for_each_outgoing(m, topo, v, [&](int32_t h) { sum += sharp[he_target(m, h)], ++n; });
    return static_cast<double>(static_cast<float>(sum / n));  // in float, as the rule was measured
  };
  // Vertices on a crease or next to a triangle that is not wall: their normals mix two
  // faces of a feature, so nothing next to them is split. The test is symmetric in the
  // edge's two half-edges, so a vertex looks at its outgoing ones (closed: all its edges).
  std::vector<char> feature(nv, 0);
#pragma omp parallel for schedule(static)
  for (int32_t v = 0; v < nv; ++v) {
    bool f = false;
    for_each_outgoing(m, topo, v, [&](int32_t h) {
      if (f) return;
      const int32_t o = topo.opposite[h];
      const int32_t ta = he_face(h), tb = he_face(o);
      const int32_t a = he_origin(m, h), b = he_target(m, h);
      const bool crease = fn[ta].dot(fn[tb]) < cos_crease &&
                          !(p.coarse_crease_share < 1 &&
                            0.5 * (ring_sharp(a) + ring_sharp(b)) >= p.coarse_crease_share);
      f = !wall(ta) || !wall(tb) || crease;
    });
    feature[v] = f;
  }
  // Normals averaged over each 1-ring: a staircase's corners average out, a coarse tube's
  // facets do not.
  std::vector<Vec3> sn(nv);
#pragma omp parallel for schedule(static)
  for (int32_t v = 0; v < nv; ++v) {
    Vec3 s = vn[v];
    for_each_outgoing(m, topo, v, [&](int32_t h) { s += vn[he_target(m, h)]; });
    sn[v] = s.norm() > 0 ? Vec3(s.normalized()) : vn[v];
  }
  auto straight_here = [&](const Vec3& x) {
    for (const auto& [c, r] : p.straight_near)
      if ((x - c).squaredNorm() <= r * r) return true;
    return false;
  };
  auto new_point = [&](int32_t h) {
    const int32_t a = he_origin(m, h), b = he_target(m, h);
    const Vec3 &pa = m.points[a], &pb = m.points[b];
    const Vec3 e = pb - pa;
    Vec3 x = 0.5 * (pa + pb);
    if (p.curved && !straight_here(x)) x -= (e.dot(vn[a]) * vn[a] - e.dot(vn[b]) * vn[b]) / 8.0;
    return x;
  };
  const int32_t nh = 3 * nt;
  std::vector<char> marked(nh, 0);
#pragma omp parallel for schedule(static)
  for (int32_t h = 0; h < nh; ++h) {
    const int32_t o = topo.opposite[h];
    if (o < h) continue;  // each edge once (closed: o >= 0)
    const int32_t a = he_origin(m, h), b = he_target(m, h);
    marked[h] = !feature[a] && !feature[b] && sn[a].dot(sn[b]) < cos_turn;
  }
  std::vector<int32_t> mid(nh, -1);
  out.points.reserve(m.points.size() + m.points.size() / 8);
  out.points = m.points;
  int32_t split = add_split_points(topo, marked, mid, out, new_point);
  if (split == 0) return 0;
  // A decimated tube keeps long straight edges along the vessel, which never turn: next to
  // an edge split because its end normals are more than 60° apart (a tube of 3–5 vertices
  // around), every edge longer than long_edge_ratio times it is split too, so that the
  // refined tube's triangles are about as long as wide and a vertex's 2-ring stays near it.
  if (p.long_edge_ratio > 0) {
    std::vector<double> coarse_len(nv, 0.0);  // longest very coarse split edge at a vertex
#pragma omp parallel for schedule(static)
    for (int32_t v = 0; v < nv; ++v) {
      double l = 0;
      for_each_outgoing(m, topo, v, [&](int32_t h) {
        const int32_t b = he_target(m, h);
        if (mid[h] >= 0 && vn[v].dot(vn[b]) < kSharpTurnCos)
          l = std::max(l, (m.points[b] - m.points[v]).norm());
      });
      coarse_len[v] = l;
    }
#pragma omp parallel for schedule(static)
    for (int32_t h = 0; h < nh; ++h) {
      marked[h] = 0;
      const int32_t o = topo.opposite[h];
      if (o < h || mid[h] >= 0) continue;
      const int32_t a = he_origin(m, h), b = he_target(m, h);
      const double ref = std::max(coarse_len[a], coarse_len[b]);
      if (!(ref > 0) || feature[a] || feature[b]) continue;
      marked[h] = (m.points[b] - m.points[a]).norm() > p.long_edge_ratio * ref;
    }
    split += add_split_points(topo, marked, mid, out, new_point);
  }
  emit_split(m, mid, out);
  return split;
}

// One round of needle splitting: every wall edge longer than needle_length × `ref` (the
// input's median edge) and than needle_aspect × the height over it of one of its two
// triangles is split at its midpoint (the shape stays exact). Returns the split count.
int32_t split_needles_once(const TriMesh& m, const Topology& topo, const RefineCoarseParams& p,
                           double ref, TriMesh& out) {
  const int32_t nt = m.num_triangles();
  auto wall = [&](int32_t t) { return !m.has_labels() || m.face_labels[t] == 1; };
  // The needles' long sides first: on a smooth surface there is none, and nothing is copied.
  const int32_t nh = 3 * nt;
  const double min_len2 = p.needle_length * ref * p.needle_length * ref;
  std::vector<char> marked(nh, 0);
  int32_t found = 0;
#pragma omp parallel for schedule(static) reduction(+ : found)
  for (int32_t h = 0; h < nh; ++h) {
    const int32_t o = topo.opposite[h];
    if (o < h) continue;  // each edge once (closed: o >= 0)
    const Vec3 &pa = m.points[he_origin(m, h)], &pb = m.points[he_target(m, h)];
    const double l2 = (pb - pa).squaredNorm();
    if (!(l2 > min_len2)) continue;
    const int32_t ta = he_face(h), tb = he_face(o);
    if (!wall(ta) || !wall(tb)) continue;
    // Height over the edge = 2 area / l; the edge is a needle's long side when l exceeds
    // needle_aspect times it, i.e. 2 area < l² / needle_aspect.
    const double area2 = std::min(triangle_normal2(m, ta).norm(), triangle_normal2(m, tb).norm());
    if (area2 * p.needle_aspect < l2) marked[h] = 1, ++found;
  }
  if (found == 0) return 0;
  std::vector<int32_t> mid(nh, -1);
  out.points = m.points;
  const int32_t split = add_split_points(topo, marked, mid, out, [&](int32_t h) -> Vec3 {
    return 0.5 * (m.points[he_origin(m, h)] + m.points[he_target(m, h)]);
  });
  emit_split(m, mid, out);
  return split;
}

// The median length of the edges of a closed mesh (each edge once).
double median_edge_length(const TriMesh& m, const Topology& topo) {
  std::vector<double> len;
  len.reserve(3 * static_cast<size_t>(m.num_triangles()) / 2);
  for (int32_t h = 0; h < 3 * m.num_triangles(); ++h)
    if (topo.opposite[h] > h)
      len.push_back((m.points[he_target(m, h)] - m.points[he_origin(m, h)]).norm());
  if (len.empty()) return 0;
  std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
  return len[len.size() / 2];
}

}  // namespace

TriMesh refine_coarse_regions(const TriMesh& mesh, const Topology& topo,
                              const RefineCoarseParams& p, RefineCoarseReport* report) {
  if (!(p.max_normal_turn_deg >= 0 && p.max_normal_turn_deg < 180) ||
      !(p.crease_deg > 0 && p.crease_deg <= 180) || p.max_levels < 0 ||
      !(p.coarse_crease_share > 0 && p.coarse_crease_share <= 1) || !(p.long_edge_ratio >= 0) ||
      p.needle_levels < 0 || !(p.needle_length >= 0) || !(p.needle_aspect >= 1))
    throw InvalidInput(
        "refine_coarse_regions: max_normal_turn_deg in [0, 180), crease_deg in (0, 180], "
        "max_levels >= 0, coarse_crease_share in (0, 1], long_edge_ratio >= 0, needle_levels "
        ">= 0, needle_length >= 0, needle_aspect >= 1");
  RefineCoarseReport rep;
  TriMesh cur = mesh;
  Topology own;  // the topology of `cur` once it differs from `mesh`
  const Topology* t = &topo;
  if (p.needle_levels > 0 && p.needle_length > 0) {
    const double ref = median_edge_length(mesh, topo);
    for (int level = 0; level < p.needle_levels; ++level) {
      TriMesh next;
      const int32_t split = split_needles_once(cur, *t, p, ref, next);
      if (split == 0) break;
      rep.needle_splits += split;
      rep.split_edges += split;
      rep.added_triangles += next.num_triangles() - cur.num_triangles();
      ++rep.levels;
      cur = std::move(next);
      own = build_topology(cur);
      t = &own;
    }
  }
  if (p.max_normal_turn_deg > 0) {
    for (int level = 0; level < p.max_levels; ++level) {
      TriMesh next;
      const int32_t split = refine_once(cur, *t, p, next);
      if (split == 0) break;
      ++rep.levels;
      rep.split_edges += split;
      rep.added_triangles += next.num_triangles() - cur.num_triangles();
      cur = std::move(next);
      if (level + 1 < p.max_levels) own = build_topology(cur), t = &own;
    }
  }
  if (report) *report = rep;
  return cur;
}

}  // namespace arbor
