// Self-intersection checks (CGAL Polygon_mesh_processing on a Surface_mesh).
#pragma once

#include <string>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

/// Throws InvalidInput "<what>: triangles a and b intersect near (x, y, z)" for the pair
/// (a < b) of intersecting triangles that comes first in lexicographic order, the point
/// being the centroid of a. Triangles sharing an edge or a vertex intersect only when they
/// overlap beyond it (CGAL's definition). Precondition: a valid manifold mesh (else
/// InvalidInput naming the triangle that could not be added). O(T log T).
void require_no_self_intersection(const TriMesh& mesh, const std::string& what);

/// The same check restricted to pairs involving a triangle with focus[t] != 0: those
/// triangles and every triangle whose bounding box overlaps one of theirs are checked
/// against each other. O(T) for the selection, then O(S log S) for the S selected.
void require_no_self_intersection_near(const TriMesh& mesh, const std::vector<char>& focus,
                                       const std::string& what);

}  // namespace arbor
