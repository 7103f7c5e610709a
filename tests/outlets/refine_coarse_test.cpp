#include "outlets/refine_coarse.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "outlets/find_outlets.h"

using namespace arbor;

namespace {}  // namespace

// A capsule of 4 points around (a decimated thin vessel): every edge of its square tube
// and its pointed ends turns 90°, a crease by the 70° rule. Before coarse_crease_share
// nothing was split and no tip was found; now the tube is refined and rounded (the new
// points across each side lie at 0.88 r, the chord's midpoint at 0.71 r) and both ends are
// tips.
TEST(RefineCoarse, FourAroundTubeIsRefinedThoughEveryEdgeIsACrease) {
  const TriMesh capsule = make_capsule(1.0, 8.0, 4);
  const Topology topo = build_topology(capsule);
  RefineCoarseParams creases_kept;
  creases_kept.coarse_crease_share = 1.0;
  RefineCoarseReport before, now;
  const TriMesh same = refine_coarse_regions(capsule, topo, creases_kept, &before);
  EXPECT_EQ(before.split_edges, 0);
  EXPECT_EQ(same.num_triangles(), capsule.num_triangles());

  const TriMesh refined = refine_coarse_regions(capsule, topo, RefineCoarseParams{}, &now);
  EXPECT_GT(now.split_edges, 0);
  EXPECT_EQ(now.levels, 2);
  int mid_tube = 0;
  double min_r = 1e300;
  for (size_t v = capsule.points.size(); v < refined.points.size(); ++v) {
    const Vec3& x = refined.points[v];
    if (x.z() < 2.0 || x.z() > 6.0) continue;
    ++mid_tube;
    min_r = std::min(min_r, std::hypot(x.x(), x.y()));
  }
  EXPECT_GE(mid_tube, 8);
  EXPECT_GT(min_r, 0.8);  // rounder than the square's chords (0.707)
  EXPECT_LE(min_r, 1.0 + 1e-9);

  OutletParams fp;
  fp.fail_without_tips = false;
  const OutletResult tips = find_outlets(refined, build_topology(refined), fp);
  ASSERT_EQ(tips.tips.size(), 2u);
  for (const Tip& t : tips.tips) EXPECT_GT(std::abs(t.normal.normalized().z()), 0.9);
  EXPECT_TRUE(find_outlets(same, build_topology(same), fp).tips.empty());
}

// The rim of a flat end on a finer tube (8 around) is a crease among edges that turn
// gently: it stays a feature, so the refinement is exactly the one that keeps every crease,
// while the tube itself is refined. Taking every crease for a facet changes it.
TEST(RefineCoarse, FlatEndRimStaysAFeature) {
  const TriMesh capsule = make_capsule_flat_end(1.0, 6.0, 8);
  const Topology topo = build_topology(capsule);
  RefineCoarseReport rep;
  const TriMesh refined = refine_coarse_regions(capsule, topo, RefineCoarseParams{}, &rep);
  EXPECT_GT(rep.split_edges, 0);
  RefineCoarseParams creases_kept, all_facets;
  creases_kept.coarse_crease_share = 1.0;
  all_facets.coarse_crease_share = 1e-6;
  const TriMesh kept = refine_coarse_regions(capsule, topo, creases_kept);
  ASSERT_EQ(refined.points.size(), kept.points.size());
  EXPECT_EQ(refined.points, kept.points);
  EXPECT_EQ(refined.triangles, kept.triangles);
  const TriMesh all = refine_coarse_regions(capsule, topo, all_facets);
  EXPECT_GT(all.points.size(), refined.points.size());
  // The new points of that refinement include some on the flat face's rim circle.
  int on_rim = 0;
  for (size_t v = capsule.points.size(); v < all.points.size(); ++v)
    if (std::abs(all.points[v].z()) < 0.05 &&
        std::hypot(all.points[v].x(), all.points[v].y()) > 0.9)
      ++on_rim;
  EXPECT_GT(on_rim, 0);
}

TEST(RefineCoarse, InvalidShareIsRefused) {
  const TriMesh capsule = make_capsule(1.0, 4.0, 8);
  RefineCoarseParams p;
  p.coarse_crease_share = 0;
  EXPECT_THROW(refine_coarse_regions(capsule, build_topology(capsule), p), InvalidInput);
}
