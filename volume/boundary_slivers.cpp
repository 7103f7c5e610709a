#include "volume/boundary_slivers.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>

#include "core/errors.h"
#include "core/log.h"
#include "volume/quality.h"

namespace arbor {
namespace {

std::string fmt(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double tet_min_dihedral(const TetMesh& m, int32_t t) {
  const auto& k = m.tets[t];
  double lo, hi;
  tet_dihedral_range_deg(m.points[k[0]], m.points[k[1]], m.points[k[2]], m.points[k[3]], lo, hi);
  return lo;
}

// Tets below the target and the smallest dihedral angle of the mesh.
std::pair<int64_t, double> below_and_min(const TetMesh& m, double target_deg) {
  int64_t n = 0;
  double lo = 180;
  for (int32_t t = 0; t < static_cast<int32_t>(m.tets.size()); ++t) {
    const double d = tet_min_dihedral(m, t);
    n += d < target_deg;
    lo = std::min(lo, d);
  }
  return {n, lo};
}

// With -Y the surface's vertices keep their indices in the tet mesh: v is one of them.
bool kept_surface_vertex(const TetMesh& mesh, const TriMesh& surface, int32_t v) {
  return v < surface.num_vertices() && mesh.points[v] == surface.points[v];
}

using Edge = std::pair<int32_t, int32_t>;
Edge edge(int32_t a, int32_t b) { return a < b ? Edge{a, b} : Edge{b, a}; }

}  // namespace

int64_t flip_roof_slivers(TriMesh& surface, const TetMesh& mesh,
                          const std::vector<BoundarySliver>& slivers, double max_turn_deg) {
  const bool labelled = surface.has_labels();
  // The surface triangles at the slivers' corners: one pass, not an index of the surface.
  std::vector<char> corner(surface.points.size(), 0);
  for (const BoundarySliver& b : slivers)
    for (int32_t v : mesh.tets[b.tet])
      if (kept_surface_vertex(mesh, surface, v)) corner[v] = 1;
  std::vector<std::vector<int32_t>> at(surface.points.size());
  for (int32_t t = 0; t < surface.num_triangles(); ++t)
    for (int32_t v : surface.triangles[t])
      if (corner[v]) at[v].push_back(t);
  auto has = [&](int32_t t, int32_t v) {
    const Tri& f = surface.triangles[t];
    return f[0] == v || f[1] == v || f[2] == v;
  };
  // The triangle with corners x, y, z now, or -1. A flipped triangle stays in the lists
  // of its old corners (so it is found by the corners it kept), and is never flipped again.
  auto triangle = [&](int32_t x, int32_t y, int32_t z) {
    for (int32_t t : at[x])
      if (has(t, x) && has(t, y) && has(t, z)) return t;
    return -1;
  };
  auto is_edge = [&](int32_t x, int32_t y) {
    for (int32_t v : {x, y})
      for (int32_t t : at[v])
        if (has(t, x) && has(t, y)) return true;
    return false;
  };
  auto normal = [&](const Tri& f) {
    return Vec3((surface.points[f[1]] - surface.points[f[0]])
                    .cross(surface.points[f[2]] - surface.points[f[0]])
                    .normalized());
  };
  auto runs = [](const Tri& f, int32_t x, int32_t y) {
    for (int i = 0; i < 3; ++i)
      if (f[i] == x && f[(i + 1) % 3] == y) return true;
    return false;
  };
  const double min_cos = std::cos(max_turn_deg * M_PI / 180.0);
  std::vector<char> touched(surface.triangles.size(), 0);
  int64_t flips = 0;
  for (const BoundarySliver& b : slivers) {
    const auto& k = mesh.tets[b.tet];
    if (!std::all_of(k.begin(), k.end(), [&](int32_t v) { return corner[v]; })) continue;
    // The tet's faces that are surface triangles (face i leaves out corner i).
    std::vector<int> faces;
    std::array<int32_t, 4> tri_of{-1, -1, -1, -1};
    for (int i = 0; i < 4; ++i) {
      tri_of[i] = triangle(k[(i + 1) % 4], k[(i + 2) % 4], k[(i + 3) % 4]);
      if (tri_of[i] >= 0) faces.push_back(i);
    }
    if (faces.size() != 2) continue;
    // The surface triangles (b, p, q) and (a, p, q) leave out a = k[faces[0]] and
    // b = k[faces[1]]: the tet's other two faces (a, b, p) and (a, b, q) replace them, and
    // the tet falls outside the domain (a concave kink where the roof was convex).
    const int32_t va = k[faces[0]], vb = k[faces[1]];
    const int32_t t_b = tri_of[faces[0]], t_a = tri_of[faces[1]];  // (b,p,q), (a,p,q)
    if (touched[t_a] || touched[t_b]) continue;
    if (labelled && surface.face_labels[t_a] != surface.face_labels[t_b]) continue;
    if (is_edge(va, vb)) continue;
    std::array<int32_t, 2> pq{-1, -1};
    for (int i = 0, n = 0; i < 4; ++i)
      if (i != faces[0] && i != faces[1]) pq[n++] = k[i];
    const Vec3 na = normal(surface.triangles[t_a]), nb = normal(surface.triangles[t_b]);
    if (na.dot(nb) < min_cos) continue;  // a shallow roof only
    // The new triangles run along (a, p) and (a, q) as (a, p, q) does: the neighbours
    // across those edges stay consistently oriented.
    const Tri& old_a = surface.triangles[t_a];
    const Tri n1 = runs(old_a, va, pq[0]) ? Tri{va, pq[0], vb} : Tri{pq[0], va, vb};
    const Tri n2 = runs(old_a, va, pq[1]) ? Tri{va, pq[1], vb} : Tri{pq[1], va, vb};
    if (!(normal(n1).dot(na + nb) > 0 && normal(n2).dot(na + nb) > 0)) continue;
    surface.triangles[t_a] = n1;
    surface.triangles[t_b] = n2;
    touched[t_a] = touched[t_b] = 1;
    ++flips;
  }
  return flips;
}

std::vector<BoundarySliver> find_boundary_slivers(const TetMesh& m, double target_deg) {
  std::vector<char> on_boundary(m.points.size(), 0);
  for (const Tri& f : m.boundary_faces)
    for (int32_t v : f) on_boundary[v] = 1;
  std::vector<BoundarySliver> out;
  for (int32_t t = 0; t < static_cast<int32_t>(m.tets.size()); ++t) {
    const auto& k = m.tets[t];
    if (!(on_boundary[k[0]] && on_boundary[k[1]] && on_boundary[k[2]] && on_boundary[k[3]]))
      continue;
    const double d = tet_min_dihedral(m, t);
    if (d >= target_deg) continue;
    const Vec3 c = 0.25 * (m.points[k[0]] + m.points[k[1]] + m.points[k[2]] + m.points[k[3]]);
    out.push_back({t, c, d});
  }
  return out;
}

int64_t split_surface_around(TriMesh& s, std::vector<double>& sizes,
                             const std::vector<int32_t>& around, int rings) {
  const int32_t nv = s.num_vertices(), nt = s.num_triangles();
  std::vector<char> near(nv, 0);
  for (int32_t v : around) {
    if (v < 0 || v >= nv)
      throw InvalidInput("split_surface_around: vertex " + std::to_string(v) + " out of range");
    near[v] = 1;
  }
  // Grow the vertex set by rings − 1 edge rings.
  for (int ring = 1; ring < rings; ++ring) {
    std::vector<char> grown = near;
    for (const Tri& f : s.triangles)
      if (near[f[0]] || near[f[1]] || near[f[2]]) grown[f[0]] = grown[f[1]] = grown[f[2]] = 1;
    near.swap(grown);
  }
  std::vector<Edge> marked;
  for (const Tri& f : s.triangles)
    if (near[f[0]] || near[f[1]] || near[f[2]])
      for (int i = 0; i < 3; ++i) marked.push_back(edge(f[i], f[(i + 1) % 3]));
  std::sort(marked.begin(), marked.end());
  marked.erase(std::unique(marked.begin(), marked.end()), marked.end());
  if (marked.empty()) return 0;

  const bool sized = static_cast<int32_t>(sizes.size()) == nv;
  for (const Edge& e : marked) {
    s.points.push_back(0.5 * (s.points[e.first] + s.points[e.second]));
    if (sized) sizes.push_back(0.5 * (sizes[e.first] + sizes[e.second]));
  }
  auto mid = [&](int32_t a, int32_t b) {
    const auto it = std::lower_bound(marked.begin(), marked.end(), edge(a, b));
    return it != marked.end() && *it == edge(a, b) ? nv + static_cast<int32_t>(it - marked.begin())
                                                   : -1;
  };
  const bool labelled = s.has_labels();
  std::vector<Tri> tris;
  std::vector<int32_t> labels;
  tris.reserve(static_cast<size_t>(nt) + 3 * marked.size());
  for (int32_t t = 0; t < nt; ++t) {
    const Tri f = s.triangles[t];
    const int32_t label = labelled ? s.face_labels[t] : 0;
    const std::array<int32_t, 3> m{mid(f[0], f[1]), mid(f[1], f[2]), mid(f[2], f[0])};
    const int count = (m[0] >= 0) + (m[1] >= 0) + (m[2] >= 0);
    auto add = [&](int32_t a, int32_t b, int32_t c) {
      tris.push_back({a, b, c});
      labels.push_back(label);
    };
    if (count == 0) {
      add(f[0], f[1], f[2]);
    } else if (count == 3) {
      add(f[0], m[0], m[2]);
      add(f[1], m[1], m[0]);
      add(f[2], m[2], m[1]);
      add(m[0], m[1], m[2]);
    } else {
      // Rotate so that edge 0 is split (one split edge), or edges 0 and 1 are (two).
      int s0 = 0;
      if (count == 1) {
        while (m[s0] < 0) ++s0;
      } else {
        while (m[(s0 + 2) % 3] >= 0) ++s0;  // edge s0 + 2 is the one not split
      }
      const int32_t v0 = f[s0], v1 = f[(s0 + 1) % 3], v2 = f[(s0 + 2) % 3];
      const int32_t m01 = m[s0];
      if (count == 1) {
        add(v0, m01, v2);
        add(m01, v1, v2);
      } else {
        const int32_t m12 = m[(s0 + 1) % 3];
        add(m01, v1, m12);
        const double d_m01_v2 = (s.points[m01] - s.points[v2]).squaredNorm();
        const double d_v0_m12 = (s.points[v0] - s.points[m12]).squaredNorm();
        if (d_m01_v2 <= d_v0_m12) {
          add(v0, m01, v2);
          add(m01, m12, v2);
        } else {
          add(v0, m01, m12);
          add(v0, m12, v2);
        }
      }
    }
  }
  s.triangles.swap(tris);
  if (labelled) s.face_labels.swap(labels);
  return static_cast<int64_t>(marked.size());
}

BoundarySliverResult remove_boundary_slivers(TetMesh& mesh, std::vector<int32_t>& neighbours,
                                             TriMesh& surface, std::vector<double>& sizes,
                                             SliverResult& sliver, const VolumeParams& p,
                                             const SliverParams& sp) {
  BoundarySliverResult r;
  std::vector<BoundarySliver> found = find_boundary_slivers(mesh, sp.target_deg);
  r.before = r.after = static_cast<int64_t>(found.size());
  auto remaining = [&r](const std::vector<BoundarySliver>& left) {
    r.after = static_cast<int64_t>(left.size());
    r.remaining.clear();
    for (const BoundarySliver& b : left) r.remaining.push_back(b.centroid);
  };
  remaining(found);
  if (found.empty() || !p.preserve_surface || p.boundary_sliver_retries <= 0 ||
      static_cast<int64_t>(found.size()) > p.boundary_sliver_max)
    return r;
  // Other tets below the target that the sliver pass could not raise stay whatever a
  // retry does: each retry is a whole TetGen run (minutes on a large tree), so none is made.
  if (sliver.bad_after > static_cast<int64_t>(found.size())) {
    r.others_left = sliver.bad_after - static_cast<int64_t>(found.size());
    return r;
  }

  std::pair<int64_t, double> best = below_and_min(mesh, sp.target_deg);
  // The surface, sizes and mesh of the last try (the next retry refines that surface).
  TriMesh tried = surface;
  std::vector<double> tried_sizes = sizes;
  TetMesh current = mesh;
  std::vector<int32_t> current_neighbours;
  for (int retry = 1; retry <= p.boundary_sliver_retries && !found.empty(); ++retry) {
    // With -Y the surface vertices keep their indices in the tet mesh.
    std::vector<int32_t> corners;
    for (const BoundarySliver& b : found)
      for (int32_t v : current.tets[b.tet])
        if (kept_surface_vertex(current, tried, v)) corners.push_back(v);
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    if (corners.empty()) break;
    const int64_t flipped =
        p.boundary_sliver_flip_deg > 0
            ? flip_roof_slivers(tried, current, found, p.boundary_sliver_flip_deg)
            : 0;
    const int64_t split =
        flipped > 0 ? 0 : split_surface_around(tried, tried_sizes, corners, retry);
    if (flipped == 0 && split == 0) break;
    r.roofs_flipped += flipped;
    r.edges_split += split;
    ++r.retries;
    log_info("volume: " + std::to_string(found.size()) +
             " tets with all four corners on the surface are below " + fmt(sp.target_deg) +
             " deg; retry " + std::to_string(retry) + ": " +
             (flipped > 0 ? std::to_string(flipped) + " surface edges flipped under them"
                          : std::to_string(split) + " surface edges split around them") +
             ", TetGen again");
    SliverResult s;
    try {
      current = tetrahedralize_surface(tried, p, tried_sizes, &current_neighbours);
      s = improve_slivers(current, sp, &current_neighbours);
    } catch (const std::exception& e) {
      log_warning("volume: retry " + std::to_string(retry) +
                  " on the refined surface failed, keeping the best mesh so far: " + e.what());
      break;
    }
    found = find_boundary_slivers(current, sp.target_deg);
    const std::pair<int64_t, double> got = below_and_min(current, sp.target_deg);
    log_info("volume: retry " + std::to_string(retry) + ": " + std::to_string(got.first) +
             " tets below " + fmt(sp.target_deg) + " deg (" + std::to_string(found.size()) +
             " with all corners on the surface), smallest dihedral " + fmt(got.second) + " deg");
    if (got.second > best.second || (got.second == best.second && got.first < best.first)) {
      best = got;
      mesh = current;
      neighbours = current_neighbours;
      surface = tried;
      sizes = tried_sizes;
      sliver = s;
      r.kept_retry = retry;
      remaining(found);
    } else {
      // Refining a surface that came out worse makes it worse again (thin_ridged seed 1:
      // 1 → 2 → 6 → 49 such tets over three retries, 32 s; 17 s stopping after the first).
      break;
    }
  }
  return r;
}

}  // namespace arbor
