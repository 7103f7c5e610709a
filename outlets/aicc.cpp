#include "outlets/aicc.h"

#include <algorithm>
#include <cmath>

#include "core/geometry.h"

namespace arbor {

IccField compute_icc(const TriMesh& mesh, const Curvatures& curv) {
  const int32_t nv = mesh.num_vertices();
  IccField f;
  f.irc.resize(nv);
  f.center.resize(nv);
  f.weight = vertex_areas(mesh);
  for (int32_t v = 0; v < nv; ++v) {
    const double kp = std::min({curv.k1[v], curv.k2[v], -1e-100});
    f.irc[v] = 1.0 / std::abs(kp);
    f.center[v] = mesh.points[v] - f.irc[v] * curv.normals[v];
    f.weight[v] *= kp * kp;
  }
  return f;
}

bool average_icc(const TriMesh& mesh, const Curvatures& curv, const IccField& icc,
                 const int32_t* vertices, size_t count, const Vec3* previous, Vec3* out) {
  Vec3 s = Vec3::Zero();
  double ws = 0;
  for (size_t i = 0; i < count; ++i) {
    const int32_t v = vertices[i];
    if (previous && curv.normals[v].dot(*previous - mesh.points[v]) >= 0) continue;
    if (!(icc.irc[v] < 1e30)) continue;  // flat: the centre is at infinity
    const double w = icc.weight[v];
    s += w * icc.center[v];
    ws += w;
  }
  if (!(ws > 0) || !std::isfinite(ws)) return false;
  *out = s / ws;
  return true;
}

}  // namespace arbor
