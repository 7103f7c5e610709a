// Tests of truncate_surface on capsules whose cut rims are known in closed form.
#include "outlets/truncate.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <string>

#include "capsule_cuts.h"
#include "core/boundary_loops.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/mesh_check.h"
#include "core/shapes.h"
#include "core/topology.h"

namespace arbor {
namespace {

using test::capsule_with_inner_ball;
using test::Case;
using test::kL;
using test::kR;
using test::plane_at;
using test::ring_z;

// Signed area of a rim polygon about the plane normal (positive = counter-clockwise).
double rim_area(const TriMesh& m, const std::vector<int32_t>& rim, const Vec3& n) {
  Vec3 s = Vec3::Zero();
  for (size_t i = 0; i < rim.size(); ++i)
    s += m.points[rim[i]].cross(m.points[rim[(i + 1) % rim.size()]]);
  return 0.5 * s.dot(n);
}

double max_plane_distance(const TriMesh& m, const std::vector<int32_t>& rim, const CutPlane& c) {
  double d = 0.0;
  for (int32_t v : rim) d = std::max(d, std::abs(c.normal.normalized().dot(m.points[v] - c.point)));
  return d;
}

// Smallest angle of the triangles with a vertex on one of the rims.
double min_angle_near_rims(const TriMesh& m, const std::vector<std::vector<int32_t>>& rims) {
  std::vector<char> on(m.points.size(), 0);
  for (const auto& r : rims)
    for (int32_t v : r) on[v] = 1;
  double a = 180.0;
  for (int32_t t = 0; t < m.num_triangles(); ++t) {
    const Tri& f = m.triangles[t];
    if (on[f[0]] || on[f[1]] || on[f[2]]) a = std::min(a, min_triangle_angle_deg(m, t));
  }
  return a;
}

class TruncateCapsule : public ::testing::TestWithParam<Case> {};

TEST_P(TruncateCapsule, TwoPlanarRimsOnAnOpenTube) {
  const Case c = GetParam();
  const TriMesh caps = make_capsule(kR, kL, 64);
  const Topology topo = build_topology(caps);
  const std::vector<CutPlane> cuts = {plane_at(c.z_low, 0.0, false),
                                      plane_at(c.z_high, c.tilt, true)};
  const CutResult r = truncate_surface(caps, topo, cuts);
  ASSERT_TRUE(r.rejected.empty()) << r.rejected[0];
  ASSERT_EQ(r.rims.size(), 2u);
  EXPECT_EQ(r.accepted, (std::vector<int32_t>{0, 1}));
  const MeshReport rep = check_mesh(r.mesh, "truncated");
  EXPECT_EQ(rep.components, 1);
  EXPECT_EQ(rep.euler, 0);  // an open tube
  const Topology t2 = build_topology(r.mesh);
  EXPECT_EQ(boundary_loops(r.mesh, t2).size(), 2u);
  const double bbox = bounding_box(caps).diagonal();
  for (int k = 0; k < 2; ++k) {
    const CutPlane& cp = cuts[r.accepted[k]];
    EXPECT_LE(max_plane_distance(r.mesh, r.rims[k], cp), 1e-12 * bbox);
    // Rim = polygon inscribed in the (elliptic) cross-section, counter-clockwise about n.
    const double tilt = k == 0 ? 0.0 : c.tilt;
    const double exact = M_PI * kR * kR / std::cos(tilt * M_PI / 180.0);
    const double area = rim_area(r.mesh, r.rims[k], cp.normal);
    EXPECT_GT(area, 0.0);
    EXPECT_NEAR(area, exact, 0.02 * exact);
  }
  // Everything beyond the planes is gone.
  for (const Vec3& p : r.mesh.points) {
    EXPECT_LE(cuts[0].normal.dot(p - cuts[0].point), 1e-12 * bbox);
    EXPECT_LE(cuts[1].normal.dot(p - cuts[1].point), 1e-12 * bbox);
  }
  const double a = min_angle_near_rims(r.mesh, r.rims);
  EXPECT_GE(a, 10.0);
  RecordProperty("min_angle_near_rims", std::to_string(a));
  // Labels: none in the input → wall 1 everywhere.
  ASSERT_EQ(r.mesh.face_labels.size(), r.mesh.triangles.size());
  for (int32_t l : r.mesh.face_labels) EXPECT_EQ(l, 1);
  // `changed` marks exactly the triangles that are not input triangles as they were.
  ASSERT_EQ(r.changed.size(), r.mesh.triangles.size());
  std::set<std::array<double, 9>> input;
  auto corners = [](const TriMesh& m, int32_t t) {
    std::array<double, 9> x;
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) x[3 * k + d] = m.points[m.triangles[t][k]][d];
    return x;
  };
  for (int32_t t = 0; t < caps.num_triangles(); ++t) input.insert(corners(caps, t));
  int changed = 0;
  for (int32_t t = 0; t < r.mesh.num_triangles(); ++t) {
    const bool as_input = input.count(corners(r.mesh, t)) > 0;
    EXPECT_EQ(r.changed[t] != 0, !as_input) << "triangle " << t;
    changed += r.changed[t] != 0;
  }
  // Cuts along the rings keep every triangle as it was.
  if (std::string(c.name) == "on_rings")
    EXPECT_EQ(changed, 0);
  else
    EXPECT_GT(changed, 0);
  RecordProperty("changed_triangles", std::to_string(changed));
}

// Cuts through the rings (ring_z) are the degenerate case: every rim vertex is an
// existing vertex exactly on the plane.

INSTANTIATE_TEST_SUITE_P(Planes, TruncateCapsule,
                         ::testing::Values(Case{"orthogonal", 2.0, 8.0, 0.0},
                                           Case{"oblique20", 2.0, 8.0, 20.0},
                                           Case{"oblique40", 2.3, 7.7, 40.0},
                                           Case{"on_rings", ring_z(2.0), ring_z(8.0), 0.0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Truncate, RingCutKeepsTheRingVertices) {
  const TriMesh caps = make_capsule(kR, kL, 64);
  const double z = ring_z(8.0);
  const CutResult r = truncate_surface(caps, build_topology(caps), {plane_at(z, 0.0, true)});
  ASSERT_EQ(r.rims.size(), 1u);
  EXPECT_EQ(r.rims[0].size(), 64u);  // exactly the 64 ring vertices, no new points
  for (int32_t v : r.rims[0]) EXPECT_EQ(r.mesh.points[v].z(), z);
}

TEST(Truncate, PlaneMissingTheSurfaceIsRejected) {
  const TriMesh caps = make_capsule(kR, kL, 32);
  const std::vector<CutPlane> cuts = {plane_at(8.0, 0.0, true),
                                      CutPlane{Vec3(50, 0, 8), Vec3(0, 0, 1), kR}};
  const CutResult r = truncate_surface(caps, build_topology(caps), cuts);
  ASSERT_EQ(r.accepted, (std::vector<int32_t>{0}));
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].find("cut 1 at (50, 0, 8): "), std::string::npos) << r.rejected[0];
  EXPECT_NE(r.rejected[0].find("does not meet the surface"), std::string::npos) << r.rejected[0];
}

TEST(Truncate, PointOutsideTheTubeIsRejected) {
  // The plane meets the tube, but the loop does not encircle the point.
  const TriMesh caps = make_capsule(kR, kL, 32);
  const CutResult r =
      truncate_surface(caps, build_topology(caps), {CutPlane{Vec3(2.5, 0, 8), Vec3(0, 0, 1), kR}});
  EXPECT_TRUE(r.rims.empty());
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].find("encircles"), std::string::npos) << r.rejected[0];
}

