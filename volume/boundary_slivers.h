// Slivers whose four corners lie on the kept surface (TetGen -Y): moving interior vertices
// cannot reach them, so the surface is refined around them (edge midpoints, in the
// surface's own planes, labels kept) and TetGen runs again.
#pragma once

#include <cstdint>
#include <vector>

#include "core/tri_mesh.h"
#include "volume/sliver.h"
#include "volume/tet_mesh.h"
#include "volume/tetrahedralize.h"

namespace arbor {

/// A tet below the dihedral target whose four corners are boundary vertices.
struct BoundarySliver {
  int32_t tet = -1;
  Vec3 centroid = Vec3::Zero();
  double min_dihedral_deg = 0;
};

/// The tets of `mesh` whose smallest dihedral angle is below target_deg and whose four
/// corners are all corners of boundary faces, in increasing tet index. O(T + F).
std::vector<BoundarySliver> find_boundary_slivers(const TetMesh& mesh, double target_deg);

/// Splits at its midpoint every edge of a triangle of `surface` that has a vertex within
/// `rings` − 1 edges of a vertex in `around` (rings ≥ 1: the triangles around those
/// vertices). A triangle with one split edge becomes two triangles, with two becomes three
/// (the quadrilateral cut along its shorter diagonal), with three becomes four; every
/// new triangle keeps its parent's label and orientation, and lies in its parent's plane,
/// so the surface, its volume, each label's area and the caps' planarity are unchanged up
/// to rounding. Old vertices keep their indices; midpoints follow in increasing order of
/// their edge (smaller vertex, larger vertex), with the mean of the edge's two sizes
/// appended to `sizes` (when `sizes` has one value per old vertex). Returns the number of
/// split edges. Precondition: closed manifold surface, indices in `around` in range.
/// Deterministic. O(T log T).
int64_t split_surface_around(TriMesh& surface, std::vector<double>& sizes,
                             const std::vector<int32_t>& around, int rings = 1);

/// Flips the surface under each "roof" sliver: a tet of `slivers` (found in `mesh`,
/// tetrahedralize_surface of `surface` with -Y) two of whose faces are surface triangles
/// (b, p, q) and (a, p, q) with the same label, whose outward normals are at most
/// max_turn_deg apart, and whose edge (a, b) is not yet a surface edge: those two triangles
/// become the tet's other two faces (a, b, p) and (a, b, q), so the convex kink along
/// p–q becomes a concave one along a–b and the sliver is no longer inside. No vertex moves
/// or is added; the enclosed volume shrinks by the tets' volumes. A triangle is flipped
/// at most once per call. Returns the number of flips. O(T log T).
int64_t flip_roof_slivers(TriMesh& surface, const TetMesh& mesh,
                          const std::vector<BoundarySliver>& slivers, double max_turn_deg);

/// What remove_boundary_slivers did.
struct BoundarySliverResult {
  int64_t before = 0;           ///< boundary slivers in the mesh it was given
  int64_t after = 0;            ///< boundary slivers in the mesh it kept
  int retries = 0;              ///< TetGen reruns on a refined surface
  int64_t edges_split = 0;      ///< surface edges split over all retries
  int64_t roofs_flipped = 0;    ///< surface edges flipped under roof slivers (flip_roof_slivers)
  int kept_retry = 0;           ///< the retry whose mesh was kept (0: the mesh given)
  int64_t others_left = 0;      ///< tets below the target not on the surface (no retry then)
  std::vector<Vec3> remaining;  ///< centroids of the boundary slivers left, tet order
};

/// When `mesh` (tetrahedralize_surface(surface, p, sizes) followed by improve_slivers
/// with `sp`, whose result is `sliver`) has boundary slivers below sp.target_deg, retries:
/// flips the surface under the roof slivers (flip_roof_slivers, turn ≤
/// p.boundary_sliver_flip_deg) or, when there
/// is none to flip, refines `surface` around their corners (split_surface_around with
/// rings = retry number, on the surface of the previous try), reruns tetrahedralize_surface and
/// improve_slivers, and stops when no boundary sliver is left, after a try no better than
/// the best so far, or after p.boundary_sliver_retries. The
/// best try is kept in mesh (with `neighbours`, its tet_face_neighbours), surface, sizes
/// and sliver: the larger smallest dihedral angle,
/// then fewer tets below the target, then the earlier try. Does nothing (no copy, no
/// change) when there is no boundary sliver, more than p.boundary_sliver_max of them,
/// other tets below the target that `sliver` left (a retry could not make the mesh clean,
/// and costs a whole TetGen run), or p.preserve_surface is false. A retry that
/// throws (TetGen) ends the retries and keeps the best mesh so far; the stage never fails
/// here. Deterministic.
BoundarySliverResult remove_boundary_slivers(TetMesh& mesh, std::vector<int32_t>& neighbours,
                                             TriMesh& surface, std::vector<double>& sizes,
                                             SliverResult& sliver, const VolumeParams& p,
                                             const SliverParams& sp);

}  // namespace arbor
