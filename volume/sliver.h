// Removal of the last slivers TetGen leaves: interior vertices moved to raise the
// smallest dihedral angle of the tets around them.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "volume/tet_mesh.h"

namespace arbor {

struct SliverParams {
  double target_deg = 10.0;  ///< tets whose smallest dihedral angle is below this are worked on
  int rounds = 6;            ///< passes over the remaining bad tets
  /// Then internal faces whose OpenFOAM non-orthogonality exceeds this (degrees) are
  /// worked on the same way, minimising the largest non-orthogonality around each moved
  /// vertex while no tet around it ends below min(target_deg, its own value before).
  double max_non_orthogonality_deg = 65.0;
  /// Pattern-search iterations at one step size (each tries the 26 directions); the
  /// non-orthogonality search makes at most 20.
  int max_steps = 100;
  /// A bad tet whose corners cannot be moved far enough has the interior vertices around
  /// it searched first: at most this many, those nearest its centroid.
  int around_per_tet = 32;
};

/// What improve_slivers did.
struct SliverResult {
  int64_t bad_before = 0, bad_after = 0;  ///< tets below the target before and after
  /// Of bad_after (after the dihedral phase), those with 0, 1, 2, 3 and 4 corners on the
  /// boundary.
  std::array<int64_t, 5> bad_by_boundary_corners{0, 0, 0, 0, 0};
  int64_t moved = 0;  ///< vertex moves accepted
  /// Pattern searches run for the dihedral angle (a search whose vertex and star have not
  /// changed since it last kept the vertex in place is not rerun). Each round searches at
  /// most 4 vertices (first phase) or around_per_tet + 4 (second) per tet then below the
  /// target.
  int64_t searches = 0;
  int64_t non_orthogonal_before = 0, non_orthogonal_after = 0;  ///< faces above the bound
};

/// For every tet below the target, each of its corners that is not on the boundary is
/// moved by a deterministic pattern search (26 directions, step from a third of the
/// shortest edge around it, halved four times, at most max_steps iterations per step) to
/// the position that maximises the smallest dihedral angle over all the tets around it; a
/// move is kept only when that minimum grows and every tet stays positively oriented.
/// Tets still bad then have up to around_per_tet interior vertices around them searched,
/// then their corners again. Boundary vertices (and so the surface, the caps and their
/// areas) never move; connectivity never changes, so the boundary faces and their owners
/// stay valid. The same search then lowers the non-orthogonality of faces above
/// max_non_orthogonality_deg. Deterministic for any thread count. One parallel O(T)
/// measurement of the whole mesh (and tet_face_neighbours); after that only the bad
/// elements and the tets around moved vertices are measured again:
/// O(rounds · (bad tets · around_per_tet + bad faces) · max_steps · star size).
/// `neighbours`, when given, is tet_face_neighbours(mesh) (from tetrahedralize_surface).
SliverResult improve_slivers(TetMesh& mesh, const SliverParams& p = {},
                             const std::vector<int32_t>* neighbours = nullptr);

}  // namespace arbor
