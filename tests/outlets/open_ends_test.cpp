// Open-ended input: every hole of an open surface becomes a planar, capped, labelled
// outlet beside the rounded tips found elsewhere; a hole that cannot be a rim is refused.
#include "outlets/open_ends.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "aorta_openings.h"
#include "checks/self_intersection.h"
#include "core/boundary_loops.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/orientation.h"
#include "core/select.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "outlets/outlet_stage.h"
#include "rerun_check.h"
#ifdef ARBOR_CAPPING_PHANTOM_TESTS
#include "surface/mesh_io.h"
#endif

namespace arbor {
namespace {

// Removes the triangles whose centroid satisfies `drop`.
TriMesh without(const TriMesh& m, const std::function<bool(const Vec3&)>& drop) {
  std::vector<char> keep(m.triangles.size(), 1);
  for (int32_t t = 0; t < m.num_triangles(); ++t) {
    const Tri& f = m.triangles[t];
    keep[t] = !drop((m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0);
  }
  return select_triangles(m, keep);
}

// The result is closed, manifold, outward, crossing-free, labelled 1 and 2…N+1, and every
// cap one disc in a plane.
void expect_capped(const OutletStageResult& r, size_t outlets, const std::string& name) {
  const TriMesh& m = r.capped.mesh;
  ASSERT_EQ(r.capped.outlets.size(), outlets) << name;
  Topology t;
  ASSERT_NO_THROW(t = build_topology(m)) << name;
  EXPECT_TRUE(is_closed(t)) << name;
  EXPECT_TRUE(is_outward(m, t)) << name;
  EXPECT_FALSE(find_self_intersection(m).found) << name;
  std::vector<int32_t> count(outlets + 2, 0);
  for (int32_t l : m.face_labels) {
    ASSERT_GE(l, 1) << name;
    ASSERT_LE(l, static_cast<int32_t>(outlets) + 1) << name;
    ++count[l];
  }
  const double bbox = bounding_box(m).diagonal();
  for (const OutletInfo& o : r.capped.outlets) {
    EXPECT_GT(count[o.id], 0) << name << " id " << o.id;
    std::vector<char> keep(m.triangles.size(), 0);
    for (int32_t k = 0; k < m.num_triangles(); ++k) keep[k] = m.face_labels[k] == o.id;
    const TriMesh cap = select_triangles(m, keep);
    const Topology ct = build_topology(cap);
    EXPECT_EQ(euler_characteristic(cap, ct), 1) << name << " cap " << o.id;
    EXPECT_EQ(boundary_loops(cap, ct).size(), 1u) << name << " cap " << o.id;
    for (const Vec3& p : cap.points) EXPECT_LE(std::abs(o.normal.dot(p - o.center)), 1e-9 * bbox);
  }
  EXPECT_GE(r.capped.min_rim_angle_deg, 20.0) << name;
  EXPECT_GE(r.capped.min_triangle_angle_near_rims_deg, 10.0) << name;
}

TEST(OpenEnds, OpenTubeBecomesTwoOutletsWithoutAnyTip) {
  const double r = 1.0, L = 8.0;
  const TriMesh tube = make_open_cylinder(r, L, 48, 40);
  const OutletStageResult res = find_and_cap_outlets(tube, {}, "tube");
  ASSERT_EQ(res.open_ends.size(), 2u);
  for (const OpenEnd& e : res.open_ends) {
    EXPECT_NEAR(std::abs(e.normal.z()), 1.0, 1e-12);
    EXPECT_LT(e.deviation, 1e-12);
    EXPECT_NEAR(e.radius, r, 2e-3);
    // Out of the surface: the top end's normal is +z, the bottom's −z.
    EXPECT_GT(e.normal.z() * (e.center.z() - 0.5 * L), 0.0);
  }
  EXPECT_EQ(res.plan.cuts.size(), 2u);  // the flat fans are not cut a second time
  expect_capped(res, 2, "tube");
  test::expect_rerun_unchanged(res.capped, "tube");
  // The caps lie just inside the holes; a cross-section of the faceted tube (a 48-gon of
  // radius r) has at most the 48-gon's area, and within 1 % of the circle's.
  const double area = 0.5 * 48 * r * r * std::sin(2 * M_PI / 48);
  for (const OutletInfo& o : res.capped.outlets) {
    EXPECT_LE(o.area, area * (1 + 1e-9));
    EXPECT_NEAR(o.area, M_PI * r * r, 0.01 * M_PI * r * r);
    const double z = o.center.z();
    EXPECT_TRUE((z > 0 && z < 0.5) || (z > L - 0.5 && z < L)) << z;
  }
  EXPECT_TRUE(res.capped.rejected.empty());
}

TEST(OpenEnds, ClippedEndAndRoundedTipOnOneSurface) {
  // A capsule clipped by hand at its top (an oblique, jagged cut through the hemisphere's
  // foot): the hole is an outlet, and the rounded bottom end is still found and cut.
  const double r = 1.0, L = 10.0;
  const TriMesh caps = make_capsule(r, L, 64);
  const Vec3 n = Vec3(0.25, 0, 1).normalized();
  const TriMesh open =
      without(caps, [&](const Vec3& c) { return n.dot(c - Vec3(0, 0, L - 0.5)) > 0; });
  ASSERT_FALSE(is_closed(build_topology(open)));
  const OutletStageResult res = find_and_cap_outlets(open, {}, "clipped capsule");
  ASSERT_EQ(res.open_ends.size(), 1u);
  EXPECT_GT(res.open_ends[0].normal.dot(n), std::cos(5.0 * M_PI / 180));
  expect_capped(res, 2, "clipped capsule");
  int at_top = 0, at_bottom = 0;
  for (const OutletInfo& o : res.capped.outlets) {
    if (o.center.z() > L - 2) {
      ++at_top;
      EXPECT_GT(o.normal.dot(n), std::cos(5.0 * M_PI / 180));
    }
    if (o.center.z() < 1) {
      ++at_bottom;
      EXPECT_LT(o.normal.z(), -0.99);
    }
  }
  EXPECT_EQ(at_top, 1);
  EXPECT_EQ(at_bottom, 1);
  test::expect_rerun_unchanged(res.capped, "clipped capsule");
}

TEST(OpenEnds, HoleInTheSideOfAWallIsRefusedByPosition) {
  const double r = 1.0, L = 10.0;
  const TriMesh caps = make_capsule(r, L, 48);
  const Vec3 at(r, 0, 0.5 * L);
  const TriMesh holed = without(caps, [&](const Vec3& c) { return (c - at).norm() < 0.4 * r; });
  try {
    find_and_cap_outlets(holed, {}, "holed.stl");
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("holed.stl: hole at (", 0), 0u) << msg;
    EXPECT_NE(msg.find("a hole in the side of a wall"), std::string::npos) << msg;
    Vec3 x;
    char c;
    std::istringstream is(msg.substr(msg.find('(') + 1));
    is >> x.x() >> c >> x.y() >> c >> x.z();
    EXPECT_LT((x - at).norm(), 0.1 * r) << msg;
  }
}

TEST(OpenEnds, FarFromPlanarBorderIsRefused) {
  // A tube end cut along a saddle: the border rises and falls by ±0.6 radii.
  const double r = 1.0, L = 8.0;
  const TriMesh tube = make_open_cylinder(r, L, 48, 40);
  const TriMesh wavy = without(tube, [&](const Vec3& c) {
    const double phi = std::atan2(c.y(), c.x());
    return c.z() > L - 1.5 + 0.6 * std::cos(2 * phi);
  });
  try {
    find_and_cap_outlets(wavy, {}, "wavy");
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("wavy: hole at ("), std::string::npos) << msg;
    EXPECT_NE(msg.find("off its plane"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "only the wavy end is refused: " << msg;
  }
}

TEST(OpenEnds, LabelZeroInTheInputIsRefused) {
  TriMesh tube = make_open_cylinder(1.0, 4.0, 16, 8);
  tube.face_labels.assign(tube.triangles.size(), 1);
  tube.face_labels[3] = kHoleFanLabel;
  EXPECT_THROW(close_open_ends(tube, build_topology(tube), "x"), InvalidInput);
}

#ifdef ARBOR_CAPPING_PHANTOM_TESTS
using test::Opening;
using test::read_openings;

// The shared VMTK aorta with its three ends clipped open: exactly three outlets, each
// within one radius of an opening with its normal within 10°; closed, labelled 1…4.
TEST(OpenEnds, SharedOpenEndedAortaGivesItsThreeOutlets) {
  const std::string dir = std::string(ARBOR_DATA_DIR) + "/vmtk-aorta";
  if (!std::filesystem::exists(dir + "/aorta-surface-open-ends.stl"))
    GTEST_SKIP() << "no real data at " << dir << " (../shared/data is absent)";
  const TriMesh m = read_surface(dir + "/aorta-surface-open-ends.stl");
  const std::vector<Opening> truth =
      read_openings(dir + "/groundtruth_openings_from_open-ends.csv");
  ASSERT_EQ(truth.size(), 3u);
  const OutletStageResult res = find_and_cap_outlets(m, {}, "aorta-surface-open-ends.stl");
  EXPECT_EQ(res.open_ends.size(), 3u);
  expect_capped(res, 3, "open-ended aorta");
  std::vector<char> used(3, 0);
  for (const OutletInfo& o : res.capped.outlets) {
    int best = -1;
    double bd = 1e300;
    for (int k = 0; k < 3; ++k)
      if ((o.center - truth[k].center).norm() < bd)
        bd = (o.center - truth[k].center).norm(), best = k;
    const double ang =
        std::acos(std::clamp(o.normal.dot(truth[best].normal), -1.0, 1.0)) * 180 / M_PI;
    std::printf(
        "[open-ended aorta] outlet %d (%s): %.3f mm = %.3f radii from opening %d, normal %.2f deg "
        "off\n",
        o.id, o.role.c_str(), bd, bd / truth[best].radius, best, ang);
    EXPECT_LT(bd, truth[best].radius);
    EXPECT_LT(ang, 10.0);
    EXPECT_FALSE(used[best]);
    used[best] = 1;
  }
  EXPECT_EQ(res.capped.outlets[0].role, "inlet");  // the largest: the aorta
  test::expect_rerun_unchanged(res.capped, "open-ended aorta");
}
#endif

}  // namespace
}  // namespace arbor