TEST(Truncate, WrongWayNormalIsRejected) {
  const TriMesh caps = make_capsule(kR, kL, 32);
  const CutResult r = truncate_surface(caps, build_topology(caps), {plane_at(8.0, 0.0, false)});
  EXPECT_TRUE(r.rims.empty());
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].find("larger than the part kept"), std::string::npos) << r.rejected[0];
  EXPECT_EQ(r.mesh.num_triangles(), caps.num_triangles());  // nothing removed
}

TEST(Truncate, CutRemovingAnotherCutIsRejected) {
  const TriMesh caps = make_capsule(kR, kL, 32);
  const std::vector<CutPlane> cuts = {plane_at(7.0, 0.0, true), plane_at(9.0, 0.0, true)};
  const CutResult r = truncate_surface(caps, build_topology(caps), cuts);
  ASSERT_EQ(r.accepted, (std::vector<int32_t>{1}));
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].find("cut 0 at"), std::string::npos);
  EXPECT_NE(r.rejected[0].find("contains cut 1"), std::string::npos) << r.rejected[0];
}

TEST(Truncate, LoopAroundThePointIsChosen) {
  // Two parallel capsules in one mesh; one plane crosses both, the point picks one.
  TriMesh a = make_capsule(kR, kL, 32), b = make_capsule(kR, kL, 32);
  const int32_t off = a.num_vertices();
  for (Vec3 p : b.points) a.points.push_back(p + Vec3(4, 0, 0));
  for (Tri f : b.triangles) a.triangles.push_back({f[0] + off, f[1] + off, f[2] + off});
  const CutResult r =
      truncate_surface(a, build_topology(a), {CutPlane{Vec3(4, 0, 8), Vec3(0, 0, 1), kR}});
  ASSERT_EQ(r.rims.size(), 1u);
  double zmax_left = -1e300, zmax_right = -1e300;
  for (const Vec3& p : r.mesh.points)
    (p.x() < 2 ? zmax_left : zmax_right) = std::max(p.x() < 2 ? zmax_left : zmax_right, p.z());
  EXPECT_NEAR(zmax_left, kL + kR, 1e-9);  // the left capsule is intact
  EXPECT_NEAR(zmax_right, 8.0, 1e-9);     // the right one is cut at z = 8
  for (int32_t v : r.rims[0]) EXPECT_NEAR(r.mesh.points[v].x(), 4.0, 1.0 + 1e-9);
}

