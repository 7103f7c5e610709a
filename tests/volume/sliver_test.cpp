#include "volume/sliver.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <utility>

#include "core/log.h"
#include "fixtures.h"
#include "volume/quality.h"
#include "volume/tetrahedralize.h"

namespace arbor {
namespace {

struct Quiet {
  Quiet() { set_verbosity(Verbosity::quiet); }
};
const Quiet quiet_logs;

// A TetGen box whose interior vertices are pushed off their places by a fixed pattern.
TetMesh shaken_box(int cells) {
  TetMesh m = tetrahedralize_surface(test::make_labelled_box(2, 2, 2, cells, cells, cells), {});
  std::vector<char> on_surface(m.points.size(), 0);
  for (const Tri& f : m.boundary_faces)
    for (int32_t v : f) on_surface[v] = 1;
  for (size_t v = 0; v < m.points.size(); ++v)
    if (!on_surface[v]) {
      const double s = 0.02 * static_cast<double>(v % 7) - 0.06;
      m.points[v] += Vec3(s, -0.5 * s, 0.7 * s);
    }
  for (int64_t t = 0; t < m.num_tets(); ++t)
    if (tet_volume(m, t) <= 0) ADD_FAILURE() << "the shaken box has an inverted tet " << t;
  return m;
}

// Tets below target_deg and internal faces above max_deg non-orthogonality, measured on
// the whole mesh.
std::pair<int64_t, int64_t> count_bad(const TetMesh& m, double target_deg, double max_deg) {
  int64_t tets = 0, faces = 0;
  const std::vector<int32_t> nb = tet_face_neighbours(m);
  auto centre = [&](int32_t t) {
    const auto& k = m.tets[t];
    return Vec3(0.25 * (m.points[k[0]] + m.points[k[1]] + m.points[k[2]] + m.points[k[3]]));
  };
  for (int32_t t = 0; t < static_cast<int32_t>(m.num_tets()); ++t) {
    const auto& k = m.tets[t];
    double lo, hi;
    tet_dihedral_range_deg(m.points[k[0]], m.points[k[1]], m.points[k[2]], m.points[k[3]], lo, hi);
    tets += lo < target_deg;
    for (int i = 0; i < 4; ++i) {
      const int32_t n = nb[4 * static_cast<size_t>(t) + i];
      if (n <= t) continue;
      const Vec3 &a = m.points[k[(i + 1) % 4]], &b = m.points[k[(i + 2) % 4]],
                 &c = m.points[k[(i + 3) % 4]];
      Vec3 sf = (b - a).cross(c - a);
      if (sf.dot(m.points[k[i]] - a) > 0) sf = -sf;
      const Vec3 d = centre(n) - centre(t);
      faces += std::acos(d.dot(sf) / (d.norm() * sf.norm())) * 180 / M_PI > max_deg;
    }
  }
  return {tets, faces};
}

TEST(Sliver, UnreachableTargetEndsWithinTheBudget) {
  // No tet of a tiling reaches 60 deg everywhere (the regular tet has 70.5 deg and does
  // not tile space): most tets stay bad, every round works on all of them.
  TetMesh m = shaken_box(3);
  const int64_t nt = m.num_tets();
  SliverParams p;
  p.target_deg = 60;
  p.rounds = 2;
  p.around_per_tet = 6;
  p.max_steps = 2;
  p.max_non_orthogonality_deg = 180;  // no second search
  const SliverResult r = improve_slivers(m, p);
  EXPECT_GT(r.bad_before, nt / 2);
  EXPECT_GT(r.bad_after, nt / 2);
  // Each round: at most 4 corners per bad tet, then around_per_tet + 4 vertices per bad
  // tet, whatever the mesh.
  EXPECT_GT(r.searches, 0);
  EXPECT_LE(r.searches, p.rounds * nt * (4 + p.around_per_tet + 4));
  EXPECT_LE(r.moved, r.searches);
  for (int64_t t = 0; t < nt; ++t) EXPECT_GT(tet_volume(m, t), 0) << "tet " << t;
}

// The non-orthogonality search never makes a new sliver: every tet around a moved vertex
// stays at or above min(target, its angle before), so the tets below the target after it
// are no more than after the dihedral search alone. (With only the star's minimum kept, the
// count rose: on the capped coarse_extreme seed 1, 531 → 545 tets below 10°.)
TEST(Sliver, NonOrthogonalityMovesMakeNoNewSlivers) {
  for (const double target : {20.0, 25.0, 30.0}) {
    SliverParams dihedral_only, both;
    dihedral_only.target_deg = both.target_deg = target;
    dihedral_only.max_non_orthogonality_deg = 180;
    both.max_non_orthogonality_deg = 35;
    TetMesh a = shaken_box(4), b = shaken_box(4);
    improve_slivers(a, dihedral_only);
    const SliverResult rb = improve_slivers(b, both);
    EXPECT_GT(rb.non_orthogonal_before, 0);
    EXPECT_LE(count_bad(b, target, 180).first, count_bad(a, target, 180).first)
        << "target " << target;
  }
}

TEST(Sliver, TetGenNeighboursAreTheFaceNeighbours) {
  std::vector<int32_t> nb;
  const TetMesh m = tetrahedralize_surface(test::make_labelled_box(2, 3, 1, 4, 5, 3), {}, {}, &nb);
  EXPECT_EQ(nb, tet_face_neighbours(m));
  int64_t open = 0;
  for (int32_t n : nb) open += n < 0;
  EXPECT_EQ(open, m.num_boundary_faces());
}

TEST(Sliver, SameResultForAnyThreadCount) {
  SliverParams p;
  p.target_deg = 25;
  p.max_non_orthogonality_deg = 40;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  TetMesh one = shaken_box(4);
  const SliverResult a = improve_slivers(one, p);
  omp_set_num_threads(std::max(2, threads));
  TetMesh two = shaken_box(4);
  const SliverResult b = improve_slivers(two, p);
  omp_set_num_threads(threads);
  EXPECT_GT(a.bad_before, 0);
  EXPECT_GT(a.non_orthogonal_before, 0);
  EXPECT_GT(a.moved, 0);
  EXPECT_EQ(a.moved, b.moved);
  EXPECT_EQ(a.searches, b.searches);
  EXPECT_EQ(a.bad_after, b.bad_after);
  EXPECT_EQ(a.non_orthogonal_after, b.non_orthogonal_after);
  EXPECT_EQ(one.points, two.points);
  // Only the changed neighbourhoods are measured again: the counts are the whole mesh's.
  const auto [tets, faces] = count_bad(one, p.target_deg, p.max_non_orthogonality_deg);
  EXPECT_EQ(a.bad_after, tets);
  EXPECT_EQ(a.non_orthogonal_after, faces);
}

}  // namespace
}  // namespace arbor
