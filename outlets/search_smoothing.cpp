#include "outlets/search_smoothing.h"

#include <algorithm>

#include "checks/self_intersection.h"
#include "core/volume_smooth.h"
#include "outlets/open_ends.h"

namespace arbor {

SurfaceRoughness measure_roughness(const TriMesh& mesh, const Topology& topo, bool has_hole_fans) {
  const int32_t nt = mesh.num_triangles();
  auto counted = [&](int32_t t) {
    return !(has_hole_fans && mesh.has_labels() && mesh.face_labels[t] == kHoleFanLabel);
  };
  std::vector<Vec3> n(nt);
  std::vector<double> length;
  length.reserve(3 * static_cast<size_t>(nt));
  for (int32_t t = 0; t < nt; ++t) {
    const Tri& f = mesh.triangles[t];
    n[t] = (mesh.points[f[1]] - mesh.points[f[0]]).cross(mesh.points[f[2]] - mesh.points[f[0]]);
    if (counted(t))
      for (int k = 0; k < 3; ++k)
        length.push_back((mesh.points[f[(k + 1) % 3]] - mesh.points[f[k]]).norm());
  }
  SurfaceRoughness s;
  int64_t edges = 0, folded = 0;
  for (int32_t t = 0; t < nt; ++t) {
    if (!counted(t)) continue;
    for (int k = 0; k < 3; ++k) {
      const int32_t o = topo.opposite[3 * t + k];
      if (o < 0) continue;
      const int32_t u = he_face(o);
      if (u < t || !counted(u)) continue;  // each interior edge once
      ++edges;
      folded += n[t].dot(n[u]) < 0;
    }
  }
  if (edges > 0) s.fold_share = static_cast<double>(folded) / static_cast<double>(edges);
  if (!length.empty()) {
    std::nth_element(length.begin(), length.begin() + length.size() / 2, length.end());
    const double median = length[length.size() / 2];
    s.median_edge = median;
    const auto long_edges =
        std::count_if(length.begin(), length.end(), [&](double l) { return l > 3.0 * median; });
    s.long_edge_share = static_cast<double>(long_edges) / static_cast<double>(length.size());
  }
  return s;
}

bool search_needs_smoothing(const SurfaceRoughness& s, const OutletParams& p) {
  return p.search_smoothing_sweeps > 0 && s.fold_share > p.search_smoothing_fold_share &&
         s.long_edge_share <= p.search_smoothing_long_edge_share;
}

double tip_radius_bound(const SurfaceRoughness& s, const OutletParams& p) {
  if (!(s.long_edge_share <= p.search_smoothing_long_edge_share) ||
      !(s.fold_share <= p.search_smoothing_fold_share))
    return p.min_tip_radius;
  return std::max(p.min_tip_radius, p.min_tip_radius_median_edges * s.median_edge);
}

TriMesh smoothed_for_search(const TriMesh& mesh, const Topology& topo, int sweeps,
                            bool has_hole_fans) {
  TriMesh copy = mesh;
  volume_conserving_smooth(copy, topo, sweeps, 0.5);
  if (has_hole_fans && mesh.has_labels())
    for (int32_t t = 0; t < mesh.num_triangles(); ++t)
      if (mesh.face_labels[t] == kHoleFanLabel)
        for (int32_t v : mesh.triangles[t]) copy.points[v] = mesh.points[v];
  return copy;
}

int32_t take_wall_from_copy(const TriMesh& given, const Topology& topo, const TriMesh& copy,
                            const std::vector<RejectedCut>& rejected,
                            const std::vector<int32_t>& tip_of_cut, double radii,
                            const std::string& what, TriMesh* walled) {
  TriMesh& surface = *walled;
  surface = given;
  int32_t taken = 0;
  std::vector<int32_t> moved, near;
  std::vector<Vec3> was;
  std::vector<char> focus(surface.num_triangles(), 0);
  for (const RejectedCut& c : rejected) {
    if (tip_of_cut[c.cut] < 0) continue;  // an open end's cut
    const double reach2 = (radii * c.radius) * (radii * c.radius);
    moved.clear(), was.clear();
    for (int32_t v = 0; v < given.num_vertices(); ++v)
      if ((given.points[v] - c.center).squaredNorm() <= reach2)
        moved.push_back(v), was.push_back(surface.points[v]);
    for (int32_t t : near) focus[t] = 0;
    near.clear();
    for (int32_t v : moved)
      for_each_outgoing(surface, topo, v, [&](int32_t h) {
        if (!focus[he_face(h)]) focus[he_face(h)] = 1, near.push_back(he_face(h));
      });
    const size_t crossing_before = find_self_intersections_near(surface, focus, what).size();
    for (int32_t v : moved) surface.points[v] = copy.points[v];
    if (find_self_intersections_near(surface, focus, what).size() > crossing_before) {
      for (size_t i = 0; i < moved.size(); ++i) surface.points[moved[i]] = was[i];
      continue;
    }
    ++taken;
  }
  return taken;
}

}  // namespace arbor