TEST(Truncate, LoopOfTheGivenRadiusIsChosen) {
  // A small sphere inside the tube is cut by the same plane: its loop encircles the point
  // too, but the tube's loop matches the radius.
  const TriMesh m = capsule_with_inner_ball(32);
  const CutResult r = truncate_surface(m, build_topology(m), {plane_at(8.0, 0.0, true)});
  ASSERT_EQ(r.rims.size(), 1u);
  for (int32_t v : r.rims[0])
    EXPECT_NEAR(std::hypot(r.mesh.points[v].x(), r.mesh.points[v].y()), kR, 0.01);
  CutPlane small = plane_at(8.0, 0.0, true);
  small.radius = 0.3;
  const CutResult s = truncate_surface(m, build_topology(m), {small});
  ASSERT_EQ(s.rims.size(), 1u);
  for (int32_t v : s.rims[0])
    EXPECT_LT(std::hypot(s.mesh.points[v].x(), s.mesh.points[v].y()), 0.31);
}

TEST(Truncate, InputLabelsAreCarried) {
  // The lower hemisphere (z < 0) carries cap label 7, the rest is wall (1); the cut near
  // the upper end keeps both, triangle for triangle below it.
  TriMesh caps = make_capsule(kR, kL, 32);
  caps.face_labels.assign(caps.triangles.size(), 1);
  int32_t n7 = 0;
  for (int32_t t = 0; t < caps.num_triangles(); ++t) {
    const Tri& f = caps.triangles[t];
    if ((caps.points[f[0]] + caps.points[f[1]] + caps.points[f[2]]).z() < 0)
      caps.face_labels[t] = 7, ++n7;
  }
  ASSERT_GT(n7, 0);
  const CutResult r = truncate_surface(caps, build_topology(caps), {plane_at(8.3, 10.0, true)});
  ASSERT_EQ(r.rims.size(), 1u);
  ASSERT_EQ(r.mesh.face_labels.size(), r.mesh.triangles.size());
  int32_t m7 = 0;
  for (int32_t t = 0; t < r.mesh.num_triangles(); ++t) {
    const int32_t l = r.mesh.face_labels[t];
    ASSERT_TRUE(l == 1 || l == 7) << l;
    const Tri& f = r.mesh.triangles[t];
    const double z = (r.mesh.points[f[0]] + r.mesh.points[f[1]] + r.mesh.points[f[2]]).z() / 3.0;
    EXPECT_EQ(l == 7, z < 0) << "triangle " << t << " at z " << z;
    m7 += l == 7;
  }
  EXPECT_EQ(m7, n7);
}

