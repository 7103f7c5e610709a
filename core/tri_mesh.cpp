#include "core/tri_mesh.h"

#include <cmath>
#include <sstream>

#include "core/errors.h"

namespace arbor {

void validate_mesh(const TriMesh& mesh, const std::string& what) {
  if (mesh.triangles.empty() || mesh.points.empty())
    throw InvalidInput(what + ": the surface is empty (no triangles)");
  for (size_t i = 0; i < mesh.points.size(); ++i) {
    const Vec3& p = mesh.points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      std::ostringstream os;
      os << what << ": vertex " << i << " has a non-finite coordinate (" << p.x() << ", " << p.y()
         << ", " << p.z() << ")";
      throw InvalidInput(os.str());
    }
  }
  const int32_t nv = mesh.num_vertices();
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Tri& f = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (f[k] < 0 || f[k] >= nv) {
        std::ostringstream os;
        os << what << ": triangle " << t << " refers to vertex " << f[k] << " but there are " << nv
           << " vertices";
        throw InvalidInput(os.str());
      }
    }
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
      std::ostringstream os;
      os << what << ": triangle " << t << " is degenerate (vertices " << f[0] << ", " << f[1]
         << ", " << f[2] << ")";
      throw InvalidInput(os.str());
    }
  }
  if (!mesh.face_labels.empty() && mesh.face_labels.size() != mesh.triangles.size())
    throw InvalidInput(what + ": " + std::to_string(mesh.face_labels.size()) + " face labels for " +
                       std::to_string(mesh.triangles.size()) + " triangles");
}

}  // namespace arbor
