// Compact array-based half-edges (Alumbaugh & Jiao 2005; DESIGN.md §2).
// Half-edge h = 3*t + i runs triangles[t][i] -> triangles[t][(i+1)%3].
#pragma once

#include <cstdint>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

struct Topology {
  std::vector<int32_t> opposite;    ///< 3T entries; -1 on a border
  std::vector<int32_t> vertex_out;  ///< one outgoing half-edge per vertex (-1 if unused);
                                    ///< on a border vertex, the border half-edge
};

inline int32_t he_face(int32_t h) { return h / 3; }
inline int32_t he_next(int32_t h) { return h - h % 3 + (h % 3 + 1) % 3; }
inline int32_t he_prev(int32_t h) { return h - h % 3 + (h % 3 + 2) % 3; }
inline int32_t he_origin(const TriMesh& m, int32_t h) { return m.triangles[h / 3][h % 3]; }
inline int32_t he_target(const TriMesh& m, int32_t h) {
  return m.triangles[h / 3][(h % 3 + 1) % 3];
}

/// Builds the half-edge topology in O(V + T) by bucketing half-edges by their origin.
/// Throws TopologyError naming the vertex (index and position) for an edge shared by
/// more than two triangles, two triangles with inconsistent orientation, or a bow-tie
/// vertex (two fans meeting at one vertex). Precondition: validate_mesh passes.
Topology build_topology(const TriMesh& mesh);

/// Calls f(h) for each outgoing half-edge of vertex v, rotating counter-clockwise from
/// topo.vertex_out[v]; stops at a border. O(valence).
template <class F>
void for_each_outgoing(const TriMesh& mesh, const Topology& topo, int32_t v, F&& f) {
  const int32_t start = topo.vertex_out[v];
  if (start < 0) return;
  int32_t h = start;
  do {
    f(h);
    const int32_t o = topo.opposite[he_prev(h)];
    if (o < 0) return;
    h = o;
  } while (h != start);
  (void)mesh;
}

/// Number of border half-edges. O(T).
int64_t count_border_edges(const Topology& topo);

/// True when no half-edge lies on a border. O(T).
bool is_closed(const Topology& topo);

}  // namespace arbor
