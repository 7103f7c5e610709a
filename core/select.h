// Editing by building a new mesh: select triangles, compact the vertices.
#pragma once

#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

/// A new mesh with the triangles t where keep[t] != 0 (labels carried), and only the
/// vertices they use, in their original order. O(V + T).
/// If `vertex_map` is given it receives old → new vertex index (-1 when dropped).
TriMesh select_triangles(const TriMesh& mesh, const std::vector<char>& keep,
                         std::vector<int32_t>* vertex_map = nullptr);

/// Drops vertices no triangle uses. O(V + T).
TriMesh compact_vertices(const TriMesh& mesh);

}  // namespace arbor
