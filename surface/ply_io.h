// Stanford PLY surfaces with a per-face "CellEntityIds" property (VTK's PLY reader and
// writer in 9.1 drop integer face properties, so PLY is read and written here).
#pragma once

#include <string>

#include "core/tri_mesh.h"

namespace arbor {

/// Reads ascii, binary_little_endian or binary_big_endian PLY 1.0: element "vertex"
/// (properties x, y, z of any numeric type), element "face" (list "vertex_indices" or
/// "vertex_index"; polygons fan-triangulated, so they should be convex) with an optional
/// integer scalar "CellEntityIds" that becomes face_labels; other elements and properties
/// are skipped. No merging, no validation. Throws IoError "<path>: ..." for a missing,
/// truncated or malformed file. O(file size).
TriMesh read_ply(const std::string& path);

/// Writes binary_little_endian PLY (double x y z; uchar/int vertex_indices; int
/// CellEntityIds when the mesh has labels) straight to `path` (callers make it atomic).
/// Throws IoError on failure. O(V + T).
void write_ply(const TriMesh& mesh, const std::string& path);

}  // namespace arbor
