// Border loops and the Euler characteristic.
#pragma once

#include <vector>

#include "core/topology.h"

namespace arbor {

/// The closed loops of border half-edges, each as its vertex sequence in the direction
/// of the border half-edges (so the surface lies to the left). Loops are ordered by
/// their first half-edge. O(T).
std::vector<std::vector<int32_t>> boundary_loops(const TriMesh& mesh, const Topology& topo);

/// χ = V − E + F over the vertices that triangles use. O(V + T).
int64_t euler_characteristic(const TriMesh& mesh, const Topology& topo);

}  // namespace arbor
