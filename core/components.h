// Connected components of a triangle surface (through shared edges).
#pragma once

#include <vector>

#include "core/topology.h"

namespace arbor {

struct Components {
  std::vector<int32_t> face_component;  ///< component id per triangle, 0..count-1
  int32_t count = 0;                    ///< ids ordered by first triangle (deterministic)
};

/// Edge-connected components by breadth-first search over half-edges. O(T).
Components connected_components(const TriMesh& mesh, const Topology& topo);

/// A component's size and place.
struct ComponentSize {
  int64_t triangles = 0;
  double area = 0;               ///< sum of its triangles' areas
  Vec3 centroid = Vec3::Zero();  ///< area-weighted mean of its triangles' centroids
};

/// Per component id of `c` (connected_components of `mesh`). O(T).
std::vector<ComponentSize> component_sizes(const TriMesh& mesh, const Components& c);

/// Keeps only the component with most triangles (ties: lowest id), compacting vertices.
/// Returns the mesh unchanged when it has one component. `left_out` (if given) receives
/// the other components' sizes, largest area first. O(V + T).
TriMesh keep_largest_component(const TriMesh& mesh, const Topology& topo,
                               std::vector<ComponentSize>* left_out = nullptr);

}  // namespace arbor
