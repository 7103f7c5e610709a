#include "core/topology.h"

#include <sstream>

#include "core/errors.h"

namespace arbor {
namespace {

std::string where(const TriMesh& m, int32_t v) {
  std::ostringstream os;
  const Vec3& p = m.points[v];
  os << "vertex " << v << " at (" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

}  // namespace

Topology build_topology(const TriMesh& mesh) {
  const int32_t nv = mesh.num_vertices();
  const int32_t nh = 3 * mesh.num_triangles();
  // Bucket half-edges by origin vertex (CSR, counting sort): O(V + T).
  std::vector<int32_t> start(nv + 1, 0);
  for (const Tri& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++start[t[k] + 1];
  for (int32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int32_t> bucket(nh);
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t h = 0; h < nh; ++h) bucket[fill[he_origin(mesh, h)]++] = h;
  }

  Topology topo;
  topo.opposite.assign(nh, -1);
  for (int32_t h = 0; h < nh; ++h) {
    const int32_t a = he_origin(mesh, h), b = he_target(mesh, h);
    int32_t same = 0, twin = -1, twins = 0;
    for (int32_t i = start[a]; i < start[a + 1]; ++i)
      if (he_target(mesh, bucket[i]) == b) ++same;
    for (int32_t i = start[b]; i < start[b + 1]; ++i) {
      const int32_t g = bucket[i];
      if (he_target(mesh, g) == a) {
        ++twins;
        twin = g;
      }
    }
    if (same + twins > 2)
      throw TopologyError("non-manifold edge (" + std::to_string(a) + ", " +
                          std::to_string(b) + ") shared by " + std::to_string(same + twins) +
                          " triangles, at " + where(mesh, a));
    if (same > 1)
      throw TopologyError("inconsistent orientation: two triangles run edge (" +
                          std::to_string(a) + ", " + std::to_string(b) +
                          ") the same way, at " + where(mesh, a));
    if (twins == 1) topo.opposite[h] = twin;
  }

  // vertex_out: a border half-edge where one leaves the vertex (so a rotation from it
  // covers the whole fan), any other outgoing half-edge otherwise.
  topo.vertex_out.assign(nv, -1);
  for (int32_t v = 0; v < nv; ++v) {
    for (int32_t i = start[v]; i < start[v + 1]; ++i) {
      const int32_t h = bucket[i];
      // An outgoing border half-edge starts the fan: rotation (opposite of prev) then
      // runs counter-clockwise to the other border edge.
      if (topo.opposite[h] < 0) {
        topo.vertex_out[v] = h;
        break;
      }
    }
    if (topo.vertex_out[v] < 0 && start[v] < start[v + 1]) topo.vertex_out[v] = bucket[start[v]];
  }

  // Bow-tie check: the fan reached by rotation must hold every triangle at the vertex.
  for (int32_t v = 0; v < nv; ++v) {
    const int32_t valence = start[v + 1] - start[v];
    if (valence == 0) continue;
    int32_t reached = 0;
    for_each_outgoing(mesh, topo, v, [&](int32_t) { ++reached; });
    if (reached != valence)
      throw TopologyError("non-manifold bow-tie " + where(mesh, v) + ": " +
                          std::to_string(valence) + " triangles meet there in separate fans");
  }
  return topo;
}

int64_t count_border_edges(const Topology& topo) {
  int64_t n = 0;
  for (int32_t o : topo.opposite) n += (o < 0);
  return n;
}

bool is_closed(const Topology& topo) { return count_border_edges(topo) == 0; }

}  // namespace arbor
