// Volume-conserving smoothing of a triangle surface (ours, after Kuprat et al. 2001): used by
// the surface stage (surface/smooth.h) and by the outlet search on a rough surface's copy.
#pragma once

#include <cstdint>
#include <vector>

#include "core/topology.h"

namespace arbor {

struct SmoothReport {
  int64_t edges = 0;    ///< interior edges visited per sweep
  int64_t moves = 0;    ///< accepted edge moves over all sweeps
  int64_t undone = 0;   ///< edge moves undone (would invert or nearly degenerate a triangle)
  int64_t chunks = 0;   ///< chunks of consecutive edges (the unit of parallel work)
  int64_t colours = 0;  ///< colours of the chunk conflict graph (sequential phases per sweep)
};

/// Volume-conserving smoothing after Kuprat, Khamayseh, George & Larkey, "Volume
/// conserving smoothing for piecewise linear curves, surfaces, and triple lines",
/// J Comput Phys 172 (2001). Per sweep, every edge (a, b) whose two end vertices are
/// interior (not on a border) is visited once: predictor: a and b move towards their
/// umbrella (1-ring mean) positions by the factor `relaxation`; corrector: both then shift
/// by s along the unit combined area vector A = A_a + A_b of their two vertex fans, where
/// s makes the volume change of the neighbourhood (triangles around a or b) exactly zero.
/// With both vertices moved by the same vector the swept volume is linear in s (the
/// quadratic terms cancel in the two triangles of the edge), so s = −3 ΔV_predictor / |A|
/// solves it exactly. A move that would flip a triangle normal or bring a triangle's
/// quality 2·area/(longest edge)² below 0.05 (and lower than before) is undone. The whole
/// enclosed volume is therefore invariant to round-off after every sweep; border vertices
/// never move, nor do edges at a vertex of valence above 64 (none occur in marching-cubes
/// output).
/// Order (Gauss–Seidel, multicoloured): the edges, in half-edge order, are cut into chunks
/// of 1024; two chunks conflict when one moves a vertex that the other reads (a closed
/// 1-ring of its edges); a greedy colouring of the chunks in index order gives phases
/// whose chunks share no such vertex. A sweep runs the colours in turn, the chunks of one
/// colour in parallel (OpenMP), each chunk's edges in a fixed strided order. Chunks,
/// colours and orders depend on the mesh alone, so the result is bit-identical for any
/// number of threads.
/// `pinned` (if given, one flag per vertex) holds more vertices still, as border vertices.
/// Preconditions: `topo` = build_topology(mesh); relaxation in (0, 1] (InvalidInput).
/// O(T) per sweep plus O(T) set-up, flat arrays, deterministic.
SmoothReport volume_conserving_smooth(TriMesh& mesh, const Topology& topo, int iterations,
                                      double relaxation, const std::vector<char>* pinned = nullptr);

}  // namespace arbor
