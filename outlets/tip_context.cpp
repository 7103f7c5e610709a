#include "outlets/tip_context.h"

#include <algorithm>

#include "core/components.h"
#include "core/geometry.h"

namespace arbor {

TipContext make_tip_context(const TriMesh& mesh, const Topology& topo, int threads,
                            bool smooth_cut_normals) {
  return make_tip_context(mesh, topo, connected_components(mesh, topo), threads,
                          smooth_cut_normals);
}

TipContext make_tip_context(const TriMesh& mesh, const Topology& topo, const Components& comp,
                            int threads, bool smooth_cut_normals) {
  TipContext c;
  c.mesh = &mesh;
  c.topo = &topo;
  c.curv = compute_curvatures(mesh, topo, threads, /*with_directions=*/false);
  c.icc = compute_icc(mesh, c.curv);
  c.smooth_cut_normals = smooth_cut_normals;
  c.vertex_component.assign(mesh.points.size(), -1);
  std::vector<BoundingBox> box(comp.count);
  for (int32_t t = 0; t < mesh.num_triangles(); ++t)
    for (int32_t v : mesh.triangles[t]) {
      c.vertex_component[v] = comp.face_component[t];
      box[comp.face_component[t]].extend(mesh.points[v]);
    }
  for (const BoundingBox& b : box) {
    c.component_min_side.push_back(b.size().minCoeff());
    c.component_diagonal.push_back(b.diagonal());
  }
  // Median edge length from a deterministic sample of at most ~100k triangles.
  {
    const int32_t nt = mesh.num_triangles();
    const int32_t stride = std::max<int32_t>(1, nt / 100000);
    std::vector<double> len;
    len.reserve(3 * (nt / stride + 1));
    for (int32_t t = 0; t < nt; t += stride) {
      const Tri& f = mesh.triangles[t];
      for (int k = 0; k < 3; ++k)
        len.push_back((mesh.points[f[k]] - mesh.points[f[(k + 1) % 3]]).norm());
    }
    auto mid = len.begin() + len.size() / 2;
    std::nth_element(len.begin(), mid, len.end());
    c.edge = len.empty() ? 0.0 : *mid;
  }
  return c;
}

Vec3 facet_normal(const TipContext& ctx, int32_t t) {
  const Vec3 n = triangle_normal2(*ctx.mesh, t);
  const double l = n.norm();
  return l > 0 ? Vec3(n / l) : Vec3::Zero();
}

Vec3 cut_face_normal(const TipContext& ctx, int32_t t) {
  if (!ctx.smooth_cut_normals) return facet_normal(ctx, t);
  const Tri& f = ctx.mesh->triangles[t];
  const Vec3 s = ctx.curv.normals[f[0]] + ctx.curv.normals[f[1]] + ctx.curv.normals[f[2]];
  const double l = s.norm();
  return l > 0 ? Vec3(s / l) : facet_normal(ctx, t);
}

int64_t patch_euler(const TriMesh& mesh, const Topology& topo, Workspace& ws,
                    const std::vector<int32_t>& tris) {
  const uint32_t s = ws.next();
  for (int32_t t : tris) ws.tmark2[t] = s;
  int64_t V = 0, B = 0;
  for (int32_t t : tris)
    for (int k = 0; k < 3; ++k) {
      const int32_t v = mesh.triangles[t][k];
      if (ws.vmark2[v] != s) ws.vmark2[v] = s, ++V;
      const int32_t o = topo.opposite[3 * t + k];
      if (o < 0 || ws.tmark2[he_face(o)] != s) ++B;
    }
  const int64_t F = static_cast<int64_t>(tris.size());
  const int64_t E = (3 * F + B) / 2;
  return V - E + F;
}

}  // namespace arbor
