#include "surface/undo_crossings.h"

#include <algorithm>
#include <climits>
#include <sstream>

#include "checks/self_intersection.h"
#include "core/errors.h"

namespace arbor {

UndoCrossingsReport undo_crossings(TriMesh& mesh, const Topology& topo,
                                   const std::vector<Vec3>& before, const std::string& what,
                                   int max_rounds) {
  const int32_t nv = mesh.num_vertices(), nt = mesh.num_triangles();
  if (static_cast<int32_t>(before.size()) != nv)
    throw InvalidInput(what + ": " + std::to_string(before.size()) + " earlier positions for " +
                       std::to_string(nv) + " vertices");
  if (topo.vertex_out.size() != before.size() || topo.opposite.size() != 3 * mesh.triangles.size())
    throw InvalidInput(what + ": the topology was not built from this surface");
  if (max_rounds < 1) throw InvalidInput(what + ": max_rounds must be at least 1");
  UndoCrossingsReport rep;
  std::vector<TrianglePair> pairs = find_self_intersections(mesh, what);
  rep.crossings = static_cast<int64_t>(pairs.size());
  if (pairs.empty()) return rep;

  const std::vector<Vec3> smoothed = mesh.points;
  std::vector<double> keep(nv, 1.0);  // share of the smoothing move a vertex keeps
  std::vector<char> seed(nv, 0);      // vertices of crossing triangles, all rounds
  std::vector<int> ring(nv, INT_MAX);
  std::vector<int32_t> queue, touched;
  std::vector<char> focus(nt, 0);
  for (int round = 1;; ++round) {
    rep.rounds = round;
    for (const TrianglePair& pr : pairs)
      for (int32_t t : {pr.first, pr.second})
        for (int32_t v : mesh.triangles[t]) seed[v] = 1;
    // Rings from the seeds: the first `full` are restored fully, the next two in part.
    const int full = round;  // each round widens the restored patch by a ring
    queue.clear();
    for (int32_t v : touched) ring[v] = INT_MAX;
    touched.clear();
    for (int32_t v = 0; v < nv; ++v)
      if (seed[v]) ring[v] = 0, queue.push_back(v), touched.push_back(v);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int32_t v = queue[q];
      if (ring[v] >= full + 2) continue;
      for_each_outgoing(mesh, topo, v, [&](int32_t h) {
        const int32_t w = he_target(mesh, h);
        if (ring[w] != INT_MAX) return;
        ring[w] = ring[v] + 1;
        queue.push_back(w);
        touched.push_back(w);
      });
    }
    for (int32_t v : touched) {
      const int r = ring[v];
      const double k = r <= full ? 0.0 : (r == full + 1 ? 1.0 / 3.0 : 2.0 / 3.0);
      if (k < keep[v]) {
        keep[v] = k;
        mesh.points[v] = before[v] + k * (smoothed[v] - before[v]);
      }
    }
    // Everything restored so far is checked again (a crossing left between restored
    // triangles would otherwise go unseen).
    for (int32_t t = 0; t < nt; ++t) {
      const Tri& f = mesh.triangles[t];
      focus[t] = keep[f[0]] < 1.0 || keep[f[1]] < 1.0 || keep[f[2]] < 1.0;
    }
    pairs = find_self_intersections_near(mesh, focus, what);
    if (pairs.empty()) break;
    if (round >= max_rounds) {
      const SelfIntersection s{true, pairs.front().first, pairs.front().second,
                               mesh.points[mesh.triangles[pairs.front().first][0]]};
      throw StageError(describe_self_intersection(s, what) +
                       ": it remains after restoring the unsmoothed surface around it");
    }
  }
  for (int32_t v = 0; v < nv; ++v) rep.vertices_restored += keep[v] < 1.0;
  return rep;
}

}  // namespace arbor
