#include "outlets/grow_tip.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/shapes.h"
#include "core/topology.h"

namespace arbor {
namespace {

int32_t nearest_vertex(const TriMesh& m, const Vec3& p) {
  int32_t best = 0;
  for (int32_t v = 1; v < m.num_vertices(); ++v)
    if ((m.points[v] - p).squaredNorm() < (m.points[best] - p).squaredNorm()) best = v;
  return best;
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

}  // namespace
}  // namespace arbor
