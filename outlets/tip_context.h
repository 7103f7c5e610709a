// Shared, read-only data of one outlet search and the scratch arrays of the patch walks.
#pragma once

#include <cstdint>
#include <vector>

#include "core/components.h"
#include "core/topology.h"
#include "outlets/aicc.h"
#include "outlets/curvature.h"

namespace arbor {

/// Everything the per-seed steps read. Built once per surface by make_tip_context.
struct TipContext {
  const TriMesh* mesh = nullptr;
  const Topology* topo = nullptr;
  Curvatures curv;
  IccField icc;
  bool smooth_cut_normals = true;          ///< see OutletParams::smooth_cut_normals
  std::vector<int32_t> vertex_component;   ///< component id per vertex (-1 unused)
  std::vector<double> component_min_side;  ///< smallest bounding-box side per component
  std::vector<double> component_diagonal;  ///< bounding-box diagonal per component
  double edge = 0;  ///< median edge length (of a sample of ≤ 100k triangles)
};

/// Unit facet normal of triangle t (computed on the fly: no per-triangle arrays).
Vec3 facet_normal(const TipContext& ctx, int32_t t);

/// Normal of triangle t used along cuts and rims: the mean of its vertices' fitted
/// normals with smooth_cut_normals, else the facet normal.
Vec3 cut_face_normal(const TipContext& ctx, int32_t t);

/// Computes curvatures (parallel, `threads` 0 = all), ICCs, face normals and component
/// boxes. With `smooth_cut_normals` the normal of a triangle along a cut is the mean of
/// its vertices' fitted normals, otherwise its facet normal. Precondition: closed
/// manifold `mesh` with `topo`. O(V + T).
TipContext make_tip_context(const TriMesh& mesh, const Topology& topo, int threads,
                            bool smooth_cut_normals = true);

/// The same with the components already computed (connected_components(mesh, topo)).
TipContext make_tip_context(const TriMesh& mesh, const Topology& topo, const Components& comp,
                            int threads, bool smooth_cut_normals = true);

/// Stamp arrays so that a walk over a patch costs time proportional to the patch.
struct Workspace {
  std::vector<uint32_t> vmark, vmark2, tmark, tmark2;
  std::vector<int32_t> vcount;
  uint32_t epoch = 0;
  std::vector<int32_t> queue;

  explicit Workspace(const TriMesh& m)
      : vmark(m.points.size(), 0),
        vmark2(m.points.size(), 0),
        tmark(m.triangles.size(), 0),
        tmark2(m.triangles.size(), 0),
        vcount(m.points.size(), 0) {}
  /// Makes sure `count` fresh stamps follow without a wrap-around (which clears the
  /// arrays, and with them marks a caller keeps across calls).
  void reserve_stamps(uint32_t count) {
    if (epoch > UINT32_MAX - count) {
      epoch = UINT32_MAX;
      next();
    }
  }
  /// A fresh stamp value (clears the arrays on wrap-around).
  uint32_t next() {
    if (++epoch == 0) {
      std::fill(vmark.begin(), vmark.end(), 0u);
      std::fill(vmark2.begin(), vmark2.end(), 0u);
      std::fill(tmark.begin(), tmark.end(), 0u);
      std::fill(tmark2.begin(), tmark2.end(), 0u);
      epoch = 1;
    }
    return epoch;
  }
};

/// Calls f(t, k, o, length) for every edge k of a patch's triangle t (the triangles `tris`,
/// marked `stamp` in ws.tmark) whose triangle across, he_face(o), is not in the patch: its
/// border, half-edge 3t + k, o the opposite half-edge (whose triangle's third vertex is
/// triangles[he_face(o)][(o % 3 + 2) % 3]). O(|tris|).
template <class F>
void for_each_patch_border_edge(const TriMesh& mesh, const Topology& topo, const Workspace& ws,
                                const std::vector<int32_t>& tris, uint32_t stamp, F&& f) {
  for (int32_t t : tris)
    for (int k = 0; k < 3; ++k) {
      const int32_t o = topo.opposite[3 * t + k];
      if (ws.tmark[he_face(o)] == stamp) continue;
      const Tri& tri = mesh.triangles[t];
      f(t, k, o, (mesh.points[tri[k]] - mesh.points[tri[(k + 1) % 3]]).norm());
    }
}

/// Euler characteristic V − E + F of a set of distinct triangles of a closed manifold.
/// Uses ws.tmark2 / ws.vmark2 with a fresh stamp. O(count).
int64_t patch_euler(const TriMesh& mesh, const Topology& topo, Workspace& ws,
                    const std::vector<int32_t>& tris);

}  // namespace arbor
