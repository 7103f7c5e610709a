// Undoing smoothing where it made two parts of a surface meet (vessels that nearly touch):
// the surface stage must hand on a surface that the volume stage accepts.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/topology.h"

namespace arbor {

struct UndoCrossingsReport {
  int64_t crossings = 0;          ///< crossing triangle pairs found after smoothing
  int32_t vertices_restored = 0;  ///< vertices moved back (fully or part of the way)
  int rounds = 0;                 ///< restore → check rounds (0: nothing to undo)
};

/// Finds every pair of triangles of `mesh` that cross (exact predicates, CGAL), and moves
/// the vertices around them back towards `before` (their positions before smoothing):
/// fully within one ring of a crossing triangle, two thirds and one third of the way on
/// the next two rings, so the smoothed surface blends into the restored patch. Then checks
/// again near what moved; each further round widens the restored patch by a ring, so at
/// worst a patch returns exactly to `before`. Connectivity is never changed.
/// Preconditions: `before` has one point per vertex and itself has no crossing (a
/// marching-cubes surface), `topo` = build_topology(mesh). Throws StageError naming `what`
/// and a location when crossings remain after max_rounds (`before` itself crossed there).
/// Cost: one whole-surface test, O(T log T), then O(patch log patch) per round.
UndoCrossingsReport undo_crossings(TriMesh& mesh, const Topology& topo,
                                   const std::vector<Vec3>& before, const std::string& what,
                                   int max_rounds = 12);

}  // namespace arbor
