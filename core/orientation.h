// Outward orientation of closed surfaces.
#pragma once

#include "core/components.h"
#include "core/topology.h"

namespace arbor {

/// True when every connected component encloses a positive signed volume.
/// Precondition: closed surface. O(T).
bool is_outward(const TriMesh& mesh, const Topology& topo);

/// The same with the components already computed (connected_components of this mesh).
bool is_outward(const TriMesh& mesh, const Components& components);

/// Reverses the triangles of every component with negative signed volume; returns the
/// number of components flipped. The topology stays valid (opposites are re-derived).
int32_t orient_outward(TriMesh& mesh, Topology& topo);

}  // namespace arbor
