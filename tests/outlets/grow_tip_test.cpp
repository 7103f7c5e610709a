#include "outlets/grow_tip.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/shapes.h"
#include "core/topology.h"
#include "outlets/cut_plane.h"
#include "outlets/find_outlets.h"

namespace arbor {
namespace {

int32_t nearest_vertex(const TriMesh& m, const Vec3& p) {
  int32_t best = 0;
  for (int32_t v = 1; v < m.num_vertices(); ++v)
    if ((m.points[v] - p).squaredNorm() < (m.points[best] - p).squaredNorm()) best = v;
  return best;
}

// A tube of 8 vertices around (radius 1, sides single triangles `length` long) whose ends
// are chisels, as a decimation leaves a thin vessel's round end: each end's ring is joined
// to a ridge of two vertices (x = ±0.5, `height` beyond the ring). Its last two vertices
// are the top ridge's.
TriMesh make_chisel_tube(double length, double height, double half_ridge = 0.5) {
  const int n = 8;
  TriMesh m;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * (i + 0.5) / n;
      m.points.emplace_back(std::cos(a), std::sin(a), length * k);
    }
  for (int k = 0; k < 2; ++k) {
    const double z = k == 0 ? -height : length + height;
    m.points.emplace_back(half_ridge, 0.0, z);
    m.points.emplace_back(-half_ridge, 0.0, z);
  }
  auto ring = [&](int k, int i) { return static_cast<int32_t>(k * n + (i % n)); };
  for (int i = 0; i < n; ++i) {
    m.triangles.push_back({ring(0, i), ring(0, i + 1), ring(1, i + 1)});
    m.triangles.push_back({ring(0, i), ring(1, i + 1), ring(1, i)});
  }
  // Ring vertices 6, 7, 0, 1 lie at x > 0 and go to the ridge's +x vertex, 2-5 to its -x
  // one; two triangles join the ridge edge across y > 0 and y < 0. Counter-clockwise seen
  // from +z, reversed for the bottom end.
  for (int k = 0; k < 2; ++k) {
    const int32_t rp = 2 * n + 2 * k, rm = rp + 1;
    std::vector<Tri> end = {{rp, ring(k, 6), ring(k, 7)}, {rp, ring(k, 7), ring(k, 0)},
                            {rp, ring(k, 0), ring(k, 1)}, {rp, ring(k, 1), ring(k, 2)},
                            {rp, ring(k, 2), rm},         {rm, ring(k, 2), ring(k, 3)},
                            {rm, ring(k, 3), ring(k, 4)}, {rm, ring(k, 4), ring(k, 5)},
                            {rm, ring(k, 5), ring(k, 6)}, {rm, ring(k, 6), rp}};
    for (Tri t : end) {
      if (k == 0) std::swap(t[1], t[2]);
      m.triangles.push_back(t);
    }
  }
  return m;
}

TEST(Seeds, EllipsoidPolesFirstAndRuleHolds) {
  TriMesh m = make_icosphere(1.0, 4);
  for (Vec3& p : m.points) p.z() *= 3.0;  // semi-axes 1, 1, 3: IRC 1/3 at the poles
  const Topology topo = build_topology(m);
  const TipContext ctx = make_tip_context(m, topo, 0);
  const std::vector<int32_t> seeds = select_seeds(ctx);
  ASSERT_FALSE(seeds.empty());
  EXPECT_NEAR(std::abs(m.points[seeds[0]].z()), 3.0, 1e-9);
  EXPECT_NEAR(ctx.icc.irc[seeds[0]], 1.0 / 3.0, 0.01);
  for (size_t i = 0; i < seeds.size(); ++i) {
    const int32_t v = seeds[i];
    EXPECT_LT(ctx.curv.k1[v], 0);
    EXPECT_LT(ctx.curv.k2[v], 0);
    EXPECT_LE(ctx.icc.irc[v], 0.5 * 2.0 + 1e-12);  // half the smallest box side (2)
    if (i > 0) EXPECT_LE(ctx.icc.irc[seeds[i - 1]], ctx.icc.irc[v] + 1e-8);
  }
}

// The angle deficit is π/2 at a cube's corners and sums to 4π over a closed surface. A
// decimated end folded into a chisel has no vertex round enough for the curvature ratio,
// so no seed by the paper's criterion and no tip (coarse_extreme's ends without a seed);
// its ridge vertices hold most of its 2π and are seeds by OutletParams::seed_deficit_deg.
// The finder then cuts at least one of the toy's two ends across its tube.
TEST(Seeds, AngleDeficitOfACubeAndOfChiselEnds) {
  TriMesh cube;
  for (int i = 0; i < 8; ++i) cube.points.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  cube.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  const Topology ct = build_topology(cube);
  ASSERT_TRUE(is_closed(ct));
  for (int32_t v = 0; v < 8; ++v) EXPECT_NEAR(angle_deficit(cube, ct, v), M_PI / 2, 1e-12);

  // A chisel end 0.8 radii long whose ridge nearly spans the tube: its two vertices are
  // flat along the ridge (κ2/κ1 = 0.11, under the ratio's 0.15) but hold 96° each of the
  // end's turn.
  const TriMesh m = make_chisel_tube(6.0, 0.8, 0.8);
  const Topology topo = build_topology(m);
  ASSERT_TRUE(is_closed(topo));
  double total = 0;
  for (int32_t v = 0; v < m.num_vertices(); ++v) total += angle_deficit(m, topo, v);
  EXPECT_NEAR(total, 4 * M_PI, 1e-9);  // Gauss-Bonnet for a sphere
  const TipContext ctx = make_tip_context(m, topo, 0);
  const std::vector<int32_t> by_ratio = select_seeds(ctx, 0.15);
  const std::vector<int32_t> with_deficit = select_seeds(ctx, 0.15, 60.0);
  auto has = [](const std::vector<int32_t>& s, int32_t v) {
    return std::find(s.begin(), s.end(), v) != s.end();
  };
  for (int32_t v = 2 * 8; v < m.num_vertices(); ++v) {  // the two ridges
    SCOPED_TRACE("ridge vertex " + std::to_string(v));
    EXPECT_LT(ctx.curv.k2[v], 0.0);
    EXPECT_GT(ctx.curv.k2[v], 0.15 * ctx.curv.k1[v]);
    EXPECT_GT(angle_deficit(m, topo, v), 90.0 * M_PI / 180.0);
    EXPECT_FALSE(has(by_ratio, v));
    EXPECT_TRUE(has(with_deficit, v));
  }
  for (int32_t v : by_ratio) EXPECT_TRUE(has(with_deficit, v));  // only added to
  OutletParams ratio_only;
  ratio_only.seed_deficit_deg = 0;
  ratio_only.fail_without_tips = false;
  EXPECT_TRUE(find_outlets(m, topo, ratio_only).tips.empty());
  const OutletResult found = find_outlets(m, topo, OutletParams{});
  ASSERT_FALSE(found.tips.empty());
  for (const Tip& t : found.tips) {  // cut across the tube near an end's ring (z = 0 or 6)
    EXPECT_GT(std::abs(t.normal.normalized().z()), 0.99);
    EXPECT_LT(std::hypot(t.center.x(), t.center.y()), 0.05);
    EXPECT_LT(std::min(std::abs(t.center.z()), std::abs(t.center.z() - 6.0)), 0.8);
    EXPECT_GT(t.radius, 0.8);
    EXPECT_LT(t.radius, 1.1);
  }
}

TEST(Seeds, SaddleRegionsAreNeverSeeds) {
  // Torus R = 3, r = 1: the outer half (rho > 3) is doubly convex with IRC 1, half the box
  // height, and is all seeds; the inner half (rho < 3) is saddle-shaped and holds none.
  const TriMesh m = make_torus(3.0, 1.0, 120, 40);
  const Topology topo = build_topology(m);
  const TipContext ctx = make_tip_context(m, topo, 0);
  const std::vector<int32_t> seeds = select_seeds(ctx);
  ASSERT_FALSE(seeds.empty());
  auto rho = [&](int32_t v) { return std::hypot(m.points[v].x(), m.points[v].y()); };
  int convex = 0, convex_seeds = 0;
  for (int32_t v = 0; v < m.num_vertices(); ++v) convex += rho(v) > 3.0 + 1e-6;
  for (int32_t v : seeds) {
    EXPECT_GE(rho(v), 3.0 - 1e-9) << "saddle vertex " << v << " is a seed";  // K >= 0 half only
    convex_seeds += rho(v) > 3.0 + 1e-6;
  }
  EXPECT_GT(convex, 0);
  EXPECT_EQ(convex_seeds, convex);  // every strictly convex vertex is a seed
}

TEST(SpherePatch, CapOfASphere) {
  const double R = 1.0, rho = 0.6;
  const TriMesh m = make_icosphere(R, 5);
  const Topology topo = build_topology(m);
  const TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws(m);
  SpherePatch p;
  extract_sphere_patch(ctx, ws, 0, m.points[0], rho, p);
  EXPECT_EQ(p.euler, 1);
  EXPECT_EQ(p.noise_holes, 0);
  const double a = rho * std::sqrt(1 - rho * rho / (4 * R * R));  // rim circle radius
  EXPECT_NEAR(p.rim.length, 2 * M_PI * a, 0.01 * 2 * M_PI * a);
  Vec3 n;
  double planarity;
  ASSERT_TRUE(rim_plane(p.rim, &n, &planarity));
  EXPECT_LT(planarity, 1e-3);
  EXPECT_GT(std::abs(n.dot(m.points[0].normalized())), 0.999);
  for (int32_t t : p.triangles)
    for (int32_t v : m.triangles[t]) EXPECT_LT((m.points[v] - m.points[0]).norm(), rho);
}

TEST(SpherePatch, SpikeIsANoiseHole) {
  TriMesh m = make_icosphere(1.0, 4);
  const Topology topo = build_topology(m);
  const int32_t spike = 100;
  const Vec3 base = m.points[spike];
  m.points[spike] *= 1.5;
  const TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws(m);
  SpherePatch p;
  int32_t neighbour = -1;
  for_each_outgoing(m, topo, spike, [&](int32_t h) { neighbour = he_target(m, h); });
  extract_sphere_patch(ctx, ws, neighbour, base, 0.4, p);
  EXPECT_EQ(p.noise_holes, 1);
  EXPECT_EQ(p.euler, 0);  // an annulus before filling, a disc after
}

TEST(GrowTip, CapsulePoleGrowsIntoATip) {
  const double r = 1.0, L = 8.0;
  const TriMesh m = make_capsule(r, L, 48);
  const Topology topo = build_topology(m);
  const TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws(m);
  const int32_t pole = nearest_vertex(m, Vec3(0, 0, L + r));
  const GrowResult g = grow_tip(ctx, ws, pole, OutletParams{});
  ASSERT_TRUE(g.accepted) << g.reason;
  EXPECT_LT(std::hypot(g.center.x(), g.center.y()), 1e-3);
  EXPECT_GT(g.center.z(), L - 0.5 * r);
  EXPECT_LE(g.center.z(), L + 1e-3);
  EXPECT_GT(g.radius, 1.05 * r);
  EXPECT_LT(g.radius, 1.6 * r);
  EXPECT_EQ(g.patch.euler, 1);
  EXPECT_GE(g.iterations, 2);
  // Its 2-ring stays within a few edges: no smaller start (OutletParams::coarse_start_edges).
  const GrowResult none = grow_tip_from_coarse_start(ctx, ws, pole, OutletParams{});
  EXPECT_FALSE(none.accepted);
  EXPECT_EQ(none.reason, "no smaller start");
}

TEST(GrowTip, TubeAndTorusSeedsAreRejected) {
  {
    const TriMesh m = make_capsule(1.0, 8.0, 48);
    const Topology topo = build_topology(m);
    const TipContext ctx = make_tip_context(m, topo, 0);
    Workspace ws(m);
    const GrowResult g = grow_tip(ctx, ws, nearest_vertex(m, Vec3(1, 0, 4)), OutletParams{});
    EXPECT_FALSE(g.accepted);
    EXPECT_EQ(g.reason, "tube segment (chi = 0)");
  }
  {
    const TriMesh m = make_torus(3.0, 1.0, 120, 40);
    const Topology topo = build_topology(m);
    const TipContext ctx = make_tip_context(m, topo, 0);
    Workspace ws(m);
    for (int32_t seed : select_seeds(ctx)) {
      EXPECT_FALSE(grow_tip(ctx, ws, seed, OutletParams{}).accepted) << seed;
      break;
    }
  }
}

// A decimated end (a coarse_extreme vessel): a fan of 8 triangles caps the tube, whose sides
// are single triangles 6 radii long. The pole's 2-ring is the far end's ring: the first
// sphere holds the whole vessel and is no disc. Grown again from the part of the 2-ring
// within one curvature radius (its 1-ring, the end's rim), the end is a tip of the tube's
// radius, cut across the axis near the fan's rim.
TEST(GrowTip, DecimatedEndGrowsAgainFromACurvatureRadius) {
  const int n = 8;
  const double r = 1.0, L = 6.0;
  TriMesh m;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * (i + 0.5 * k) / n;
      m.points.emplace_back(r * std::cos(a), r * std::sin(a), L * k);
    }
  m.points.emplace_back(0.0, 0.0, -0.8 * r);
  m.points.emplace_back(0.0, 0.0, L + 0.8 * r);
  const int32_t bottom = 2 * n, top = 2 * n + 1;
  for (int i = 0; i < n; ++i) {
    const int32_t a = i, b = (i + 1) % n, c = n + i, d = n + (i + 1) % n;
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({b, d, c});
    m.triangles.push_back({bottom, b, a});
    m.triangles.push_back({top, c, d});
  }
  const Topology topo = build_topology(m);
  ASSERT_TRUE(is_closed(topo));
  const TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws(m);
  OutletParams once;
  once.coarse_start_edges = 0;
  const GrowResult from_2ring = grow_tip(ctx, ws, top, once);
  const GrowResult g = grow_tip(ctx, ws, top, OutletParams{});
  EXPECT_FALSE(from_2ring.accepted);
  EXPECT_EQ(from_2ring.reason, "not a disc");  // the whole closed vessel
  EXPECT_GT(from_2ring.radius, 0.5 * L);
  ASSERT_TRUE(g.accepted) << g.reason;
  EXPECT_EQ(g.patch.euler, 1);
  EXPECT_LT(std::hypot(g.center.x(), g.center.y()), 1e-6);
  EXPECT_GT(g.center.z(), L - 0.5 * r);
  EXPECT_LT(g.center.z(), L + 0.8 * r);
  EXPECT_GT(g.radius, r);
  EXPECT_LT(g.radius, 1.5 * r);
  // The smaller start alone gives the same tip (a finely meshed end has none:
  // GrowTip.CapsulePoleGrowsIntoATip).
  const GrowResult small = grow_tip_from_coarse_start(ctx, ws, top, OutletParams{});
  ASSERT_TRUE(small.accepted) << small.reason;
  EXPECT_NEAR(small.radius, g.radius, 1e-12);
  // Both say so (find_outlets then does not grow it a third time when its plane fails).
  EXPECT_TRUE(g.coarse_start);
  EXPECT_TRUE(small.coarse_start);
  EXPECT_FALSE(from_2ring.coarse_start);
  // The other end alike (its ring turned by half a step).
  const GrowResult gb = grow_tip(ctx, ws, bottom, OutletParams{});
  ASSERT_TRUE(gb.accepted) << gb.reason;
  EXPECT_LT(gb.center.z(), 0.5 * r);
  EXPECT_GT(gb.center.z(), -0.8 * r);
  EXPECT_NEAR(gb.radius, g.radius, 1e-9);
}

