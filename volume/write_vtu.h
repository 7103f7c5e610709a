// VTK XML unstructured grid in the layout vmtkmeshgenerator writes (DESIGN.md §4).
#pragma once

#include <string>

#include "volume/tet_mesh.h"

namespace arbor {

/// Writes `path` (.vtu): all points, the tetrahedra (VTK_TETRA) followed by the boundary
/// triangles (VTK_TRIANGLE, outward), cell data Int32 "CellEntityIds" = 0 for the tets
/// and the surface id for the triangles. Appended raw binary (no base64, no compression),
/// Int32 connectivity when it fits, atomic (no partial file).
/// Throws InvalidInput for an inconsistent mesh (validate_tet_mesh), IoError naming the
/// path when it cannot be written. O(P + T + F).
void write_vtu(const TetMesh& m, const std::string& path);

}  // namespace arbor
