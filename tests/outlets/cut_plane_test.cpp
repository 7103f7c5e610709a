#include "outlets/cut_plane.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/shapes.h"
#include "core/topology.h"
#include "outlets/grow_tip.h"

namespace arbor {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

int32_t nearest_vertex(const TriMesh& m, const Vec3& p) {
  int32_t best = 0;
  for (int32_t v = 1; v < m.num_vertices(); ++v)
    if ((m.points[v] - p).squaredNorm() < (m.points[best] - p).squaredNorm()) best = v;
  return best;
}

struct CapsuleFixture : ::testing::Test {
  double r = 1.0, L = 8.0;
  TriMesh m = make_capsule(r, L, 64);
  Topology topo = build_topology(m);
  TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws{m};
  int32_t pole = nearest_vertex(m, Vec3(0, 0, L + r));
};

TEST_F(CapsuleFixture, AxialCutIsACircle) {
  PlaneCut cut;
  ASSERT_TRUE(
      cut_with_plane(ctx, ws, pole, Vec3(0, 0, 6.03), Vec3::UnitZ(), Vec3(0, 0, L), 4 * r, cut));
  EXPECT_TRUE(cut.clean);
  EXPECT_NEAR(cut.rim.length, 2 * M_PI * r, 0.01 * 2 * M_PI * r);
  EXPECT_NEAR(cut.radius, r, 0.01);
  EXPECT_LT((cut.rim.centroid - Vec3(0, 0, 6.03)).norm(), 1e-6);
  double rho = 1;
  const Vec3 n = cut_normal(ctx, cut.rim, Vec3::UnitZ(), &rho);
  EXPECT_LT(rho, 0.01);
  EXPECT_LT(angle_deg(n, Vec3::UnitZ()), 0.1);
  for (int32_t t : cut.region)
    for (int32_t v : m.triangles[t]) EXPECT_GT(m.points[v].z(), 6.03 - 0.3);
  // seed on the wrong side
  EXPECT_FALSE(
      cut_with_plane(ctx, ws, pole, Vec3(0, 0, 6.03), -Vec3::UnitZ(), Vec3(0, 0, L), 4 * r, cut));
}

TEST_F(CapsuleFixture, LeakingCutIsNotClean) {
  PlaneCut cut;
  ASSERT_TRUE(
      cut_with_plane(ctx, ws, pole, Vec3(0, 0, 2), Vec3::UnitZ(), Vec3(0, 0, L), 2 * r, cut));
  EXPECT_FALSE(cut.clean);  // the region beyond z = 2 leaves the ball of radius 2 at z = L
}

TEST_F(CapsuleFixture, RefinementStraightensATiltedPlane) {
  const Vec3 tilted = Vec3(std::sin(0.35), 0, std::cos(0.35));  // 20°
  CutPlaneResult r;
  r.point = Vec3(0, 0, 6.0);
  r.normal = tilted;
  ASSERT_TRUE(cut_with_plane(ctx, ws, pole, r.point, r.normal, Vec3(0, 0, L), 4 * this->r, r.cut));
  ASSERT_TRUE(r.cut.clean);
  r.min_angle_deg = min_plane_surface_angle_deg(ctx, r.cut.rim, r.normal);
  EXPECT_NEAR(r.min_angle_deg, 70.0, 1.0);
  refine_cut_plane(ctx, ws, pole, Vec3(0, 0, L), 4 * this->r, OutletParams{}, r);
  EXPECT_LT(angle_deg(r.normal, Vec3::UnitZ()), 0.5);
  EXPECT_GT(r.min_angle_deg, 89.0);
  EXPECT_LT(std::hypot(r.point.x(), r.point.y()), 0.01);
}

TEST_F(CapsuleFixture, GrownTipGetsAnOrthogonalPlane) {
  const GrowResult g = grow_tip(ctx, ws, pole, OutletParams{});
  ASSERT_TRUE(g.accepted) << g.reason;
  const CutPlaneResult c = orient_cut_plane(ctx, ws, pole, g, OutletParams{});
  ASSERT_TRUE(c.ok) << c.reason;
  EXPECT_LT(angle_deg(c.normal, Vec3::UnitZ()), 1.0);
  EXPECT_LT(std::hypot(c.point.x(), c.point.y()), 0.01);
  EXPECT_GT(c.point.z(), 0.5 * L);
  EXPECT_LE(c.point.z(), L);
  EXPECT_NEAR(c.radius, r, 0.02);
  EXPECT_GT(c.min_angle_deg, 85.0);
}

// A plane leaning 35° on the tube: its cut is an ellipse, and so are the parallel sections
// below it, whose centroids all lie on the axis.
TEST_F(CapsuleFixture, TubeAxisBelowALeaningCutIsTheAxis) {
  const double a = 35.0 * M_PI / 180.0;
  CutPlaneResult c;
  c.point = Vec3(0, 0, 6.5);
  c.normal = Vec3(std::sin(a), 0, std::cos(a));
  ASSERT_TRUE(cut_with_plane(ctx, ws, pole, c.point, c.normal, Vec3(0, 0, L), 4 * r, c.cut));
  ASSERT_TRUE(c.cut.clean);
  Vec3 axis;
  ASSERT_TRUE(tube_axis_at_cut(ctx, ws, pole, c, Vec3(0, 0, L), 4 * r, {3.0, 0.0, 0.3}, &axis));
  EXPECT_LT(angle_deg(axis, Vec3::UnitZ()), 0.5);
  // Sections above the cut too: still the axis.
  ASSERT_TRUE(tube_axis_at_cut(ctx, ws, pole, c, Vec3(0, 0, L), 4 * r, {3.0, 1.0, 0.4}, &axis));
  EXPECT_LT(angle_deg(axis, Vec3::UnitZ()), 0.5);
  // One section below is not enough for an axis.
  EXPECT_FALSE(tube_axis_at_cut(ctx, ws, pole, c, Vec3(0, 0, L), 4 * r, {0.6, 0.0, 0.3}, &axis));
}

// The wall's own axis around a cut leaning 35°: the fitted normals of the tube within 3
// radii are orthogonal to z whatever the cut's lean (the cap at z > 8 lies beyond the ball);
// within 1.5 radii too; the axis is turned to the side it is asked for.
TEST_F(CapsuleFixture, WallAxisAroundALeaningCutIsTheAxis) {
  const double a = 35.0 * M_PI / 180.0;
  PlaneCut cut;
  const Vec3 n(std::sin(a), 0, std::cos(a));
  ASSERT_TRUE(cut_with_plane(ctx, ws, pole, Vec3(0, 0, 4.5), n, Vec3(0, 0, L), 6 * r, cut));
  ASSERT_TRUE(cut.clean);
  Vec3 axis;
  ASSERT_TRUE(wall_axis_near_cut(ctx, ws, cut, n, 3.0 * r, &axis));
  EXPECT_LT(angle_deg(axis, Vec3::UnitZ()), 0.5);
  ASSERT_TRUE(wall_axis_near_cut(ctx, ws, cut, -n, 1.5 * r, &axis));
  EXPECT_LT(angle_deg(axis, -Vec3::UnitZ()), 0.5);
  // A ball smaller than the cut's own vertices reach holds none of them.
  EXPECT_FALSE(wall_axis_near_cut(ctx, ws, cut, n, 0.1 * r, &axis));
}

// The capsule bent along an arc of radius R = 5 r in the xz-plane (its axis point at arc
// length s: (R − R cos(s/R), 0, R sin(s/R)), tangent (sin(s/R), 0, cos(s/R))), like a
// tortuous thin vessel turning about 10° per half radius. The principal direction of
// centroids spread evenly along an arc is the tangent at the middle of their span. A
// section at depth d along the cut's normal meets the axis R·asin(d/R) of arc further on:
// from 3 r below a cut to the cut the span's middle is 1.61 r below it, a lean of
// 1.61 r / R = 18.4° on the tangent at the cut; from 3 r below to 1 r above it is 1.11 r
// below, 12.7°. (The sections are oblique to the bent axis: about 1° more, measured.)
struct BentCapsule {
  double r = 1.0, L = 8.0, R = 5.0;
  Vec3 axis_point(double s) const { return Vec3(R - R * std::cos(s / R), 0, R * std::sin(s / R)); }
  Vec3 tangent(double s) const { return Vec3(std::sin(s / R), 0, std::cos(s / R)); }
  double arc_of(const Vec3& x) const { return R * std::atan2(x.z(), R - x.x()); }
  TriMesh bend(TriMesh c) const {
    for (Vec3& p : c.points) {
      const Vec3 out(std::cos(p.z() / R), 0, -std::sin(p.z() / R));  // in-plane normal
      p = axis_point(p.z()) + p.x() * out + Vec3(0, p.y(), 0);
    }
    return c;
  }
  TriMesh m = bend(make_capsule(r, L, 64));
  Topology topo = build_topology(m);
  TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws{m};
};

TEST(TubeAxis, SectionsAboveTheCutFollowABentVessel) {
  BentCapsule b;
  const double r = b.r, L = b.L;
  const TriMesh& m = b.m;
  const TipContext& ctx = b.ctx;
  Workspace& ws = b.ws;
  auto axis_point = [&](double s) { return b.axis_point(s); };
  auto tangent = [&](double s) { return b.tangent(s); };
  const double s_cut = L - 1.5 * r;  // the sections above stay on the tube
  const Vec3 end = axis_point(L) + r * tangent(L);
  const int32_t pole = nearest_vertex(m, end);
  CutPlaneResult c;
  c.point = axis_point(s_cut);
  c.normal = tangent(s_cut);
  ASSERT_TRUE(cut_with_plane(ctx, ws, pole, c.point, c.normal, axis_point(L), 4 * r, c.cut));
  ASSERT_TRUE(c.cut.clean);
  Vec3 below, at_cut;
  ASSERT_TRUE(tube_axis_at_cut(ctx, ws, pole, c, axis_point(L), 4 * r, {3.0, 0.0, 0.4}, &below));
  ASSERT_TRUE(tube_axis_at_cut(ctx, ws, pole, c, axis_point(L), 4 * r, {3.0, 1.0, 0.4}, &at_cut));
  EXPECT_NEAR(angle_deg(below, c.normal), 18.4, 1.5);
  EXPECT_NEAR(angle_deg(at_cut, c.normal), 12.7, 1.5);
  EXPECT_LT(angle_deg(at_cut, c.normal), angle_deg(below, c.normal) - 5.0);
}

// The same bent capsule grown from its pole: next to the rounded end the sections above the
// cut lie in the end, so the axis comes from below only (18.4° on the tangent for sections
// from 3 r below, as above), and the rim's normal, the sections' axis and the wall's axis
// spread apart. The plane moves down to 2.5 radii below the apex
// (OutletParams::apex_clearance_radii), where sections 1 r above it join those below.
TEST(TubeAxis, PlaneOnABentVesselMovesDownFromItsEnd) {
  BentCapsule b;
  const double r = b.r, L = b.L;
  const int32_t pole = nearest_vertex(b.m, b.axis_point(L) + r * b.tangent(L));
  OutletParams stay;
  stay.apex_clearance_radii = 0;
  double depth[2], lean[2];
  for (int k = 0; k < 2; ++k) {
    const OutletParams& p = k == 0 ? OutletParams{} : stay;
    const GrowResult g = grow_tip(b.ctx, b.ws, pole, p);
    ASSERT_TRUE(g.accepted) << g.reason;
    const CutPlaneResult c = orient_cut_plane(b.ctx, b.ws, pole, g, p);
    ASSERT_TRUE(c.ok) << c.reason;
    const double s = b.arc_of(c.point);
    depth[k] = (L + r - s) / r;  // below the apex, along the axis
    lean[k] = angle_deg(c.normal, b.tangent(s));
    EXPECT_LT((c.point - b.axis_point(s)).norm(), 0.02 * r) << k;  // on the axis
    EXPECT_NEAR(c.radius, r, 0.03 * r) << k;
    EXPECT_GE(c.min_angle_deg, 60.0) << k;
  }
  // Measured: 2.58 r below the apex leaning 13.0°, against 1.62 r and 16.8° unmoved.
  EXPECT_NEAR(depth[0], 2.5, 0.15);
  EXPECT_LT(depth[1], 2.0);
  EXPECT_LT(lean[0], 14.0);
  EXPECT_GT(lean[1], 15.0);
}

// The capsule is straight and smooth: its rim's normal and both axes agree (within
// apex_clearance_spread_deg), and the plane stays where the growth put it.
TEST_F(CapsuleFixture, PlaneWithAClearAxisStaysWhereItIs) {
  OutletParams moved;
  moved.apex_clearance_spread_deg = 0;  // every plane counts as unclear
  OutletParams stay;
  stay.apex_clearance_radii = 0;
  double z[3];
  int k = 0;
  for (const OutletParams& p : {OutletParams{}, stay, moved}) {
    const GrowResult g = grow_tip(ctx, ws, pole, p);
    ASSERT_TRUE(g.accepted) << g.reason;
    const CutPlaneResult c = orient_cut_plane(ctx, ws, pole, g, p);
    ASSERT_TRUE(c.ok) << c.reason;
    EXPECT_LT(angle_deg(c.normal, Vec3::UnitZ()), 1.0);
    z[k++] = c.point.z();
  }
  EXPECT_EQ(z[0], z[1]);
  EXPECT_GT(L + r - z[0], 0.5 * r);
  EXPECT_LT(L + r - z[0], 2.0 * r);
  EXPECT_NEAR(L + r - z[2], 2.5 * r, 0.05 * r);  // moved when the spread needed is 0
}

}  // namespace
}  // namespace arbor