TEST(Truncate, CapsOfTheInputAreNeverCut) {
  // Labels >= 2 are caps of an earlier run: a plane through one, or one that would remove
  // it, is rejected with the label named.
  TriMesh caps = make_capsule(kR, kL, 32);
  caps.face_labels.assign(caps.triangles.size(), 1);
  for (int32_t t = 0; t < caps.num_triangles(); ++t) {
    const Tri& f = caps.triangles[t];
    if ((caps.points[f[0]] + caps.points[f[1]] + caps.points[f[2]]).z() > 3 * (kL + 0.5 * kR))
      caps.face_labels[t] = 4;
  }
  const Topology topo = build_topology(caps);
  const CutResult r = truncate_surface(caps, topo, {plane_at(8.0, 0.0, true)});
  EXPECT_EQ(r.rims.size(), 0u);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected_index, (std::vector<int32_t>{0}));
  EXPECT_NE(
      r.rejected_reason[0].find("the part beyond the plane holds the cap labelled 4 of the input"),
      std::string::npos)
      << r.rejected_reason[0];
  const CutResult q = truncate_surface(caps, topo, {plane_at(kL + 0.7 * kR, 0.0, true)});
  EXPECT_EQ(q.rims.size(), 0u);
  ASSERT_EQ(q.rejected.size(), 1u);
  EXPECT_NE(q.rejected_reason[0].find("the plane cuts the cap labelled 4 of the input"),
            std::string::npos)
      << q.rejected_reason[0];
  // Without the labels both cuts are made.
  caps.face_labels.clear();
  EXPECT_EQ(truncate_surface(caps, topo, {plane_at(8.0, 0.0, true)}).rims.size(), 1u);
}

TEST(Truncate, BadInput) {
  const TriMesh caps = make_capsule(kR, kL, 16);
  const Topology topo = build_topology(caps);
  EXPECT_THROW(truncate_surface(caps, topo, {CutPlane{Vec3(0, 0, 8), Vec3::Zero(), kR}}),
               InvalidInput);
  EXPECT_THROW(truncate_surface(caps, topo, {CutPlane{Vec3(0, 0, 8), Vec3(0, 0, 1), 0.0}}),
               InvalidInput);
  EXPECT_THROW(truncate_surface(caps, topo, {CutPlane{Vec3(0, 0, NAN), Vec3(0, 0, 1), kR}}),
               InvalidInput);
  const TriMesh tube = make_open_cylinder(kR, kL, 16, 10);
  EXPECT_THROW(truncate_surface(tube, build_topology(tube), {plane_at(8.0, 0.0, true)}),
               InvalidInput);
  const TriMesh other = make_capsule(kR, kL, 8);
  EXPECT_THROW(truncate_surface(caps, build_topology(other), {plane_at(8.0, 0.0, true)}),
               InvalidInput);
}

TEST(Truncate, BadBandParams) {
  const TriMesh caps = make_capsule(kR, kL, 16);
  const Topology topo = build_topology(caps);
  const std::vector<CutPlane> cuts = {plane_at(8.0, 0.0, true)};
  auto with = [](auto set) {
    TruncateParams p;
    set(p);
    return p;
  };
  EXPECT_THROW(truncate_surface(caps, topo, cuts, with([](auto& p) { p.band_rings = -1; })),
               InvalidInput);
  EXPECT_THROW(truncate_surface(caps, topo, cuts, with([](auto& p) { p.band.passes = -2; })),
               InvalidInput);
  EXPECT_THROW(truncate_surface(caps, topo, cuts, with([](auto& p) { p.band.short_edge = -0.1; })),
               InvalidInput);
  // A split half would be collapsed again.
  EXPECT_THROW(truncate_surface(caps, topo, cuts, with([](auto& p) {
                                  p.band.rim_edge = 0.5;
                                  p.band.long_rim_edge = 0.9;
                                })),
               InvalidInput);
  EXPECT_THROW(
      truncate_surface(caps, topo, cuts, with([](auto& p) { p.band.flip_normal_deg = 0; })),
      InvalidInput);
  EXPECT_THROW(
      truncate_surface(caps, topo, cuts, with([](auto& p) { p.band.good_angle_deg = 95; })),
      InvalidInput);
  // No band improvement at all is valid: the rim is the cut's.
  const CutResult r = truncate_surface(caps, topo, cuts, with([](auto& p) { p.band.passes = 0; }));
  EXPECT_EQ(r.rims.size(), 1u);
}

TEST(Truncate, NonUnitNormalIsNormalised) {
  const TriMesh caps = make_capsule(kR, kL, 32);
  const CutResult r =
      truncate_surface(caps, build_topology(caps), {CutPlane{Vec3(0, 0, 8), Vec3(0, 0, 5), kR}});
  ASSERT_EQ(r.rims.size(), 1u);
  for (int32_t v : r.rims[0]) EXPECT_NEAR(r.mesh.points[v].z(), 8.0, 1e-12);
}

}  // namespace
}  // namespace arbor
