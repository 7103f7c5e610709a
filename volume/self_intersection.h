// Self-intersection test of a triangle surface before it is handed to TetGen.
#pragma once

#include <string>

#include "core/tri_mesh.h"

namespace arbor {

/// The first intersecting pair of triangles found, if any.
struct SelfIntersection {
  bool found = false;
  int32_t triangle_a = -1, triangle_b = -1;  ///< a == b: a degenerate (zero-area) triangle
  Vec3 where = Vec3::Zero();                 ///< a point of the intersection (approximate)
};

/// Finds one pair of triangles that intersect other than in a shared edge or vertex
/// (exact predicates: CGAL Polygon_mesh_processing::self_intersections with a box
/// intersection sweep, stopped at the first pair). Degenerate triangles are reported
/// first. Deterministic for a given triangle order. Precondition: validate_mesh passes
/// and the mesh is manifold (build_topology succeeds). O(T log T) typical.
SelfIntersection find_self_intersection(const TriMesh& mesh);

/// Throws InvalidInput "<what>: input surface self-intersects near (x, y, z) (triangles
/// a and b)" or "<what>: triangle t is degenerate (zero area) at (x, y, z)".
void require_no_self_intersection(const TriMesh& mesh, const std::string& what);

}  // namespace arbor
