// Quality tetrahedral meshing of a closed, labelled surface with TetGen 1.5 (DESIGN.md §4).
#pragma once

#include <string>

#include "core/tri_mesh.h"
#include "volume/tet_mesh.h"

namespace arbor {

struct VolumeParams {
  double edge_length = 0;    ///< target edge length H in mm; 0 = the surface's median edge length
  double radius_edge = 1.4;  ///< TetGen -q radius-edge bound (circumradius / shortest edge), ≥ 1
  /// TetGen -q/# dihedral bound in degrees, 0 … 30. TetGen 1.5.0 does test it: a tet whose
  /// smallest dihedral angle is below it is queued for splitting at its circumcentre, like
  /// a tet over the radius-edge bound. But the split is refused when the circumcentre
  /// encroaches the boundary (which -Y forbids splitting) or a protected vertex,
  /// and circumcentre insertion cannot remove slivers; the sliver removal that follows
  /// works to TetGen's own fixed bounds (largest dihedral 165°). So it is a target, not a
  /// guarantee. Measured with 10: smallest output dihedral 10.0 (box) and 7.1 (cylinder)
  /// without -Y, 7.4–9.0 with -Y; mesh_quality() reports what was reached. Above ~18 the
  /// refinement often does not converge (StageError "did not converge"). The radius-edge
  /// bound holds in the interior; without -Y measured maxima were 1.40 (box), 1.49–1.63
  /// (cylinders) and 5.5 at the 13° fan angles of a capsule pole; with -Y, tets resting on
  /// the kept surface exceed it more (1.6–4.4). The volume bound holds everywhere without
  /// -Y; with -Y 1–12 % of tets exceed it, all but a handful touching the surface.
  double min_dihedral_deg = 10;
  bool preserve_surface = true;  ///< -Y (and -M): keep the surface triangulation exactly
  bool quiet = true;             ///< -Q; otherwise TetGen's report goes to stderr (never stdout)
};

/// Tetrahedralizes the region enclosed by `capped` (TetGen switches p, q<radius_edge>/<dihedral>,
/// a<H³/(6√2)>, n, z, and Y, M with preserve_surface, Q when quiet).
///
/// Preconditions (InvalidInput / TopologyError naming the vertex, triangle or value):
/// the surface is valid (validate_mesh), closed and manifold (require_closed_manifold);
/// it carries face_labels, all ≥ 1; it does not self-intersect and has no zero-area
/// triangle ("input surface self-intersects near (x, y, z)"); no component lies inside
/// another (found after meshing: a labelled face with tets on both sides); the
/// parameters are finite and in range.
///
/// Result: input vertices keep their indices (TetGen adds Steiner points after them);
/// tets positively oriented; boundary_faces are TetGen's boundary triangles, oriented
/// outward, labelled with the input label of the triangle they lie on, with their
/// owning tet. With preserve_surface they are exactly the input triangles.
///
/// TetGen's failures (it throws int codes: 1 out of memory, 2 internal error,
/// 3 self-intersection, 4 input feature too small, 5 nearly coincident facets, 10 input
/// error) and inconsistent output are rethrown as StageError "volume: TetGen ... : <cause>"
/// with TetGen's last printed line (Debian's TetGen 1.5.0 crashed on every error path by
/// freeing its mesh twice; the module replaces its terminatetetgen() so the codes arrive).
/// Refinement that does not converge (high dihedral bounds) is stopped by a cap on the
/// added points and reported as StageError "did not converge". Redirects file descriptor 1 to a
/// temporary file while TetGen runs, so it is not safe to call from two threads at once.
/// Complexity: O(T log T) for the checks, TetGen's near-linear refinement after.
TetMesh tetrahedralize_surface(const TriMesh& capped, const VolumeParams& p = {});

/// The TetGen switch string tetrahedralize_surface uses for these parameters and target
/// tet volume (for logs and reports), e.g. "pq1.4/10a1.178511e-04YMnzQ".
std::string tetgen_switches(const VolumeParams& p, double max_volume);

}  // namespace arbor
