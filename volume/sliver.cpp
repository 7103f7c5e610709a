#include "volume/sliver.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "volume/quality.h"

namespace arbor {
namespace {

double min_dihedral(const TetMesh& m, int32_t t, int32_t v, const Vec3& at) {
  const auto& k = m.tets[t];
  Vec3 q[4];
  for (int j = 0; j < 4; ++j) q[j] = k[j] == v ? at : m.points[k[j]];
  if ((q[1] - q[0]).dot((q[2] - q[0]).cross(q[3] - q[0])) <= 0) return -1;  // inverted
  double lo, hi;
  tet_dihedral_range_deg(q[0], q[1], q[2], q[3], lo, hi);
  return lo;
}

}  // namespace

SliverResult improve_slivers(TetMesh& m, const SliverParams& p) {
  SliverResult r;
  const int32_t np = static_cast<int32_t>(m.points.size());
  std::vector<char> on_boundary(np, 0);
  for (const Tri& f : m.boundary_faces)
    for (int32_t v : f) on_boundary[v] = 1;
  // Tets around each vertex (CSR).
  std::vector<int32_t> start(np + 1, 0), star;
  for (const auto& k : m.tets)
    for (int32_t v : k) ++start[v + 1];
  for (int32_t v = 0; v < np; ++v) start[v + 1] += start[v];
  star.resize(start[np]);
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t t = 0; t < static_cast<int32_t>(m.tets.size()); ++t)
      for (int32_t v : m.tets[t]) star[fill[v]++] = t;
  }
  auto tet_min = [&](int32_t t) { return min_dihedral(m, t, -1, Vec3::Zero()); };
  auto star_min = [&](int32_t v, const Vec3& at) {
    double lo = 180;
    for (int32_t i = start[v]; i < start[v + 1]; ++i) lo = std::min(lo, min_dihedral(m, star[i], v, at));
    return lo;
  };
  std::vector<Vec3> dirs;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) dirs.push_back(Vec3(x, y, z).normalized());

  std::vector<int32_t> bad;
  for (int32_t t = 0; t < static_cast<int32_t>(m.tets.size()); ++t)
    if (tet_min(t) < p.target_deg) bad.push_back(t);
  r.bad_before = static_cast<int64_t>(bad.size());
  for (int round = 0; round < p.rounds && !bad.empty(); ++round) {
    for (int32_t t : bad) {
      if (tet_min(t) >= p.target_deg) continue;
      for (int32_t v : m.tets[t]) {
        if (on_boundary[v]) continue;
        double shortest = 1e300;
        for (int32_t i = start[v]; i < start[v + 1]; ++i)
          for (int32_t w : m.tets[star[i]])
            if (w != v) shortest = std::min(shortest, (m.points[w] - m.points[v]).norm());
        Vec3 best = m.points[v];
        double best_val = star_min(v, best);
        double step = shortest / 3.0;
        for (int shrink = 0; shrink < 5; ++shrink, step *= 0.5) {
          bool improved = true;
          while (improved) {
            improved = false;
            const Vec3 base = best;
            for (const Vec3& d : dirs) {
              const Vec3 c = base + step * d;
              const double val = star_min(v, c);
              if (val > best_val + 1e-9) best_val = val, best = c, improved = true;
            }
          }
        }
        if (best != m.points[v]) {
          m.points[v] = best;
          ++r.moved;
        }
      }
    }
    std::vector<int32_t> still;
    for (int32_t t = 0; t < static_cast<int32_t>(m.tets.size()); ++t)
      if (tet_min(t) < p.target_deg) still.push_back(t);
    bad.swap(still);
  }
  r.bad_after = static_cast<int64_t>(bad.size());
  return r;
}

}  // namespace arbor
