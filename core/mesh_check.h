// Checks a surface must pass before a stage works on it: closed, manifold, outward.
#pragma once

#include <string>

#include "core/topology.h"

namespace arbor {

struct MeshReport {
  int32_t vertices = 0, triangles = 0;
  int64_t border_edges = 0;
  int32_t components = 0;
  int64_t euler = 0;
  bool closed = false;
  bool outward = false;  ///< every component encloses positive volume (closed only)
  double volume = 0.0;   ///< signed enclosed volume (closed only)
  double area = 0.0;
};

/// Validates the arrays, builds the topology (throwing TopologyError for non-manifold
/// input) and measures the rest. `what` names the surface in messages. O(V + T).
MeshReport check_mesh(const TriMesh& mesh, const std::string& what);

/// Validates the arrays and builds the topology; TopologyError (prefixed with `what`) for
/// non-manifold input. Open surfaces pass. O(V + T).
Topology require_manifold(const TriMesh& mesh, const std::string& what);

/// check_mesh, then throws InvalidInput naming `what` and a border vertex (index and
/// position) when the surface is open; returns the topology for reuse.
Topology require_closed_manifold(const TriMesh& mesh, const std::string& what);

}  // namespace arbor
