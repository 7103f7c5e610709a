// Vertex normals and principal curvatures by weighted least-squares quadratic fitting
// (Jiao & Zha 2008; DESIGN.md §3 step 1).
#pragma once

#include <vector>

#include "core/topology.h"

namespace arbor {

/// Per-vertex differential quantities. Convention: outward normals, curvature negative
/// where the surface is convex (a sphere of radius R has k1 = k2 = −1/R).
struct Curvatures {
  std::vector<Vec3> normals;   ///< refined unit normal (gradient of the fit)
  std::vector<double> k1, k2;  ///< principal curvatures, k1 <= k2
  std::vector<Vec3> d1,
      d2;  ///< unit principal directions of k1, k2 (tangent); empty without with_directions
};

/// Area-weighted unit vertex normals, summed around each vertex fan (deterministic).
/// Vertices without triangles get a zero vector. O(V + T), parallel over vertices.
std::vector<Vec3> area_weighted_normals(const TriMesh& mesh, const Topology& topo, int threads = 0);

/// Normals and principal curvatures at every vertex. For vertex v: frame (t1, t2, n0)
/// from the area-weighted normal, the 2-ring gives (u, v, h) with weights
/// max(0, n_j·n0), h = a·u + b·v + c·u² + d·uv + e·v² is fitted (and refitted once in
/// the frame of the refined normal when that is tilted by more than about 2°). Too few
/// points grow the ring by half a ring; a
/// rank-deficient fit lowers the degree (then the curvatures are 0), so every vertex
/// used by a triangle gets a value. Works on open and closed manifold surfaces.
/// Precondition: `topo` built from `mesh`. `threads` 0 = all. Deterministic for any
/// thread count. The principal directions are filled only `with_directions` (the outlet
/// search does not need them). O(V · ring size).
Curvatures compute_curvatures(const TriMesh& mesh, const Topology& topo, int threads = 0,
                              bool with_directions = true);

}  // namespace arbor
