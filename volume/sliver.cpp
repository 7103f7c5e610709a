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

// True when tet t is positively oriented and all its dihedral angles exceed the one whose
// cosine is `cos_target` by a margin far above rounding: then min_dihedral(t) > target.
bool clearly_above(const TetMesh& m, int32_t t, double cos_target) {
  const auto& k = m.tets[t];
  const Vec3 p[4] = {m.points[k[0]], m.points[k[1]], m.points[k[2]], m.points[k[3]]};
  if ((p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) <= 0) return false;
  Vec3 n[4];
  for (int i = 0; i < 4; ++i) {
    const Vec3& q0 = p[(i + 1) % 4];
    Vec3 a = (p[(i + 2) % 4] - q0).cross(p[(i + 3) % 4] - q0);
    if (a.dot(p[i] - q0) > 0) a = -a;
    const double len = a.norm();
    if (!(len > 0)) return false;
    n[i] = a / len;
  }
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if (-n[i].dot(n[j]) > cos_target - 1e-9) return false;
  return true;
}

// Sorts `v` and drops repeats.
void sort_unique(std::vector<int32_t>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

}  // namespace

SliverResult improve_slivers(TetMesh& m, const SliverParams& p,
                             const std::vector<int32_t>* neighbours) {
  SliverResult r;
  const int32_t np = static_cast<int32_t>(m.points.size());
  const int32_t nt = static_cast<int32_t>(m.tets.size());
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
    for (int32_t t = 0; t < nt; ++t)
      for (int32_t v : m.tets[t]) star[fill[v]++] = t;
  }
  auto tet_min = [&](int32_t t) { return min_dihedral(m, t, -1, Vec3::Zero()); };
  // The smallest dihedral angle of v's star with v at `at`, or, as soon as a tet of it has
  // one ≤ stop, that tet's (a value ≤ stop either way).
  auto star_min = [&](int32_t v, const Vec3& at, double stop = -2) {
    double lo = 180;
    for (int32_t i = start[v]; i < start[v + 1] && lo > stop; ++i)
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

  // Moves are numbered; changed[v] is the number of v's last move, settled[v] that of the
  // last move before a search of v that kept it in place (-1: none). A search depends only
  // on the points of v's star, so it is skipped while none of them moved since v settled.
  int64_t moves = 0;
  std::vector<int64_t> changed(np, 0), settled(np, -1);
  std::vector<int32_t> touched;  // tets with a corner moved since the last re-measurement
  auto move = [&](int32_t v, const Vec3& to) {
    m.points[v] = to;
    ++r.moved;
    changed[v] = ++moves;
    touched.insert(touched.end(), star.begin() + start[v], star.begin() + start[v + 1]);
  };
  auto unchanged_since_settled = [&](int32_t v) {
    if (settled[v] < 0) return false;
    for (int32_t i = start[v]; i < start[v + 1]; ++i)
      for (int32_t w : m.tets[star[i]])
        if (changed[w] > settled[v]) return false;
    return true;
  };

  // The one whole-mesh measurement, in parallel; the list in tet order.
  std::vector<int32_t> bad;
  {
    std::vector<char> below(nt, 0);
    const double cos_target = std::cos(p.target_deg * M_PI / 180.0);
#pragma omp parallel for schedule(static)
    for (int32_t t = 0; t < nt; ++t)
      below[t] = !clearly_above(m, t, cos_target) && tet_min(t) < p.target_deg;
    for (int32_t t = 0; t < nt; ++t)
      if (below[t]) bad.push_back(t);
  }
  r.bad_before = static_cast<int64_t>(bad.size());
  // Pattern search of one interior vertex for the largest smallest angle of its star.
  auto optimise = [&](int32_t v) {
    if (unchanged_since_settled(v)) return;
    ++r.searches;
    Vec3 best = m.points[v];
    double best_val = star_min(v, best);
    double step = shortest_edge_around(v) / 3.0;
    for (int shrink = 0; shrink < 5; ++shrink, step *= 0.5) {
      bool improved = true;
      for (int it = 0; improved && it < p.max_steps; ++it) {
        improved = false;
        const Vec3 base = best;
        for (const Vec3& d : dirs) {
          const Vec3 c = base + step * d;
          const double val = star_min(v, c, best_val + 1e-9);
          if (val > best_val + 1e-9) best_val = val, best = c, improved = true;
        }
      }
    }
    if (best != m.points[v]) {
      move(v, best);
    } else {
      settled[v] = moves;
    }
  };
  // The bad tets after moves: only the listed and the touched tets can have changed.
  auto collect_bad = [&]() {
    bad.insert(bad.end(), touched.begin(), touched.end());
    touched.clear();
    sort_unique(bad);
    bad.erase(std::remove_if(bad.begin(), bad.end(),
                             [&](int32_t t) { return tet_min(t) >= p.target_deg; }),
              bad.end());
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
  // vertices around it (those of the tets at its corners, at most around_per_tet nearest
  // its centroid, in index order) their best places, then its corners again.
  std::vector<int32_t> around;
  for (int round = 0; round < p.rounds && !bad.empty(); ++round) {
    for (int32_t t : bad) {
      if (tet_min(t) >= p.target_deg) continue;
      const auto& k = m.tets[t];
      // A tet with every corner on the boundary keeps its angles whatever moves.
      if (on_boundary[k[0]] && on_boundary[k[1]] && on_boundary[k[2]] && on_boundary[k[3]])
        continue;
      around.clear();
      for (int32_t v : k)
        for (int32_t i = start[v]; i < start[v + 1]; ++i)
          for (int32_t w : m.tets[star[i]])
            if (!on_boundary[w] && std::find(k.begin(), k.end(), w) == k.end()) around.push_back(w);
      sort_unique(around);
      if (static_cast<int64_t>(around.size()) > p.around_per_tet) {
        const Vec3 c = 0.25 * (m.points[k[0]] + m.points[k[1]] + m.points[k[2]] + m.points[k[3]]);
        const auto nearer = [&](int32_t a, int32_t b) {
          const double da = (m.points[a] - c).squaredNorm(), db = (m.points[b] - c).squaredNorm();
          return da != db ? da < db : a < b;
        };
        std::nth_element(around.begin(), around.begin() + p.around_per_tet, around.end(), nearer);
        around.resize(static_cast<size_t>(p.around_per_tet));
        std::sort(around.begin(), around.end());
      }
      for (int32_t w : around) optimise(w);
      for (int32_t v : k)
        if (!on_boundary[v]) optimise(v);
    }
    collect_bad();
  }
  r.bad_after = static_cast<int64_t>(bad.size());
  for (int32_t t : bad) {
    int k = 0;
    for (int32_t v : m.tets[t]) k += on_boundary[v];
    ++r.bad_by_boundary_corners[k];
  }

  // Non-orthogonality: the neighbour across each tet face (-1 on the boundary).
  const bool given = neighbours && neighbours->size() == 4 * static_cast<size_t>(nt);
  const std::vector<int32_t> computed =
      given ? std::vector<int32_t>() : tet_face_neighbours(m, "sliver removal");
  const std::vector<int32_t>& across = given ? *neighbours : computed;
  // Tet corners with v at `at` (v = -1: as they are).
  auto corners = [&](int32_t t, int32_t v, const Vec3& at, Vec3* q) {
    for (int j = 0; j < 4; ++j) q[j] = m.tets[t][j] == v ? at : m.points[m.tets[t][j]];
  };
  // Cosine of the non-orthogonality of face i of tet t with v at `at` (1 on the boundary).
  auto face_cos = [&](int32_t t, int i, int32_t v, const Vec3& at) {
    const int32_t n = across[4 * static_cast<size_t>(t) + i];
    if (n < 0) return 1.0;
    Vec3 a[4], b[4];
    corners(t, v, at, a);
    corners(n, v, at, b);
    const Vec3 ca = 0.25 * (a[0] + a[1] + a[2] + a[3]), cb = 0.25 * (b[0] + b[1] + b[2] + b[3]);
    const Vec3 &p0 = a[(i + 1) % 4], &p1 = a[(i + 2) % 4], &p2 = a[(i + 3) % 4];
    Vec3 sf = (p1 - p0).cross(p2 - p0);
    if (sf.dot(a[i] - p0) > 0) sf = -sf;  // out of t
    const Vec3 d = cb - ca;
    return std::clamp(d.dot(sf) / (d.norm() * sf.norm() + 1e-300), -1.0, 1.0);
  };
  // Non-orthogonality (degrees) of face i of tet t with v at `at`.
  auto face_angle = [&](int32_t t, int i, int32_t v, const Vec3& at) {
    if (across[4 * static_cast<size_t>(t) + i] < 0) return 0.0;
    return std::acos(face_cos(t, i, v, at)) * 180.0 / M_PI;
  };
  // The largest non-orthogonality of the faces of v's star with v at `at`, or, as soon as
  // one is ≥ stop, that one's (a value ≥ stop either way).
  auto star_non_ortho = [&](int32_t v, const Vec3& at, double stop = 1e300) {
    double hi = 0;
    for (int32_t s = start[v]; s < start[v + 1]; ++s)
      for (int i = 0; i < 4; ++i) {
        hi = std::max(hi, face_angle(star[s], i, v, at));
        if (hi >= stop) return hi;
      }
    return hi;
  };
  // Internal faces are measured as face 4t+i of their lower tet t.
  auto skewed_face = [&](int64_t slot) {
    return face_angle(static_cast<int32_t>(slot / 4), static_cast<int>(slot % 4), -1,
                      Vec3::Zero()) > p.max_non_orthogonality_deg;
  };
  std::vector<int64_t> skewed;  // faces above the bound, increasing
  {
    std::vector<char> above(4 * static_cast<size_t>(nt), 0);
    const double cos_bound = std::cos(p.max_non_orthogonality_deg * M_PI / 180.0);
#pragma omp parallel for schedule(static)
    for (int32_t t = 0; t < nt; ++t)
      for (int i = 0; i < 4; ++i) {
        const int64_t slot = 4 * static_cast<int64_t>(t) + i;
        // A cosine clearly above the bound's needs no angle.
        above[slot] = across[slot] > t && face_cos(t, i, -1, Vec3::Zero()) <= cos_bound + 1e-9 &&
                      skewed_face(slot);
      }
    for (size_t s = 0; s < above.size(); ++s)
      if (above[s]) skewed.push_back(static_cast<int64_t>(s));
  }
  r.non_orthogonal_before = static_cast<int64_t>(skewed.size());
  touched.clear();
  const int non_ortho_steps = std::min(p.max_steps, 20);
  std::vector<double> floors;  // per tet of the star being searched
  for (int round = 0; round < p.rounds && !skewed.empty(); ++round) {
    // The interior corners of each face's lower then upper tet, in face order (a vertex of
    // many skewed faces is searched once for each: searching each once per round, 3× faster
    // on a bad wall, left 34 % more faces above 70°).
    std::vector<int32_t> corners_to_move;
    for (int64_t s : skewed)
      for (int32_t t : {static_cast<int32_t>(s / 4), across[s]})
        for (int32_t v : m.tets[t])
          if (!on_boundary[v]) corners_to_move.push_back(v);
    for (int32_t v : corners_to_move) {
      // No tet of the star may end below the target, or below its value now if it is
      // below the target already (a star minimum kept could still make new slivers).
      floors.clear();
      for (int32_t i = start[v]; i < start[v + 1]; ++i)
        floors.push_back(std::min(p.target_deg, min_dihedral(m, star[i], v, m.points[v])));
      auto keeps_floors = [&](const Vec3& c) {
        for (int32_t i = start[v]; i < start[v + 1]; ++i)
          if (min_dihedral(m, star[i], v, c) < floors[static_cast<size_t>(i - start[v])])
            return false;
        return true;
      };
      Vec3 best = m.points[v];
      double best_val = star_non_ortho(v, best);
      double step = shortest_edge_around(v) / 3.0;
      for (int shrink = 0; shrink < 5; ++shrink, step *= 0.5) {
        bool improved = true;
        for (int guard = 0; improved && guard < non_ortho_steps; ++guard) {
          improved = false;
          const Vec3 base = best;
          for (const Vec3& d : dirs) {
            const Vec3 c = base + step * d;
            const double val = star_non_ortho(v, c, best_val - 1e-9);
            if (val >= best_val - 1e-9) continue;
            if (!keeps_floors(c)) continue;
            if (val < best_val - 1e-9) best_val = val, best = c, improved = true;
          }
        }
      }
      if (best != m.points[v]) move(v, best);
    }
    // Only the listed faces and those of tets with a moved corner can have changed.
    for (int32_t t : touched)
      for (int i = 0; i < 4; ++i) {
        const int32_t n = across[4 * static_cast<size_t>(t) + i];
        if (n < 0) continue;
        if (n > t) {
          skewed.push_back(4 * static_cast<int64_t>(t) + i);
        } else {
          for (int j = 0; j < 4; ++j)
            if (across[4 * static_cast<size_t>(n) + j] == t)
              skewed.push_back(4 * static_cast<int64_t>(n) + j);
        }
      }
    touched.clear();
    std::sort(skewed.begin(), skewed.end());
    skewed.erase(std::unique(skewed.begin(), skewed.end()), skewed.end());
    skewed.erase(
        std::remove_if(skewed.begin(), skewed.end(), [&](int64_t s) { return !skewed_face(s); }),
        skewed.end());
  }
  r.non_orthogonal_after = static_cast<int64_t>(skewed.size());
  return r;
}

}  // namespace arbor
