#include "workflows/phantom_open_ends.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/boundary_loops.h"
#include "core/components.h"
#include "core/errors.h"
#include "core/mesh_check.h"
#include "core/select.h"
#include "core/topology.h"

namespace arbor {
namespace {

std::string where(size_t k, const Vec3& c) {
  std::ostringstream os;
  os << "open_flat_ends: flat tip " << k << " at (" << c.x() << ", " << c.y() << ", " << c.z() << ")";
  return os.str();
}

// Kept triangles that form an edge-connected piece of their input component smaller than
// the largest such piece are removed (islands left inside a face). Returns how many.
int64_t remove_islands(const TriMesh& m, const Topology& topo, const Components& input, std::vector<char>& removed) {
  const int32_t T = m.num_triangles();
  std::vector<int32_t> piece(T, -1), size;
  std::vector<int32_t> stack;
  for (int32_t s = 0; s < T; ++s) {
    if (removed[s] || piece[s] >= 0) continue;
    const int32_t id = static_cast<int32_t>(size.size());
    size.push_back(0);
    piece[s] = id, stack.push_back(s);
    while (!stack.empty()) {
      const int32_t t = stack.back();
      stack.pop_back();
      ++size[id];
      for (int e = 0; e < 3; ++e) {
        const int32_t o = topo.opposite[3 * t + e];
        if (o < 0) continue;
        const int32_t u = he_face(o);
        if (!removed[u] && piece[u] < 0) piece[u] = id, stack.push_back(u);
      }
    }
  }
  // The largest piece of each input component (ties: the lower piece id).
  std::vector<int32_t> best(input.count, -1);
  for (int32_t t = 0; t < T; ++t) {
    if (removed[t]) continue;
    int32_t& b = best[input.face_component[t]];
    if (b < 0 || size[piece[t]] > size[b] || (size[piece[t]] == size[b] && piece[t] < b)) b = piece[t];
  }
  int64_t n = 0;
  for (int32_t t = 0; t < T; ++t)
    if (!removed[t] && piece[t] != best[input.face_component[t]]) removed[t] = 1, ++n;
  return n;
}

// Where the kept triangles around a vertex form two or more wedges (two holes, or a hole
// and itself, meet there), every removed run of its fan but the longest is put back.
// Returns how many triangles were put back.
int64_t fix_pinches(const TriMesh& m, const Topology& topo, std::vector<char>& removed) {
  int64_t back = 0;
  std::vector<int32_t> fan;
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    if (topo.vertex_out[v] < 0) continue;
    fan.clear();
    for_each_outgoing(m, topo, v, [&](int32_t h) { fan.push_back(he_face(h)); });
    const size_t n = fan.size();
    size_t kept = 0;
    for (int32_t t : fan) kept += !removed[t];
    if (kept == 0 || kept == n) continue;
    // Runs of the cyclic fan, starting after a kept → removed change.
    size_t start = 0;
    while (!(removed[fan[start]] && !removed[fan[(start + n - 1) % n]])) ++start;
    std::vector<std::pair<size_t, size_t>> gaps;  // (first, length) of the removed runs
    for (size_t i = 0; i < n;) {
      const size_t a = (start + i) % n;
      if (!removed[fan[a]]) {
        ++i;
        continue;
      }
      size_t len = 0;
      while (i < n && removed[fan[(start + i) % n]]) ++len, ++i;
      gaps.push_back({a, len});
    }
    if (gaps.size() < 2) continue;
    size_t longest = 0;
    for (size_t g = 1; g < gaps.size(); ++g)
      if (gaps[g].second > gaps[longest].second) longest = g;
    for (size_t g = 0; g < gaps.size(); ++g) {
      if (g == longest) continue;
      for (size_t i = 0; i < gaps[g].second; ++i) removed[fan[(gaps[g].first + i) % n]] = 0, ++back;
    }
  }
  return back;
}

}  // namespace

