// Capping of planar rims by constrained Delaunay triangulation with refinement
// (DESIGN.md §3 step 9), and the truncate → cap → label convenience the CLI calls.
// CGAL is confined to cap.cpp and self_intersection.cpp.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/topology.h"
#include "core/tri_mesh.h"
#include "outlets/label_outlets.h"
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
/// between band_rim_edge and band_long_rim_edge × their mean where it can).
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

/// The truncated and capped surface with its outlet report.
struct CappedSurface {
  TriMesh mesh;                       ///< closed, manifold, outward; labels 1 (wall), 2…N+1
  std::vector<OutletInfo> outlets;    ///< ordered by id
  std::vector<std::string> rejected;  ///< cuts not made (from truncate_surface)
  double min_rim_angle_deg = 0.0;     ///< smallest angle of the cap triangles
  double min_triangle_angle_near_rims_deg =
      0.0;  ///< smallest angle of wall triangles touching a rim
  double seconds_truncation = 0.0, seconds_capping = 0.0;
};

/// The distinct labels ≥ 2 of a labelled surface (caps of an earlier run), sorted. O(T).
std::vector<int32_t> existing_cap_labels(const TriMesh& mesh);

/// truncate_surface → cap_rims → order_and_label (caps already in the input, labels ≥ 2,
/// are kept and numbered with the new ones), then checks the result: closed,
/// manifold, outward and free of self-intersections near the caps (the caps and every
/// triangle touching a rim, against all triangles near them). Throws StageError naming
/// the outlet id and a location when a check fails; InvalidInput for bad input (as
/// truncate_surface). Complexity: O(V + T) plus the per-cut costs of truncate_surface and
/// cap_rims.
CappedSurface truncate_and_cap(const TriMesh& closed, const Topology& topo,
                               const std::vector<CutPlane>& cuts,
                               std::optional<Vec3> inlet = std::nullopt, const CapParams& p = {});

}  // namespace arbor
