#include "volume/sliver.h"

#include <algorithm>
#include <array>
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
    for (int32_t i = start[v]; i < start[v + 1]; ++i)
      lo = std::min(lo, min_dihedral(m, star[i], v, at));
    return lo;
  };
  auto shortest_edge_around = [&](int32_t v) {
    double shortest = 1e300;
    for (int32_t i = start[v]; i < start[v + 1]; ++i)
      for (int32_t w : m.tets[star[i]])
        if (w != v) shortest = std::min(shortest, (m.points[w] - m.points[v]).norm());
    return shortest;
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
  // Pattern search of one interior vertex for the largest smallest angle of its star.
  auto optimise = [&](int32_t v) {
    Vec3 best = m.points[v];
    double best_val = star_min(v, best);
    double step = shortest_edge_around(v) / 3.0;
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
  };
  auto collect_bad = [&]() {
    std::vector<int32_t> still;
    for (int32_t t = 0; t < static_cast<int32_t>(m.tets.size()); ++t)
      if (tet_min(t) < p.target_deg) still.push_back(t);
    bad.swap(still);
  };
  for (int round = 0; round < p.rounds && !bad.empty(); ++round) {
    for (int32_t t : bad) {
      if (tet_min(t) >= p.target_deg) continue;
      for (int32_t v : m.tets[t])
        if (!on_boundary[v]) optimise(v);
    }
    collect_bad();
  }
  // A sliver whose own corners are held by their other tets: first give the interior
  // vertices around it (those of the tets at its corners) their best places, then its
  // corners again.
  for (int round = 0; round < p.rounds && !bad.empty(); ++round) {
    for (int32_t t : bad) {
      if (tet_min(t) >= p.target_deg) continue;
      std::vector<int32_t> around;
      for (int32_t v : m.tets[t])
        for (int32_t i = start[v]; i < start[v + 1]; ++i)
          for (int32_t w : m.tets[star[i]])
            if (!on_boundary[w] &&
                std::find(m.tets[t].begin(), m.tets[t].end(), w) == m.tets[t].end())
              around.push_back(w);
      std::sort(around.begin(), around.end());
      around.erase(std::unique(around.begin(), around.end()), around.end());
      for (int32_t w : around) optimise(w);
      for (int32_t v : m.tets[t])
        if (!on_boundary[v]) optimise(v);
    }
    collect_bad();
  }
  r.bad_after = static_cast<int64_t>(bad.size());

  // Non-orthogonality: the neighbour across each tet face (-1 on the boundary).
  const int32_t nt = static_cast<int32_t>(m.tets.size());
  std::vector<int32_t> across(4 * static_cast<size_t>(nt), -1);
  {
    struct FaceRef {
      std::array<int32_t, 3> key;
      int32_t slot;
    };
    std::vector<FaceRef> all;
    all.reserve(4 * static_cast<size_t>(nt));
    for (int32_t t = 0; t < nt; ++t)
      for (int i = 0; i < 4; ++i) {
        const auto& k = m.tets[t];
        std::array<int32_t, 3> key{k[(i + 1) % 4], k[(i + 2) % 4], k[(i + 3) % 4]};
        std::sort(key.begin(), key.end());
        all.push_back({key, 4 * t + i});
      }
    std::sort(all.begin(), all.end(), [](const FaceRef& a, const FaceRef& b) {
      return a.key != b.key ? a.key < b.key : a.slot < b.slot;
    });
    for (size_t i = 0; i + 1 < all.size(); ++i)
      if (all[i].key == all[i + 1].key) {
        across[all[i].slot] = all[i + 1].slot / 4;
        across[all[i + 1].slot] = all[i].slot / 4;
      }
  }
  // Tet corners with v at `at` (v = -1: as they are).
  auto corners = [&](int32_t t, int32_t v, const Vec3& at, Vec3* q) {
    for (int j = 0; j < 4; ++j) q[j] = m.tets[t][j] == v ? at : m.points[m.tets[t][j]];
  };
  // Non-orthogonality (degrees) of face i of tet t with v at `at`.
  auto face_angle = [&](int32_t t, int i, int32_t v, const Vec3& at) {
    const int32_t n = across[4 * static_cast<size_t>(t) + i];
    if (n < 0) return 0.0;
    Vec3 a[4], b[4];
    corners(t, v, at, a);
    corners(n, v, at, b);
    const Vec3 ca = 0.25 * (a[0] + a[1] + a[2] + a[3]), cb = 0.25 * (b[0] + b[1] + b[2] + b[3]);
    const Vec3 &p0 = a[(i + 1) % 4], &p1 = a[(i + 2) % 4], &p2 = a[(i + 3) % 4];
    Vec3 sf = (p1 - p0).cross(p2 - p0);
    if (sf.dot(a[i] - p0) > 0) sf = -sf;  // out of t
    const Vec3 d = cb - ca;
    const double c = std::clamp(d.dot(sf) / (d.norm() * sf.norm() + 1e-300), -1.0, 1.0);
    return std::acos(c) * 180.0 / M_PI;
  };
  auto star_non_ortho = [&](int32_t v, const Vec3& at) {
    double hi = 0;
    for (int32_t s = start[v]; s < start[v + 1]; ++s)
      for (int i = 0; i < 4; ++i) hi = std::max(hi, face_angle(star[s], i, v, at));
    return hi;
  };
  auto count_non_ortho = [&](std::vector<int32_t>* list) {
    int64_t n = 0;
    for (int32_t t = 0; t < nt; ++t)
      for (int i = 0; i < 4; ++i) {
        const int32_t o = across[4 * static_cast<size_t>(t) + i];
        if (o > t && face_angle(t, i, -1, Vec3::Zero()) > p.max_non_orthogonality_deg) {
          ++n;
          if (list) list->push_back(t), list->push_back(o);
        }
      }
    return n;
  };
  std::vector<int32_t> skewed;
  r.non_orthogonal_before = count_non_ortho(&skewed);
  for (int round = 0; round < p.rounds && !skewed.empty(); ++round) {
    for (int32_t t : skewed)
      for (int32_t v : m.tets[t]) {
        if (on_boundary[v]) continue;
        const double floor = std::min(p.target_deg, star_min(v, m.points[v]));
        Vec3 best = m.points[v];
        double best_val = star_non_ortho(v, best);
        double step = shortest_edge_around(v) / 3.0;
        for (int shrink = 0; shrink < 5; ++shrink, step *= 0.5) {
          bool improved = true;
          for (int guard = 0; improved && guard < 20; ++guard) {
            improved = false;
            const Vec3 base = best;
            for (const Vec3& d : dirs) {
              const Vec3 c = base + step * d;
              if (star_min(v, c) < floor) continue;
              const double val = star_non_ortho(v, c);
              if (val < best_val - 1e-9) best_val = val, best = c, improved = true;
            }
          }
        }
        if (best != m.points[v]) {
          m.points[v] = best;
          ++r.moved;
        }
      }
    skewed.clear();
    count_non_ortho(&skewed);
  }
  r.non_orthogonal_after = count_non_ortho(nullptr);
  return r;
}

}  // namespace arbor
