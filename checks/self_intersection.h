// Self-intersection checks (CGAL Polygon_mesh_processing on a Surface_mesh), shared by the
// smoothing, the outlet capping and the volume stage.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

/// The first intersecting pair of triangles found, if any.
struct SelfIntersection {
  bool found = false;
  int32_t triangle_a = -1, triangle_b = -1;  ///< a == b: a degenerate (zero-area) triangle
  Vec3 where = Vec3::Zero();                 ///< a point of the intersection (approximate)
};

/// Two triangle indices (a <= b; a == b: triangle a is degenerate).
using TrianglePair = std::pair<int32_t, int32_t>;

/// Finds one pair of triangles that intersect other than in a shared edge or vertex
/// (exact predicates: CGAL Polygon_mesh_processing::self_intersections with a box
/// intersection sweep, stopped at the first pair). Degenerate triangles are reported
/// first. Deterministic for a given triangle order. Precondition: validate_mesh passes
/// and the mesh is manifold (build_topology succeeds). O(T log T) typical.
SelfIntersection find_self_intersection(const TriMesh& mesh);

/// Throws InvalidInput "<what>: input surface self-intersects near (x, y, z) (triangles a
/// and b)" for the pair find_self_intersection finds, or "<what>: triangle t is degenerate
/// (zero area) at (x, y, z)". Triangles sharing an edge or a vertex intersect only when
/// they overlap beyond it (CGAL's definition). Used by capping and by the volume stage
/// before TetGen. O(T log T).
void require_no_self_intersection(const TriMesh& mesh, const std::string& what);

/// The same check restricted to pairs involving a triangle with focus[t] != 0: those
/// triangles and every triangle whose bounding box overlaps one of theirs are checked
/// against each other; the first pair in lexicographic order is reported. O(T) for the selection,
/// then O(S log S) for the S selected.
void require_no_self_intersection_near(const TriMesh& mesh, const std::vector<char>& focus,
                                       const std::string& what);

/// The pair require_no_self_intersection_near reports, without throwing (`what` names the
/// mesh if a triangle cannot be added). Same cost.
SelfIntersection find_self_intersection_near(const TriMesh& mesh, const std::vector<char>& focus,
                                             const std::string& what);

/// Every intersecting pair that involves a focus triangle (selected as for
/// find_self_intersection_near), sorted and without repeats. Used where each offending
/// part must be named (a cap that fails is retried or left out, not fatal). Same cost.
std::vector<TrianglePair> find_self_intersections_near(const TriMesh& mesh,
                                                       const std::vector<char>& focus,
                                                       const std::string& what);

/// Every intersecting pair of the whole surface, sorted and without repeats (throws
/// InvalidInput naming `what` and a triangle when the surface is not manifold).
/// O(T log T + pairs).
std::vector<TrianglePair> find_self_intersections(const TriMesh& mesh, const std::string& what);

/// The one-line message for a found pair: "<what>: input surface self-intersects near
/// (x, y, z) (triangles a and b)" or "<what>: triangle t is degenerate (zero area) at …".
std::string describe_self_intersection(const SelfIntersection& s, const std::string& what);

}  // namespace arbor
