#include "volume/tet_mesh.h"

#include <algorithm>
#include <string>

#include "core/errors.h"

namespace arbor {

double tet_volume(const TetMesh& mesh, int64_t t) {
  const auto& k = mesh.tets[t];
  const Vec3& a = mesh.points[k[0]];
  return (mesh.points[k[1]] - a).dot((mesh.points[k[2]] - a).cross(mesh.points[k[3]] - a)) / 6.0;
}

std::vector<int32_t> boundary_ids(const TetMesh& mesh) {
  std::vector<int32_t> ids = mesh.boundary_labels;
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

void validate_tet_mesh(const TetMesh& mesh, const std::string& what) {
  const int64_t np = mesh.num_points();
  if (mesh.tets.empty()) throw InvalidInput(what + ": the mesh has no tetrahedra");
  for (size_t t = 0; t < mesh.tets.size(); ++t)
    for (int32_t v : mesh.tets[t])
      if (v < 0 || v >= np)
        throw InvalidInput(what + ": tetrahedron " + std::to_string(t) + " refers to vertex " +
                           std::to_string(v) + " of " + std::to_string(np));
  const size_t nf = mesh.boundary_faces.size();
  if (mesh.boundary_labels.size() != nf || mesh.boundary_face_tet.size() != nf)
    throw InvalidInput(what + ": " + std::to_string(nf) + " boundary faces but " +
                       std::to_string(mesh.boundary_labels.size()) + " labels and " +
                       std::to_string(mesh.boundary_face_tet.size()) + " owning tets");
  for (size_t f = 0; f < nf; ++f) {
    for (int32_t v : mesh.boundary_faces[f])
      if (v < 0 || v >= np)
        throw InvalidInput(what + ": boundary face " + std::to_string(f) + " refers to vertex " +
                           std::to_string(v) + " of " + std::to_string(np));
    const int32_t t = mesh.boundary_face_tet[f];
    if (t < 0 || t >= mesh.num_tets())
      throw InvalidInput(what + ": boundary face " + std::to_string(f) + " is owned by tet " +
                         std::to_string(t) + " of " + std::to_string(mesh.num_tets()));
  }
}

}  // namespace arbor
