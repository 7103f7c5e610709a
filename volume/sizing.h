// Element size from the anatomy: the local vessel radius of a capped, labelled surface
// and the target edge length h = r / k that CFD users size vessel meshes with.
#pragma once

#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

struct SizingParams {
  double cells_per_radius = 4.0;  ///< k in h = r / k (edges per local vessel radius), > 0
  double min_edge = 0.0;          ///< smallest h in mm (0: no bound below)
  double max_edge = 0.0;          ///< largest h in mm (0: no bound above)
  double gradation = 0.25;        ///< h may grow by at most this much per mm along the surface, > 0
};

/// Per-vertex local radius and target edge length of a capped surface.
struct SizingField {
  std::vector<double> radius;  ///< local vessel radius in mm, one per vertex
  std::vector<double> edge;    ///< target edge length h in mm, one per vertex
};

/// The local radius at every vertex of `capped` (closed, outward, face_labels: wall 1,
/// caps ≥ 2), and h = clamp(r / k, min_edge, max_edge) limited in growth (gradation).
///
/// Radius: half the distance from a wall vertex along its inward (area-weighted) normal
/// to the first other surface triangle hit (a ray cast on a CGAL AABB tree); on a tube
/// of radius r this is r exactly. The raw values are then smoothed by three passes of a
/// median over each vertex's 1-ring (a ray that slips along a junction is an outlier).
/// A ray that runs down a junction into another branch is recognised by its midpoint,
/// which lies off that branch's axis (its distance to the wall is below half the
/// half chord): the value there is twice that distance. A cap's vertices (and its rim) take
/// the cap's radius sqrt(area / π). Throws InvalidInput when the surface has no labels or
/// the parameters are out of range. O(T log T).
SizingField anatomy_sizing(const TriMesh& capped, const SizingParams& p = {});

/// Lowers `edge` (one value per vertex of `m`) so that h_v ≤ h_w + gradation·|v − w|
/// along every edge (a Dijkstra sweep from the smallest values). O(T log T).
void limit_gradation(const TriMesh& m, std::vector<double>& edge, double gradation);

/// Caps' rims fix the wall's edge length next to them: the target at each rim vertex
/// (a vertex of both a wall and a cap triangle) is lowered to the mean length of its rim
/// edges, and at each other cap vertex to the mean length of its cap edges (the caps are
/// meshed as they are); then limit_gradation spreads that onto the wall. O(T log T).
void match_rims(const TriMesh& m, std::vector<double>& edge, double gradation);

/// Expected number of TetGen tetrahedra for the sizing: each wall triangle stands for the
/// slice of tube under it (area · r / 2) filled with regular tets of edge h, times the
/// ratio TetGen's quality mesh has to that ideal count (0.7; docs/measurements.md).
/// O(T).
double estimate_tets(const TriMesh& capped, const SizingField& sizing);

/// The same for one uniform edge length h over the enclosed volume V: 0.7·V / (h³/(6√2)).
double estimate_tets_uniform(double volume, double h);

}  // namespace arbor