// A capsule's end with a knob: the vertices within `cone_deg` of the pole pushed out along
// their direction from the dome's centre (0, 0, L) by up to `height` at the pole, tapering
// linearly to 0 at `cone_deg` (the last voxel of a thin vessel standing out of its rounded
// end).
TriMesh make_knobbed_capsule(double r, double L, double height, double cone_deg) {
  TriMesh m = make_capsule(r, L, 48);
  const Vec3 c(0, 0, L);
  for (Vec3& p : m.points) {
    if (p.z() <= L) continue;
    const Vec3 d = (p - c).normalized();
    const double a = std::acos(std::clamp(d.z(), -1.0, 1.0)) * 180.0 / M_PI;
    if (a < cone_deg) p += height * (1.0 - a / cone_deg) * d;
  }
  return m;
}

// The first sphere of a seed on the dome beside the knob is centred near the dome's centre
// and leaves the knob's top out: a disc with one hole, a tube band by χ. The knob lies within
// 1.25 of that sphere's radii, so the growth goes on over it (OutletParams::
// end_piece_iterations) and ends at the tip, centred on the axis, and its cut plane is
// across the tube. Without the rule every one of these seeds is rejected.
TEST(GrowTip, KnobOnAnEndIsGrownOver) {
  const double r = 1.0, L = 8.0;
  const TriMesh m = make_knobbed_capsule(r, L, 0.25 * r, 20.0);
  const Topology topo = build_topology(m);
  const TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws(m);
  OutletParams never;
  never.end_piece_iterations = 0;
  for (double deg : {40.0, 50.0, 60.0, 70.0}) {
    const double a = deg * M_PI / 180.0;
    const int32_t seed = nearest_vertex(m, Vec3(r * std::sin(a), 0, L + r * std::cos(a)));
    const GrowResult g0 = grow_tip(ctx, ws, seed, never);
    EXPECT_FALSE(g0.accepted) << deg;
    EXPECT_EQ(g0.reason, "tube segment (chi = 0)") << deg;
    EXPECT_EQ(g0.iterations, 1) << deg;
    const GrowResult g = grow_tip(ctx, ws, seed, OutletParams{});
    ASSERT_TRUE(g.accepted) << deg << ": " << g.reason;
    EXPECT_EQ(g.patch.euler, 1) << deg;
    EXPECT_LT(std::hypot(g.center.x(), g.center.y()), 1e-3) << deg;
    EXPECT_GT(g.center.z(), L) << deg;
    EXPECT_LT(g.center.z(), L + 0.5 * r) << deg;
    EXPECT_GT(g.radius, 1.2 * r) << deg;
    EXPECT_LT(g.radius, 1.6 * r) << deg;
    const CutPlaneResult c = orient_cut_plane(ctx, ws, seed, g, OutletParams{});
    ASSERT_TRUE(c.ok) << deg << ": " << c.reason;
    EXPECT_GT(c.normal.z(), std::cos(2.0 * M_PI / 180.0)) << deg;
    EXPECT_NEAR(c.radius, r, 0.05 * r) << deg;
  }
  // A knob that stands out further than 1.25 sphere radii is not grown over.
  const TriMesh tall = make_knobbed_capsule(r, L, 0.5 * r, 20.0);
  const Topology tall_topo = build_topology(tall);
  const TipContext tall_ctx = make_tip_context(tall, tall_topo, 0);
  Workspace tall_ws(tall);
  const int32_t seed = nearest_vertex(tall, Vec3(r * std::sin(1.0), 0, L + r * std::cos(1.0)));
  const GrowResult t = grow_tip(tall_ctx, tall_ws, seed, OutletParams{});
  EXPECT_FALSE(t.accepted);
  EXPECT_EQ(t.reason, "tube segment (chi = 0)");
}

}  // namespace
}  // namespace arbor