TriMesh open_flat_ends(const TriMesh& surface, const PhantomTree& tree, const OpenEndsParams& p) {
  if (!(p.max_normal_angle_deg > 0 && p.max_normal_angle_deg < 90))
    throw InvalidInput("open_flat_ends: max_normal_angle_deg must be in (0, 90)");
  if (!(p.plane_tolerance >= 0)) throw InvalidInput("open_flat_ends: plane_tolerance must be ≥ 0");
  if (!(p.reach >= 1)) throw InvalidInput("open_flat_ends: reach must be ≥ 1");
  const Topology topo = require_closed_manifold(surface, "open_flat_ends");
  const int32_t T = surface.num_triangles();
  double tol = p.plane_tolerance;
  if (tol == 0.0) {
    std::vector<double> len;
    len.reserve(static_cast<size_t>(T));
    for (const Tri& t : surface.triangles) len.push_back((surface.points[t[0]] - surface.points[t[1]]).norm());
    std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
    tol = 0.5 * len[len.size() / 2];
  }
  std::vector<Vec3> centroid(T), normal(T);
  for (int32_t t = 0; t < T; ++t) {
    const Vec3& a = surface.points[surface.triangles[t][0]];
    const Vec3& b = surface.points[surface.triangles[t][1]];
    const Vec3& c = surface.points[surface.triangles[t][2]];
    centroid[t] = (a + b + c) / 3.0;
    const Vec3 n = (b - a).cross(c - a);
    normal[t] = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
  }
  const double cos_max = std::cos(p.max_normal_angle_deg * 3.14159265358979323846 / 180.0);
  std::vector<char> removed(T, 0);
  int32_t opened = 0;
  std::vector<int32_t> stack;
  for (size_t k = 0; k < tree.tips.size(); ++k) {
    const PhantomTip& tip = tree.tips[k];
    if (!tip.flat) continue;
    const Vec3 c = tip.end, n = tip.axis;
    const double R = tip.radius;
    auto face = [&](int32_t t) {
      if ((centroid[t] - c).norm() > p.reach * R || normal[t].dot(n) < cos_max) return false;
      for (int i = 0; i < 3; ++i)
        if (std::abs((surface.points[surface.triangles[t][i]] - c).dot(n)) > tol) return false;
      return true;
    };
    int32_t seed = -1;
    double best = R;
    for (int32_t t = 0; t < T; ++t) {
      const double d = (centroid[t] - c).norm();
      if (d < best && !removed[t] && face(t)) best = d, seed = t;
    }
    if (seed < 0) throw StageError(where(k, c) + ": no face triangle within one radius (" + std::to_string(R) + ") of its centre");
    removed[seed] = 1, stack.push_back(seed);
    while (!stack.empty()) {
      const int32_t t = stack.back();
      stack.pop_back();
      for (int e = 0; e < 3; ++e) {
        const int32_t u = he_face(topo.opposite[3 * t + e]);
        if (!removed[u] && face(u)) removed[u] = 1, stack.push_back(u);
      }
    }
    ++opened;
  }
  if (opened == 0) return surface;
  const Components input = connected_components(surface, topo);
  for (int round = 0; round < 16; ++round) {
    const int64_t islands = remove_islands(surface, topo, input, removed);
    const int64_t back = fix_pinches(surface, topo, removed);
    if (islands == 0 && back == 0) break;
  }
  std::vector<char> keep(T);
  for (int32_t t = 0; t < T; ++t) keep[t] = !removed[t];
  TriMesh out = select_triangles(surface, keep);
  Topology ot;
  try {
    ot = build_topology(out);
  } catch (const TopologyError& e) {
    throw StageError(std::string("open_flat_ends: the opened surface is not manifold: ") + e.what());
  }
  const size_t loops = boundary_loops(out, ot).size();
  if (loops != static_cast<size_t>(opened))
    throw StageError("open_flat_ends: " + std::to_string(opened) + " flat ends opened gave " + std::to_string(loops) +
                     " border loops");
  return out;
}

}  // namespace arbor