namespace arbor {
namespace {

// A unit sphere with radial bumps of height 2 (Gaussian, 12° wide) at ±40° from the pole in
// the xz-plane, cut by z = 0.3: the region beyond holds both bumps, whose peaks stand 2.0
// above the plane and about 1.3 above the saddle between them at the pole (0.7); the cut's
// radius is about 0.95.
TriMesh bumped_sphere(int bumps) {
  TriMesh m = make_icosphere(1.0, 5);
  const double w = 12.0 * M_PI / 180.0;
  for (Vec3& p : m.points) {
    const Vec3 u = p.normalized();
    double r = 1.0;
    for (int k = 0; k < bumps; ++k) {
      const double a = (k == 0 ? 40.0 : -40.0) * M_PI / 180.0;
      const double t = std::acos(std::clamp(u.dot(Vec3(std::sin(a), 0, std::cos(a))), -1.0, 1.0));
      r += 2.0 * std::exp(-0.5 * (t / w) * (t / w));
    }
    p = r * u;
  }
  return m;
}

TEST(EndsBeyondCut, TwoBranchesPastAJunctionAreTwoEnds) {
  for (const int bumps : {0, 1, 2}) {
    SCOPED_TRACE(bumps);
    const TriMesh m = bumped_sphere(bumps);
    const Topology topo = build_topology(m);
    const TipContext ctx = make_tip_context(m, topo, 0);
    Workspace ws{m};
    const double a = 40.0 * M_PI / 180.0;
    const int32_t seed = nearest_vertex(m, 3.0 * Vec3(std::sin(a), 0, std::cos(a)));
    PlaneCut cut;
    ASSERT_TRUE(
        cut_with_plane(ctx, ws, seed, Vec3(0, 0, 0.3), Vec3::UnitZ(), Vec3::Zero(), 10.0, cut));
    ASSERT_TRUE(cut.clean);
    EXPECT_NEAR(cut.radius, 0.95, 0.02);
    EXPECT_EQ(ends_beyond_cut(ctx, ws, cut, Vec3::UnitZ(), 0.75 * cut.radius), bumps == 2 ? 2 : 1);
    // A second peak of 1.3 above its saddle does not count at 1.5.
    EXPECT_EQ(ends_beyond_cut(ctx, ws, cut, Vec3::UnitZ(), 1.5), 1);
    // A piece not joined to the rest through the region's vertices (here the south pole)
    // meets it at the plane, and is no end below the prominence.
    cut.beyond_vertices.push_back(nearest_vertex(m, Vec3(0, 0, -1)));
    EXPECT_EQ(ends_beyond_cut(ctx, ws, cut, Vec3::UnitZ(), 0.75 * cut.radius), bumps == 2 ? 2 : 1);
  }
}

}  // namespace
}  // namespace arbor
