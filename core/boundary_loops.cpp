#include "core/boundary_loops.h"

namespace arbor {

std::vector<std::vector<int32_t>> boundary_loops(const TriMesh& mesh, const Topology& topo) {
  // The border half-edge leaving each border vertex is topo.vertex_out (a manifold has
  // one per vertex, bow-ties are rejected by build_topology).
  std::vector<std::vector<int32_t>> loops;
  std::vector<char> used(topo.opposite.size(), 0);
  for (size_t h0 = 0; h0 < topo.opposite.size(); ++h0) {
    if (topo.opposite[h0] >= 0 || used[h0]) continue;
    std::vector<int32_t> loop;
    int32_t h = static_cast<int32_t>(h0);
    while (!used[h]) {
      used[h] = 1;
      loop.push_back(he_origin(mesh, h));
      h = topo.vertex_out[he_target(mesh, h)];
      if (h < 0 || topo.opposite[h] >= 0) break;  // cannot happen on a valid topology
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

int64_t euler_characteristic(const TriMesh& mesh, const Topology& topo) {
  std::vector<char> used(mesh.points.size(), 0);
  int64_t v = 0;
  for (const Tri& f : mesh.triangles)
    for (int32_t i : f)
      if (!used[i]) used[i] = 1, ++v;
  const int64_t f = mesh.num_triangles();
  const int64_t e = (3 * f + count_border_edges(topo)) / 2;
  return v - e + f;
}

}  // namespace arbor
