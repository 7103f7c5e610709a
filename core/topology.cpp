#include "core/topology.h"

#include <cstdint>
#include <sstream>
#include <string>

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
  // Bucket half-edges by origin vertex (CSR, counting sort): O(V + T). Each bucket entry
  // keeps its half-edge's target next to it, so the twin search reads one short run.
  std::vector<int32_t> start(nv + 1, 0);
  for (const Tri& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++start[t[k] + 1];
  for (int32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int32_t> bucket(nh), target(nh);
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t h = 0; h < nh; ++h) {
      const int32_t i = fill[he_origin(mesh, h)]++;
      bucket[i] = h;
      target[i] = he_target(mesh, h);
    }
  }

  // The loops below run in parallel; each thread keeps its first error, and the one of
  // the smallest index is thrown, so the message does not depend on the thread count.
  struct Failure {
    int64_t at = INT64_MAX;
    std::string message;
  };
  Failure first;
  auto keep = [&first](Failure& mine) {
#pragma omp critical(arbor_build_topology)
    if (mine.at < first.at) first = std::move(mine);
  };

  Topology topo;
  topo.opposite.resize(nh);
#pragma omp parallel
  {
    Failure mine;
#pragma omp for schedule(static)
    for (int32_t h = 0; h < nh; ++h) {
      topo.opposite[h] = -1;
      if (h >= mine.at) continue;
      const int32_t a = he_origin(mesh, h), b = he_target(mesh, h);
      int32_t same = 0, twin = -1, twins = 0;
      for (int32_t i = start[a]; i < start[a + 1]; ++i) same += target[i] == b;
      for (int32_t i = start[b]; i < start[b + 1]; ++i)
        if (target[i] == a) ++twins, twin = bucket[i];
      if (same + twins > 2) {
        mine = {h, "non-manifold edge (" + std::to_string(a) + ", " + std::to_string(b) +
                       ") shared by " + std::to_string(same + twins) + " triangles, at " +
                       where(mesh, a)};
      } else if (same > 1) {
        mine = {h, "inconsistent orientation: two triangles run edge (" + std::to_string(a) + ", " +
                       std::to_string(b) + ") the same way, at " + where(mesh, a)};
      } else if (twins == 1) {
        topo.opposite[h] = twin;
      }
    }
    keep(mine);
  }
  if (first.at != INT64_MAX) throw TopologyError(first.message);

  // vertex_out: a border half-edge where one leaves the vertex (so a rotation from it
  // covers the whole fan), any other outgoing half-edge otherwise. Then the bow-tie
  // check: the fan reached by rotation must hold every triangle at the vertex.
  topo.vertex_out.resize(nv);
#pragma omp parallel
  {
    Failure mine;
#pragma omp for schedule(static)
    for (int32_t v = 0; v < nv; ++v) {
      int32_t out = start[v] < start[v + 1] ? bucket[start[v]] : -1;
      for (int32_t i = start[v]; i < start[v + 1]; ++i)
        if (topo.opposite[bucket[i]] < 0) {
          // An outgoing border half-edge starts the fan: rotation (opposite of prev)
          // then runs counter-clockwise to the other border edge.
          out = bucket[i];
          break;
        }
      topo.vertex_out[v] = out;
    }
#pragma omp for schedule(static)
    for (int32_t v = 0; v < nv; ++v) {
      const int32_t valence = start[v + 1] - start[v];
      if (valence == 0 || v >= mine.at) continue;
      int32_t reached = 0;
      for_each_outgoing(mesh, topo, v, [&](int32_t) { ++reached; });
      if (reached != valence)
        mine = {v, "non-manifold bow-tie " + where(mesh, v) + ": " + std::to_string(valence) +
                       " triangles meet there in separate fans"};
    }
    keep(mine);
  }
  if (first.at != INT64_MAX) throw TopologyError(first.message);
  return topo;
}

int64_t count_border_edges(const Topology& topo) {
  int64_t n = 0;
  for (int32_t o : topo.opposite) n += (o < 0);
  return n;
}

bool is_closed(const Topology& topo) { return count_border_edges(topo) == 0; }

}  // namespace arbor
