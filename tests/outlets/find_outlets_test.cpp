#include "outlets/find_outlets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/errors.h"
#include "core/shapes.h"
#include "core/topology.h"

namespace arbor {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

OutletResult run(const TriMesh& m, const OutletParams& p = {}) {
  return find_outlets(m, build_topology(m), p);
}

// Checks a tip of a z-aligned capsule tube x²+y² = r², 0 ≤ z ≤ L whose end is at z_end
// (0 or L): plane normal along the axis pointing out, point on the axis, between the
// tube's middle and the start of the end cap.
void expect_axial_tip(const Tip& t, double r, double L, bool top) {
  const Vec3 axis = top ? Vec3(0, 0, 1) : Vec3(0, 0, -1);
  EXPECT_LT(angle_deg(t.normal, axis), 5.0);
  EXPECT_LT(std::hypot(t.center.x(), t.center.y()), 0.2 * r);
  if (top) {
    EXPECT_GT(t.center.z(), 0.5 * L);
    EXPECT_LE(t.center.z(), L);
  } else {
    EXPECT_LT(t.center.z(), 0.5 * L);
    EXPECT_GE(t.center.z(), 0.0);
  }
  EXPECT_NEAR(t.radius, r, 0.1 * r);
  EXPECT_GE(t.min_angle_deg, 50.0);
  EXPECT_TRUE(std::is_sorted(t.triangles.begin(), t.triangles.end()));
}

TEST(FindOutlets, CapsuleHasTwoAxialTips) {
  const double r = 1.0, L = 8.0;
  const TriMesh m = make_capsule(r, L, 48);
  const OutletResult res = run(m);
  ASSERT_EQ(res.tips.size(), 2u);
  const Tip& top = res.tips[0].center.z() > res.tips[1].center.z() ? res.tips[0] : res.tips[1];
  const Tip& bottom = &top == &res.tips[0] ? res.tips[1] : res.tips[0];
  expect_axial_tip(top, r, L, true);
  expect_axial_tip(bottom, r, L, false);
  // the tip regions cover the caps: every vertex beyond the hemisphere start is in one
  std::vector<char> in_tip(m.triangles.size(), 0);
  for (const Tip& t : res.tips)
    for (int32_t f : t.triangles) in_tip[f] = 1;
  for (int32_t f = 0; f < m.num_triangles(); ++f) {
    double zmin = 1e300, zmax = -1e300;
    for (int32_t v : m.triangles[f]) zmin = std::min(zmin, m.points[v].z()), zmax = std::max(zmax, m.points[v].z());
    if (zmin >= L || zmax <= 0) EXPECT_TRUE(in_tip[f]) << f;
    if (zmin > 0.25 * L && zmax < 0.75 * L) EXPECT_FALSE(in_tip[f]) << f;
  }
}

TEST(FindOutlets, FlatEndCapsuleHasTwoTips) {
  const double r = 1.0, L = 8.0;
  const TriMesh m = make_capsule_flat_end(r, L, 48);
  const OutletResult res = run(m);
  ASSERT_EQ(res.tips.size(), 2u);
  const Tip& top = res.tips[0].center.z() > res.tips[1].center.z() ? res.tips[0] : res.tips[1];
  const Tip& bottom = &top == &res.tips[0] ? res.tips[1] : res.tips[0];
  expect_axial_tip(top, r, L, true);
  expect_axial_tip(bottom, r, L, false);
  // the flat end's plane lies just inside the flat face
  EXPECT_GT(bottom.center.z(), 0.0);
  EXPECT_LT(bottom.center.z(), 0.5 * r);
}

}  // namespace
}  // namespace arbor
