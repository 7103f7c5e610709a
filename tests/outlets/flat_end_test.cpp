// Flat ends (outlets/flat_end.h) of a decimated vessel: a hexagonal prism whose sides are
// triangles half the length of the tube and whose ends are hexagons of four triangles.
// Its end faces are far smaller than 3 median edges in radius and their corners far too
// curved for the flat-vertex test, so only the small flat ends find them
// (OutletParams::small_flat_rim_deg); its side faces are flat and sharp-rimmed too, but six
// times as long as wide.
#include "outlets/flat_end.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/topology.h"
#include "outlets/find_outlets.h"

namespace arbor {
namespace {

// Radius r (to the corners), from z = 0 to z = L, with one ring of vertices halfway; the
// top face cut aslant, turned `slant_deg` about the y axis.
TriMesh make_hexagonal_prism(double r, double L, double slant_deg = 0) {
  const int n = 6;
  TriMesh m;
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * M_PI * i / n;
      const double x = r * std::cos(a), tilt = k == 2 ? std::tan(slant_deg * M_PI / 180) : 0;
      m.points.emplace_back(x, r * std::sin(a), 0.5 * L * k + tilt * x);
    }
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < n; ++i) {
      const int32_t a = k * n + i, b = k * n + (i + 1) % n, c = a + n, d = b + n;
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({b, d, c});
    }
  // Each end: the hexagon as a fan of four triangles from its first corner, facing out.
  const int32_t top = 2 * n;
  for (int i = 1; i + 1 < n; ++i) {
    m.triangles.push_back({0, i + 1, i});
    m.triangles.push_back({top, top + i, top + i + 1});
  }
  return m;
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST(FlatEnds, DecimatedPrismEndsAreSmallFlatEnds) {
  const double r = 1.0, L = 6.0;
  const TriMesh m = make_hexagonal_prism(r, L);
  const Topology topo = build_topology(m);
  ASSERT_TRUE(is_closed(topo));
  const TipContext ctx = make_tip_context(m, topo, 0);
  // The end face's equivalent radius, under 3 median edges: a small face.
  const double r_eq = std::sqrt(1.5 * std::sqrt(3.0) * r * r / M_PI);
  ASSERT_LT(r_eq, 3 * ctx.edge);
  Workspace ws(m);
  const std::vector<FlatEnd> ends = find_flat_ends(ctx, ws, OutletParams{});
  ASSERT_EQ(ends.size(), 2u);  // not the six sides: elongated
  const double apothem = r * std::cos(M_PI / 6);
  for (const FlatEnd& e : ends) {
    ASSERT_TRUE(e.plane.ok);
    const bool top = e.plane.point.z() > 0.5 * L;
    EXPECT_LT(angle_deg(e.plane.normal, Vec3(0, 0, top ? 1 : -1)), 1.0);
    EXPECT_LT(std::hypot(e.plane.point.x(), e.plane.point.y()), 1e-6);
    // A tenth of the face's equivalent radius inside the face.
    EXPECT_NEAR(top ? L - e.plane.point.z() : e.plane.point.z(), 0.1 * r_eq, 0.01 * r_eq);
    EXPECT_GT(e.plane.radius, apothem);
    EXPECT_LT(e.plane.radius, r);
  }
  EXPECT_NE(ends[0].plane.point.z() > 0.5 * L, ends[1].plane.point.z() > 0.5 * L);
  // Without the small faces, no flat end at all.
  OutletParams large_only;
  large_only.small_flat_rim_deg = 0;
  EXPECT_TRUE(find_flat_ends(ctx, ws, large_only).empty());
  // A rim that turns less than small_flat_rim_deg is no rim: the sides meet at 60°.
  OutletParams sharper;
  sharper.small_flat_rim_deg = 89;
  EXPECT_EQ(find_flat_ends(ctx, ws, sharper).size(), 2u);  // the ends' rims turn 90°
  sharper.small_flat_rim_deg = 91;
  EXPECT_TRUE(find_flat_ends(ctx, ws, sharper).empty());
  // The finder takes them as its two tips.
  const OutletResult res = find_outlets(m, topo, OutletParams{});
  ASSERT_EQ(res.tips.size(), 2u);
  for (const Tip& t : res.tips)
    EXPECT_LT(angle_deg(t.normal, Vec3(0, 0, t.center.z() > 0.5 * L ? 1 : -1)), 1.0);
}

// A decimated end cut aslant: the face turns 35° from the tube's axis, and the wall across
// its rim gives the axis (a cut parallel to the face would lean 35° on the tube).
TEST(FlatEnds, SlantedEndIsCutAlongTheTube) {
  const double r = 1.0, L = 6.0, slant = 35.0;
  const TriMesh m = make_hexagonal_prism(r, L, slant);
  const Topology topo = build_topology(m);
  ASSERT_TRUE(is_closed(topo));
  const TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws(m);
  const std::vector<FlatEnd> ends = find_flat_ends(ctx, ws, OutletParams{});
  ASSERT_EQ(ends.size(), 2u);
  const FlatEnd& top = ends[0].plane.point.z() > 0.5 * L ? ends[0] : ends[1];
  EXPECT_LT(angle_deg(top.plane.normal, Vec3(0, 0, 1)), 1.0);
  EXPECT_LT(std::hypot(top.plane.point.x(), top.plane.point.y()), 1e-6);
  // Below the face's lowest corner (x = −r), within a radius of it.
  const double lowest = L - std::tan(slant * M_PI / 180) * r;
  EXPECT_LT(top.plane.point.z(), lowest);
  EXPECT_GT(top.plane.point.z(), lowest - r);
}

}  // namespace
}  // namespace arbor
