#include "core/select.h"

namespace arbor {

TriMesh select_triangles(const TriMesh& mesh, const std::vector<char>& keep,
                         std::vector<int32_t>* vertex_map) {
  std::vector<int32_t> map(mesh.points.size(), -1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    if (keep[t])
      for (int32_t v : mesh.triangles[t]) map[v] = 0;
  TriMesh out;
  for (size_t v = 0; v < map.size(); ++v)
    if (map[v] == 0) {
      map[v] = static_cast<int32_t>(out.points.size());
      out.points.push_back(mesh.points[v]);
    }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (!keep[t]) continue;
    const Tri& f = mesh.triangles[t];
    out.triangles.push_back({map[f[0]], map[f[1]], map[f[2]]});
    if (mesh.has_labels()) out.face_labels.push_back(mesh.face_labels[t]);
  }
  if (vertex_map) *vertex_map = std::move(map);
  return out;
}

TriMesh compact_vertices(const TriMesh& mesh) {
  return select_triangles(mesh, std::vector<char>(mesh.triangles.size(), 1));
}

}  // namespace arbor
