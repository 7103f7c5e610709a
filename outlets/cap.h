// Capping of planar rims by constrained Delaunay triangulation with refinement
// (DESIGN.md §3 step 9). CGAL's 2-D triangulation is confined to cap.cpp.
#pragma once

#include <string>
#include <vector>

#include "core/tri_mesh.h"
#include "outlets/truncate.h"

namespace arbor {

struct CapParams {
  double min_angle_deg = 20.0;  ///< refinement bound on the smallest angle of cap triangles
  double size_factor = 1.0;     ///< interior edge length = factor × mean rim edge length
  int lloyd_iterations = 0;     ///< Lloyd smoothing passes over the interior cap vertices
};

/// Closes each rim with a cap in its plane: constrained Delaunay triangulation of the rim
/// polygon (CGAL Constrained_Delaunay_triangulation_2), refined inside only
/// (Delaunay_mesher_no_edge_refinement_2 with Delaunay_mesh_size_criteria_2: shape bound
/// sin²(min_angle_deg), size bound from size_factor), so the rim edges are never split and
/// the cap shares the rim vertices exactly. New points lie in the plane to rounding; cap
/// triangles face the plane normal (outward) and get label cap_labels[k]. The triangles of
/// `truncated` keep their labels (1 when it has none). The result is `truncated` plus the
/// caps (the new points appended after its vertices).
///
/// Refinement points that would encroach a rim edge are dropped, so a triangle touching
/// the rim may stay below min_angle_deg when the rim itself is badly shaped (very short
/// or very long edges; truncate_surface's band step evens them out, keeping rim edges
/// between band.rim_edge and band.long_rim_edge × their mean where it can).
///
/// Preconditions (InvalidInput): rims, planes and cap_labels have the same size; each rim
/// has ≥ 3 distinct valid vertex ids lying on its plane (distance ≤ 1e-9 × bounding box
/// diagonal); each plane normal is non-zero. Throws StageError naming the cap when a rim
/// is not a simple polygon in its plane.
/// Complexity: O(V + T) to copy the mesh, plus O(n log n) per rim of n vertices (cap size
/// proportional to the rim's for a round rim).
TriMesh cap_rims(const TriMesh& truncated, const std::vector<std::vector<int32_t>>& rims,
                 const std::vector<CutPlane>& planes, const std::vector<int32_t>& cap_labels,
                 const CapParams& p = {});

/// The triangles of one cap, as cap_rims makes them (same method and preconditions, not
/// checked here: the rim's vertices lie on the plane, whose normal is a unit vector).
struct RimCap {
  std::vector<Vec3> points;    ///< new points inside the rim (ids first_new_id, …)
  std::vector<Tri> triangles;  ///< facing plane.normal; rim vertices keep their ids
};

/// Triangulates the rim `rim` (ids into `points`) in its plane; the new points get ids from
/// first_new_id on. Throws StageError starting with `where` when the rim is not a simple
/// polygon in its plane, when the refinement would split a rim edge or CGAL fails, and
/// InvalidInput when two rim vertices coincide in the plane. O(n log n), n the rim size.
RimCap triangulate_rim(const std::vector<Vec3>& points, const std::vector<int32_t>& rim,
                       const CutPlane& plane, int32_t first_new_id, const CapParams& p,
                       const std::string& where);

}  // namespace arbor
