// Remeshing of the wall of a capped surface to a per-vertex target edge length before
// TetGen, so that no wall triangle is a sliver and the surface follows the sizing.
#pragma once

#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

struct RemeshParams {
  int iterations = 5;  ///< split / collapse / flip / relax rounds (Botsch & Kobbelt 2004)
  /// Triangles whose smallest angle is below this (degrees) are repaired by flips and
  /// collapses after the rounds.
  double repair_angle_deg = 20.0;
  /// A vertex move may turn two adjacent wall triangles apart by at most
  /// max(this, their largest turn before) degrees: no move folds the wall over itself.
  double fold_wall_deg = 90.0;
  /// The same bound for a wall triangle and the cap beside it (they meet at about 90°).
  double fold_rim_deg = 135.0;
  /// mesh_volume: when the remeshed wall crosses itself, remesh again at most this many
  /// times with the given wall kept as it is within kept_wall_radius targets of each
  /// crossing triangle.
  int kept_wall_retries = 3;
  double kept_wall_radius = 4.0;
};

/// Result of remesh_wall.
struct RemeshResult {
  TriMesh mesh;                   ///< the remeshed surface, labels kept
  std::vector<double> edge;       ///< target edge length at each vertex of `mesh`
  double min_wall_angle_deg = 0;  ///< smallest triangle angle on the wall after remeshing
  int iterations = 0;
};

/// Isotropic remeshing of the wall (label 1) of `capped` to the target length `edge`
/// (one value per vertex, interpolated linearly over the input triangles): edges longer
/// than 4/3·h are split, shorter than 4/5·h collapsed, flips equalise valences, vertices
/// are relaxed tangentially one at a time and projected back onto the input wall (CGAL
/// AABB tree); no move folds the wall (fold_wall_deg, fold_rim_deg). Our
/// own loop on a CGAL Surface_mesh: CGAL 5.5's isotropic_remeshing takes only a uniform
/// length. The caps (labels ≥ 2) and their rims are kept exactly: their vertices, edges
/// and triangles are untouched, so caps stay planar with the same area. Finally
/// triangles with an angle below repair_angle_deg are repaired by moving their corners
/// (a move that would cross a triangle within 3 rings is refused), flipping their longest
/// edge (when the two triangles are nearly coplanar) or collapsing their shortest one.
/// Precondition: closed, manifold, outward, face_labels present. Throws InvalidInput
/// otherwise. O(T log T) per round.
RemeshResult remesh_wall(const TriMesh& capped, const std::vector<double>& edge,
                         const RemeshParams& p = {});

}  // namespace arbor
