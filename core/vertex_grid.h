// Vertices bucketed on a uniform grid, for queries of the vertices near a point.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

/// Vertex ids bucketed by grid cell (compressed rows): the vertices of cell c are
/// items[start[c]] … items[start[c + 1] − 1], in increasing id. Cell (i, j, k) is
/// c = i + nx·(j + ny·k); cell (0, 0, 0) has its low corner at `origin`.
struct VertexGrid {
  Vec3 origin = Vec3::Zero();
  double cell = 1.0;  ///< edge length of a cell
  int64_t nx = 1, ny = 1, nz = 1;
  std::vector<int32_t> start, items;
  /// The cell index along one axis of coordinate x (axis origin o, n cells), clamped to
  /// [0, n − 1].
  int64_t cell_of(double x, double o, int64_t n) const {
    const int64_t i = static_cast<int64_t>(std::floor((x - o) / cell));
    return std::min<int64_t>(std::max<int64_t>(i, 0), n - 1);
  }
};

/// Buckets every vertex of `m` on a grid over its bounding box with cells of edge `cell`
/// (> 0), enlarged by factors of 1.25 until the grid has at most max(2^18, 4 V) cells.
/// O(V + cells).
VertexGrid build_vertex_grid(const TriMesh& m, double cell);

}  // namespace arbor
