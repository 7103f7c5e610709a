// Quality tetrahedral meshing of a closed, labelled surface with TetGen 1.5 (DESIGN.md §4).
#pragma once

#include <string>
#include <vector>

#include "core/tri_mesh.h"
#include "volume/sizing.h"
#include "volume/tet_mesh.h"

namespace arbor {

struct VolumeParams {
  /// Uniform target edge length H in mm (> 0 forces one size everywhere). 0: mesh_volume
  /// sizes from the anatomy (`sizing`); tetrahedralize_surface without sizes then takes
  /// the surface's median edge length.
  double edge_length = 0;
  SizingParams sizing;     ///< h = r / k from the local vessel radius (edge_length 0)
  bool remesh = true;      ///< mesh_volume remeshes the wall to the size before TetGen
  double max_tets = 20e6;  ///< mesh_volume warns when it expects more tets than this
  /// TetGen -O level (0 … 9, one digit; its default is 2) of the optimisation after
  /// refinement: edge/face flips, vertex smoothing, vertex insertion and deletion (-O<level>/7).
  int optimize_level = 9;
  /// TetGen -o/ bound: the optimisation works on tets whose largest dihedral angle
  /// exceeds this (TetGen's default 165°; slivers have theirs near 180°).
  double optimize_max_dihedral_deg = 150;
  double radius_edge = 1.4;  ///< TetGen -q radius-edge bound (circumradius / shortest edge), ≥ 1
  /// TetGen -q/# dihedral bound in degrees, 0 … 30. TetGen 1.5.0 does test it: a tet whose
  /// smallest dihedral angle is below it is queued for splitting at its circumcentre, like
  /// a tet over the radius-edge bound. But the split is refused when the circumcentre
  /// encroaches the boundary (which -Y forbids splitting) or a protected vertex,
  /// and circumcentre insertion cannot remove slivers; the sliver removal that follows
  /// works to TetGen's own fixed bounds (largest dihedral 165°). So it is a target, not a
  /// guarantee (improve_slivers works on towards it; mesh_quality() reports what was
  /// reached). Above ~18 the refinement often does not converge (StageError "did not
  /// converge"). With -Y, tets resting on the kept surface may exceed the radius-edge and
  /// volume bounds. Measured figures: docs/measurements.md.
  double min_dihedral_deg = 10;
  bool preserve_surface = true;  ///< -Y (and -M): keep the surface triangulation exactly
  /// mesh_volume: TetGen reruns at most, each on the surface refined around the tets below
  /// min_dihedral_deg whose four corners are on the surface (remove_boundary_slivers).
  int boundary_sliver_retries = 3;
  /// ... and only when there are at most this many such tets: more mean a surface uneven
  /// as a whole (e.g. the wall meshed as given), where local refinement does not help and
  /// each retry is a whole TetGen run and sliver pass (minutes on a large mesh).
  int boundary_sliver_max = 20;
  /// ... a retry first flips the surface edge under each such tet that rests on two
  /// surface triangles whose normals are at most this many degrees apart (a shallow
  /// convex roof, flip_roof_slivers); 0: only refinement.
  double boundary_sliver_flip_deg = 20.0;
  bool quiet = true;  ///< only the phase progress lines; false: TetGen's whole report on stderr
                      ///< (never stdout)
};

/// Tetrahedralizes the region enclosed by `capped` (TetGen switches p, q<radius_edge>/<dihedral>,
/// a<H³/(6√2)>, O<level>/7, o/<angle>, n, z, and Y, M with preserve_surface). With
/// `sizes` (one target edge length per vertex of `capped`) TetGen gets them as its point
/// metric (-m, tetgenio::pointmtrlist, interpolated at the points it adds) and -a is the
/// volume of the largest size; otherwise H is uniform. TetGen always runs with its report
/// on; the report goes through a pipe read by a second thread, which turns each phase's
/// timing line into a progress line ("volume: TetGen Delaunay tetrahedralization: 0.8 s")
/// and, when quiet is false, passes every line on as "tetgen: ...".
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
/// With `face_neighbours`, also stores there TetGen's neighbour list in the order of
/// tet_face_neighbours (the same array, without its O(T) pass).
TetMesh tetrahedralize_surface(const TriMesh& capped, const VolumeParams& p = {},
                               const std::vector<double>& sizes = {},
                               std::vector<int32_t>* face_neighbours = nullptr);

/// The TetGen switch string tetrahedralize_surface uses for these parameters and target
/// tet volume (for logs and reports), e.g. "pq1.4/10a1.178511e-04O10/7o/150YMnz"; with
/// `sized` the point metric switch m follows a.
std::string tetgen_switches(const VolumeParams& p, double max_volume, bool sized = false);

}  // namespace arbor
