// Removal of the last slivers TetGen leaves: interior vertices moved to raise the
// smallest dihedral angle of the tets around them.
#pragma once

#include <cstdint>

#include "volume/tet_mesh.h"

namespace arbor {

struct SliverParams {
  double target_deg = 10.0;  ///< tets whose smallest dihedral angle is below this are worked on
  int rounds = 6;            ///< passes over the remaining bad tets
  /// Then internal faces whose OpenFOAM non-orthogonality exceeds this (degrees) are
  /// worked on the same way, minimising the largest non-orthogonality around each moved
  /// vertex while its smallest dihedral angle stays ≥ min(target_deg, its value before).
  double max_non_orthogonality_deg = 65.0;
};

/// What improve_slivers did.
struct SliverResult {
  int64_t bad_before = 0, bad_after = 0;  ///< tets below the target before and after
  int64_t moved = 0;                      ///< vertex moves accepted
  int64_t non_orthogonal_before = 0, non_orthogonal_after = 0;  ///< faces above the bound
};

/// For every tet below the target, each of its corners that is not on the boundary is
/// moved by a deterministic pattern search (26 directions, step from a third of the
/// shortest edge around it, halved four times) to the position that maximises the
/// smallest dihedral angle over all the tets around it; a move is kept only when that
/// minimum grows and every tet stays positively oriented. Boundary vertices (and so the
/// surface, the caps and their areas) never move; connectivity never changes, so the
/// boundary faces and their owners stay valid. The same search then lowers the
/// non-orthogonality of faces above max_non_orthogonality_deg. Deterministic.
/// O(T log T) for the face neighbours, then O(bad tets · star size).
SliverResult improve_slivers(TetMesh& mesh, const SliverParams& p = {});

}  // namespace arbor
