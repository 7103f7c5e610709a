#include "outlets/refine_coarse.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/orientation.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "outlets/find_outlets.h"

using namespace arbor;

namespace {

// A decimated thin vessel: a triangular prism of circumradius 1 whose sides run the whole
// `length` in `segments` long quads (edges `length / segments` along, √3 around), closed by
// a pyramid of height 1 at each end. Outward-oriented.
TriMesh make_decimated_prism(double length, int segments) {
  TriMesh m;
  for (int k = 0; k <= segments; ++k)
    for (int i = 0; i < 3; ++i) {
      const double a = 2.0 * M_PI * i / 3.0 + 0.3 * k;  // a slight twist, as decimation leaves
      m.points.emplace_back(std::cos(a), std::sin(a), length * k / segments);
    }
  const int32_t bottom = static_cast<int32_t>(m.points.size());
  m.points.emplace_back(0.0, 0.0, -1.0);
  m.points.emplace_back(0.0, 0.0, length + 1.0);
  const int32_t top = bottom + 1;
  auto v = [](int k, int i) { return static_cast<int32_t>(3 * k + (i % 3)); };
  for (int k = 0; k < segments; ++k)
    for (int i = 0; i < 3; ++i) {
      m.triangles.push_back({v(k, i), v(k, i + 1), v(k + 1, i + 1)});
      m.triangles.push_back({v(k, i), v(k + 1, i + 1), v(k + 1, i)});
    }
  for (int i = 0; i < 3; ++i) {
    m.triangles.push_back({bottom, v(0, i + 1), v(0, i)});
    m.triangles.push_back({top, v(segments, i), v(segments, i + 1)});
  }
  return m;
}

double longest_edge(const TriMesh& m) {
  double l = 0;
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) l = std::max(l, (m.points[t[(k + 1) % 3]] - m.points[t[k]]).norm());
  return l;
}

}  // namespace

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

// A decimated thin vessel keeps its long straight edges along the tube (4 here, against √3
// around), which never turn and so are never split by the normal rule: the refined tube's
// triangles stay needles and a vertex's 2-ring spans the vessel's length (on the
// coarse_extreme family that sphere starts at 3–4 radii and the growth ends as a tube band).
// With long_edge_ratio they are split too, and both ends are still tips cut across the axis.
// (On this clean prism the needles also give both tips; the family test,
// AnatomyFamilies.ExtremelyCoarseDecimatedTubes, is the one that fails without the rule.)
TEST(RefineCoarse, LongEdgesAlongADecimatedTubeAreSplit) {
  const TriMesh prism = make_decimated_prism(12.0, 3);
  const Topology topo = build_topology(prism);
  ASSERT_TRUE(is_closed(topo));
  ASSERT_TRUE(is_outward(prism, topo));
  RefineCoarseParams needles;
  needles.long_edge_ratio = 0;
  needles.needle_length = 0;
  const TriMesh thin = refine_coarse_regions(prism, topo, needles);
  const TriMesh refined = refine_coarse_regions(prism, topo, RefineCoarseParams{});
  EXPECT_GE(longest_edge(thin), 3.9);  // the sides' edges along the tube, unsplit
  // Each of them split at least once (the quads' diagonals are the longest edges left).
  EXPECT_LT(longest_edge(refined), 0.6 * longest_edge(thin));
  EXPECT_GT(refined.num_triangles(), thin.num_triangles());
  OutletParams fp;
  fp.fail_without_tips = false;
  const OutletResult tips = find_outlets(refined, build_topology(refined), fp);
  ASSERT_EQ(tips.tips.size(), 2u);
  for (const Tip& t : tips.tips) {
    EXPECT_GT(std::abs(t.normal.normalized().z()), 0.9);
    EXPECT_GT(t.radius, 0.5);
  }
}

// A wide decimated tube (the root of a decimated tree): 14 points around a radius of 2,
// sides of single triangles 20 long, flat fan ends. Nothing turns fast enough for the
// normal rule, but every side is a needle (20 long, 0.87 high; the median edge is a fan
// spoke of 2): split at midpoints until no needle is left, the shape exactly kept.
TEST(RefineCoarse, NeedlesAreSplitAndTheShapeKept) {
  const int n = 14;
  const double r = 2.0, len = 20.0;
  TriMesh m;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * i / n;
      m.points.emplace_back(r * std::cos(a), r * std::sin(a), len * k);
    }
  m.points.emplace_back(0.0, 0.0, 0.0);
  m.points.emplace_back(0.0, 0.0, len);
  for (int i = 0; i < n; ++i) {
    const int32_t a = i, b = (i + 1) % n;
    m.triangles.push_back({a, b, n + b});
    m.triangles.push_back({a, n + b, n + a});
    m.triangles.push_back({2 * n, b, a});
    m.triangles.push_back({2 * n + 1, n + a, n + b});
  }
  const Topology topo = build_topology(m);
  ASSERT_TRUE(is_closed(topo));
  ASSERT_TRUE(is_outward(m, topo));
  RefineCoarseParams p;
  p.max_normal_turn_deg = 0;  // the needle rule alone
  RefineCoarseReport rep;
  const TriMesh out = refine_coarse_regions(m, topo, p, &rep);
  const Topology t2 = build_topology(out);
  EXPECT_TRUE(is_closed(t2));
  EXPECT_GT(rep.needle_splits, 0);
  EXPECT_EQ(rep.needle_splits, rep.split_edges);
  // Midpoints only: the enclosed volume and every point's distance from the axis are kept.
  EXPECT_NEAR(signed_volume(out), signed_volume(m), 1e-9 * signed_volume(m));
  for (const Vec3& x : out.points) {
    const double d = std::hypot(x.x(), x.y());
    if (x.z() > 1e-9 && x.z() < len - 1e-9) EXPECT_GT(d, r * std::cos(M_PI / n) - 1e-9);
  }
  // No needle left: every edge at most 2.5 spokes long or at most 6 of its heights.
  for (int32_t h = 0; h < 3 * out.num_triangles(); ++h) {
    const double l = (out.points[he_target(out, h)] - out.points[he_origin(out, h)]).norm();
    const double height = triangle_normal2(out, he_face(h)).norm() / l;
    EXPECT_TRUE(l <= 2.5 * r + 1e-9 || l <= 6.0 * height + 1e-9) << "edge of length " << l;
  }
  // Four rounds split a side 20 long down to 20 / 16 at least, 20 / 4 at most.
  EXPECT_LE(longest_edge(out), 0.3 * len);
  EXPECT_GE(longest_edge(out), len / 16);
}

TEST(RefineCoarse, NegativeLongEdgeRatioIsRefused) {
  const TriMesh capsule = make_capsule(1.0, 4.0, 8);
  RefineCoarseParams p;
  p.long_edge_ratio = -1;
  EXPECT_THROW(refine_coarse_regions(capsule, build_topology(capsule), p), InvalidInput);
}
