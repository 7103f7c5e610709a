#include "core/orientation.h"

#include "core/components.h"

namespace arbor {
namespace {

std::vector<double> component_volumes(const TriMesh& mesh, const Components& c) {
  std::vector<double> vol(c.count, 0.0);
  const Vec3 o = mesh.points.empty() ? Vec3::Zero() : mesh.points[0];  // for round-off
  for (int32_t t = 0; t < mesh.num_triangles(); ++t) {
    const Tri& f = mesh.triangles[t];
    const Vec3 a = mesh.points[f[0]] - o;
    vol[c.face_component[t]] += a.dot((mesh.points[f[1]] - o).cross(mesh.points[f[2]] - o)) / 6.0;
  }
  return vol;
}

}  // namespace

bool is_outward(const TriMesh& mesh, const Topology& topo) {
  return is_outward(mesh, connected_components(mesh, topo));
}

bool is_outward(const TriMesh& mesh, const Components& components) {
  for (double v : component_volumes(mesh, components))
    if (!(v > 0)) return false;
  return true;
}

int32_t orient_outward(TriMesh& mesh, Topology& topo) {
  const Components c = connected_components(mesh, topo);
  const std::vector<double> vol = component_volumes(mesh, c);
  int32_t flipped = 0;
  for (double v : vol) flipped += (v < 0);
  if (flipped == 0) return 0;
  for (int32_t t = 0; t < mesh.num_triangles(); ++t)
    if (vol[c.face_component[t]] < 0) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
  topo = build_topology(mesh);
  return flipped;
}

}  // namespace arbor
