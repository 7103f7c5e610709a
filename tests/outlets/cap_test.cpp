// Tests of cap_rims, truncate_and_cap and the self-intersection checks on capsules whose
// truncated volume, cap areas and angles are known in closed form.
#include "outlets/cap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <ctime>
#include <sstream>

#include "capsule_cuts.h"
#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "core/orientation.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "outlets/truncate_and_cap.h"
#include "rerun_check.h"

namespace arbor {
namespace {

using test::capsule_with_inner_ball;
using test::Case;
using test::kL;
using test::kR;
using test::plane_at;
using test::ring_z;

class CapCapsule : public ::testing::TestWithParam<Case> {};

TEST_P(CapCapsule, ClosedOutwardWithTwoPlanarCaps) {
  const Case c = GetParam();
  const TriMesh caps = make_capsule(kR, kL, 64);
  const Topology topo = build_topology(caps);
  const std::vector<CutPlane> cuts = {plane_at(c.z_low, 0.0, false),
                                      plane_at(c.z_high, c.tilt, true)};
  const CutResult cut = truncate_surface(caps, topo, cuts);
  ASSERT_EQ(cut.rims.size(), 2u);
  const TriMesh capped = cap_rims(cut.mesh, cut.rims, cuts, {5, 6});
  const MeshReport rep = check_mesh(capped, "capped");
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.outward);
  EXPECT_EQ(rep.components, 1);
  EXPECT_EQ(rep.euler, 2);
  const double bbox = bounding_box(capped).diagonal();
  double area[2] = {0, 0}, min_cap_angle = 180.0, edge_sum = 0.0;
  int64_t edges = 0;
  std::vector<char> on_plane(capped.points.size(), 0);
  for (int32_t t = 0; t < capped.num_triangles(); ++t) {
    const int32_t lab = capped.face_labels[t];
    if (lab == 1) continue;
    ASSERT_TRUE(lab == 5 || lab == 6);
    const int k = lab - 5;
    const CutPlane& cp = cuts[k];
    area[k] += triangle_area(capped, t);
    min_cap_angle = std::min(min_cap_angle, min_triangle_angle_deg(capped, t));
    const Vec3 n = triangle_normal2(capped, t).normalized();
    EXPECT_GT(n.dot(cp.normal), 1.0 - 1e-9);  // faces out of the kept domain
    for (int i = 0; i < 3; ++i) {
      const Vec3& p = capped.points[capped.triangles[t][i]];
      EXPECT_LE(std::abs(cp.normal.dot(p - cp.point)), 1e-9 * bbox);
      edge_sum += (p - capped.points[capped.triangles[t][(i + 1) % 3]]).norm();
      ++edges;
    }
  }
  for (int k = 0; k < 2; ++k) {
    const double tilt = k == 0 ? 0.0 : c.tilt;
    const double exact = M_PI * kR * kR / std::cos(tilt * M_PI / 180.0);
    EXPECT_NEAR(area[k], exact, 0.02 * exact) << "cap " << k;
  }
  EXPECT_GE(min_cap_angle, 20.0);
  // Volume of the cylinder between the two planes (a tilted plane through the axis point
  // leaves the volume of the orthogonal cut).
  const double exact_volume = M_PI * kR * kR * (c.z_high - c.z_low);
  EXPECT_NEAR(rep.volume, exact_volume, 0.01 * exact_volume);
  // Interior edge length matched to the rim's (2π r / 64 for the orthogonal cut).
  const double mean = edge_sum / edges, rim_edge = 2 * M_PI * kR / 64;
  EXPECT_GT(mean, 0.6 * rim_edge);
  EXPECT_LT(mean, 1.6 * rim_edge);
  EXPECT_NO_THROW(require_no_self_intersection(capped, "capped"));
}

INSTANTIATE_TEST_SUITE_P(Planes, CapCapsule,
                         ::testing::Values(Case{"orthogonal", 2.0, 8.0, 0.0},
                                           Case{"oblique20", 2.0, 8.0, 20.0},
                                           Case{"on_rings", ring_z(2.0), ring_z(8.0), 0.0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(TruncateAndCap, ReportsOutletsAndQuality) {
  const TriMesh caps = make_capsule(kR, kL, 64);
  const std::vector<CutPlane> cuts = {plane_at(2.0, 0.0, false), plane_at(8.0, 20.0, true)};
  const CappedSurface s = truncate_and_cap(caps, build_topology(caps), cuts);
  ASSERT_EQ(s.outlets.size(), 2u);
  EXPECT_TRUE(s.rejected.empty());
  // The oblique cap is larger (π r² / cos 20°): id 2 and, by default, the inlet.
  EXPECT_EQ(s.outlets[0].id, 2);
  EXPECT_EQ(s.outlets[0].role, "inlet");
  EXPECT_NEAR(s.outlets[0].center.z(), 8.0, 1e-3);
  EXPECT_NEAR(s.outlets[0].area, M_PI / std::cos(20 * M_PI / 180), 0.02 * M_PI);
  test::expect_rerun_unchanged(s, "capsule");
  EXPECT_EQ(s.outlets[1].id, 3);
  EXPECT_EQ(s.outlets[1].role, "outlet");
  EXPECT_NEAR(s.outlets[1].normal.z(), -1.0, 1e-9);
  EXPECT_GE(s.min_rim_angle_deg, 20.0);
  EXPECT_GE(s.min_triangle_angle_near_rims_deg, 10.0);
  EXPECT_GE(s.seconds_truncation, 0.0);
  for (int32_t l : s.mesh.face_labels) EXPECT_TRUE(l == 1 || l == 2 || l == 3);
  log_info("truncate_and_cap capsule: min cap angle " + std::to_string(s.min_rim_angle_deg) +
           ", min wall angle near rims " + std::to_string(s.min_triangle_angle_near_rims_deg));
}

TEST(TruncateAndCap, InletNearestAGivenPoint) {
  const TriMesh caps = make_capsule(kR, kL, 64);
  const std::vector<CutPlane> cuts = {plane_at(2.0, 0.0, false), plane_at(8.0, 20.0, true)};
  const CappedSurface s = truncate_and_cap(caps, build_topology(caps), cuts, Vec3(0, 0, -5));
  ASSERT_EQ(s.outlets.size(), 2u);
  EXPECT_EQ(s.outlets[0].role, "outlet");
  EXPECT_EQ(s.outlets[1].role, "inlet");
  EXPECT_NEAR(s.outlets[1].center.z(), 2.0, 1e-9);
}

TEST(TruncateAndCap, RejectedCutIsReported) {
  const TriMesh caps = make_capsule(kR, kL, 32);
  const std::vector<CutPlane> cuts = {plane_at(8.0, 0.0, true),
                                      CutPlane{Vec3(40, 0, 0), Vec3(1, 0, 0), kR}};
  const CappedSurface s = truncate_and_cap(caps, build_topology(caps), cuts);
  EXPECT_EQ(s.outlets.size(), 1u);
  ASSERT_EQ(s.rejected.size(), 1u);
  EXPECT_EQ(s.rejected[0].cut, 1);
  EXPECT_EQ(s.rejected[0].center, Vec3(40, 0, 0));
  EXPECT_NE(s.rejected[0].reason.find("does not meet the surface"), std::string::npos)
      << s.rejected[0].reason;
  EXPECT_EQ(s.rejected[0].tries, 8);  // as given, 5 shifts, without the band, held to the input
}

// A decimated trunk: a tube of long needles (240 around, rings at z = 0, 3, 6, 10 only, so
// its triangles are 0.4-0.5 deg thin), closed by fans (1.5 deg at their centres). A cut at
// z = 8 leaves needles at its rim below min_wall_angle_deg (10 deg) on every try, but no
// thinner than the input's own wall next to them: on its last try the cut is made (and
// said), where it used to be left out, which left decimated trees without their inlet.
TEST(TruncateAndCap, RimOnANeedleWallIsHeldToTheInput) {
  const int n = 240;
  const double rings[] = {0.0, 3.0, 6.0, 10.0};
  TriMesh m;
  for (double z : rings)
    for (int i = 0; i < n; ++i)
      m.points.emplace_back(std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), z);
  const int32_t bottom = static_cast<int32_t>(m.points.size()), top = bottom + 1;
  m.points.emplace_back(0, 0, 0);
  m.points.emplace_back(0, 0, 10);
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < n; ++i) {
      const int32_t a = r * n + i, b = r * n + (i + 1) % n, c = b + n, d = a + n;
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  for (int i = 0; i < n; ++i) {
    m.triangles.push_back({bottom, (i + 1) % n, i});
    m.triangles.push_back({top, 3 * n + i, 3 * n + (i + 1) % n});
  }
  const Topology topo = build_topology(m);
  ASSERT_TRUE(is_closed(topo));
  const std::vector<CutPlane> cuts = {CutPlane{Vec3(0, 0, 8), Vec3(0, 0, 1), 1.0}};
  const CappedSurface held = truncate_and_cap(m, topo, cuts);
  ASSERT_EQ(held.outlets.size(), 1u);
  EXPECT_TRUE(held.rejected.empty());
  ASSERT_EQ(held.held_to_input.size(), 1u);
  EXPECT_NE(held.held_to_input[0].find("cut 0 at (0, 0, 8) made although"), std::string::npos)
      << held.held_to_input[0];
  EXPECT_LT(held.min_triangle_angle_near_rims_deg, 10.0);
  EXPECT_GT(held.min_triangle_angle_near_rims_deg, 0.3);
  std::printf("[needle wall] %s\n", held.held_to_input[0].c_str());
  EXPECT_TRUE(is_closed(build_topology(held.mesh)));
  CappingParams strict;
  strict.wall_angle_as_input = false;
  const CappedSurface left = truncate_and_cap(m, topo, cuts, std::nullopt, strict);
  EXPECT_TRUE(left.outlets.empty());
  ASSERT_EQ(left.rejected.size(), 1u);
  EXPECT_NE(left.rejected[0].reason.find("a wall triangle at the rim"), std::string::npos)
      << left.rejected[0].reason;
}

TEST(CapRims, BadInput) {
  const TriMesh caps = make_capsule(kR, kL, 32);
  const std::vector<CutPlane> cuts = {plane_at(8.0, 0.0, true)};
  const CutResult cut = truncate_surface(caps, build_topology(caps), cuts);
  ASSERT_EQ(cut.rims.size(), 1u);
  EXPECT_THROW(cap_rims(cut.mesh, cut.rims, cuts, {}), InvalidInput);  // sizes differ
  std::vector<std::vector<int32_t>> short_rim = {{cut.rims[0][0], cut.rims[0][1]}};
  EXPECT_THROW(cap_rims(cut.mesh, short_rim, cuts, {2}), InvalidInput);
  std::vector<CutPlane> off = cuts;
  off[0].point.z() += 0.01;  // rim vertices 0.01 off the plane
  EXPECT_THROW(cap_rims(cut.mesh, cut.rims, off, {2}), InvalidInput);
  std::vector<std::vector<int32_t>> bad_id = {{0, 1, cut.mesh.num_vertices()}};
  EXPECT_THROW(cap_rims(cut.mesh, bad_id, cuts, {2}), InvalidInput);
  std::vector<CutPlane> zero = cuts;
  zero[0].normal = Vec3::Zero();
  EXPECT_THROW(cap_rims(cut.mesh, cut.rims, zero, {2}), InvalidInput);
  CapParams q;
  q.size_factor = 0.0;
  EXPECT_THROW(cap_rims(cut.mesh, cut.rims, cuts, {2}, q), InvalidInput);
  CapParams p;
  p.min_angle_deg = 40.0;  // CGAL's refinement does not terminate beyond ~33°
  EXPECT_THROW(cap_rims(cut.mesh, cut.rims, cuts, {2}, p), InvalidInput);
}

TEST(CapRims, CrossingRimIsAStageError) {
  // A bow-tie polygon in z = 0: its edges cross, so it cannot be capped.
  TriMesh m;
  m.points = {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.5, 0.5, -1)};
  m.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  const std::vector<CutPlane> planes = {CutPlane{Vec3(0, 0, 0), Vec3(0, 0, 1), 1.0}};
  EXPECT_THROW(cap_rims(m, {{0, 1, 2, 3}}, planes, {2}), StageError);
}

TEST(SelfIntersection, InterpenetratingSpheresAreFound) {
  TriMesh a = make_icosphere(1.0, 2), b = make_icosphere(1.0, 2, Vec3(1.2, 0.1, 0.05));
  const int32_t off = a.num_vertices();
  for (const Vec3& p : b.points) a.points.push_back(p);
  for (const Tri& f : b.triangles) a.triangles.push_back({f[0] + off, f[1] + off, f[2] + off});
  try {
    require_no_self_intersection(a, "two spheres");
    FAIL() << "no intersection found";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("two spheres: input surface self-intersects near (", 0), 0u) << msg;
    EXPECT_NE(msg.find("self-intersects near ("), std::string::npos) << msg;
    // The location lies where the spheres meet: the plane x = 0.6 (within a triangle size).
    const double x = std::stod(msg.substr(msg.find("near (") + 6));
    EXPECT_NEAR(x, 0.6, 0.3) << msg;
  }
  std::vector<char> focus(a.triangles.size(), 0);
  focus[a.triangles.size() - 1] = 1;  // one triangle of b, maybe far from a: compare the full check
  for (size_t t = 0; t < focus.size(); ++t) {
    const Vec3 c =
        (a.points[a.triangles[t][0]] + a.points[a.triangles[t][1]] + a.points[a.triangles[t][2]]) /
        3.0;
    if (std::abs(c.x() - 0.6) < 0.2) focus[t] = 1;
  }
  EXPECT_THROW(require_no_self_intersection_near(a, focus, "near"), InvalidInput);
}

TEST(SelfIntersection, NoneOnACapsule) {
  const TriMesh caps = make_capsule(kR, kL, 32);
  EXPECT_NO_THROW(require_no_self_intersection(caps, "capsule"));
  EXPECT_NO_THROW(require_no_self_intersection_near(
      caps, std::vector<char>(caps.triangles.size(), 1), "capsule"));
  EXPECT_THROW(require_no_self_intersection_near(caps, {}, "capsule"), InvalidInput);
}

}  // namespace
}  // namespace arbor

namespace arbor {
namespace {

// Thousands of cuts on a 2 M-triangle surface: 1,296 capsules side by side, each cut at
// both ends. Asserts the result; prints the timings (not asserted: shared machine).
TEST(TruncateAndCap, ThousandsOfCutsOnTwoMillionTriangles) {
  const TriMesh one = make_capsule(0.5, 3.0, 24);
  const int grid = 36;  // 36 × 36 = 1296 capsules
  TriMesh all;
  all.points.reserve(one.points.size() * grid * grid);
  all.triangles.reserve(one.triangles.size() * grid * grid);
  std::vector<CutPlane> cuts;
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j) {
      const Vec3 off(1.5 * i, 1.5 * j, 0.1 * ((i * 7 + j * 3) % 5));
      const int32_t base = all.num_vertices();
      for (const Vec3& p : one.points) all.points.push_back(p + off);
      for (const Tri& f : one.triangles)
        all.triangles.push_back({f[0] + base, f[1] + base, f[2] + base});
      cuts.push_back(CutPlane{off + Vec3(0, 0, 0.3), Vec3(0, 0, -1), 0.5});
      cuts.push_back(CutPlane{off + Vec3(0, 0, 2.7), Vec3(std::sin(0.2), 0, std::cos(0.2)), 0.5});
    }
  ASSERT_GT(all.num_triangles(), 2000000);
  // CPU seconds of this process (the machine is shared, so wall time overstates).
  auto cpu = [] {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  Stopwatch clock;
  double c0 = cpu();
  const Topology topo = build_topology(all);
  const double t_topo = clock.seconds(), c_topo = cpu() - c0;
  c0 = cpu();
  const CutResult cut = truncate_surface(all, topo, cuts);
  const double c_trunc = cpu() - c0;
  std::vector<CutPlane> planes;
  for (int32_t k : cut.accepted) planes.push_back(cuts[k]);
  c0 = cpu();
  const TriMesh capped =
      cap_rims(cut.mesh, cut.rims, planes, std::vector<int32_t>(planes.size(), 2));
  const double c_cap = cpu() - c0;
  EXPECT_GT(capped.num_triangles(), cut.mesh.num_triangles());
  clock.restart();
  c0 = cpu();
  const CappedSurface s = truncate_and_cap(all, topo, cuts);
  const double t_total = clock.seconds(), c_total = cpu() - c0;
  EXPECT_TRUE(s.rejected.empty()) << s.rejected.front().message();
  EXPECT_EQ(s.outlets.size(), cuts.size());
  EXPECT_GE(s.min_rim_angle_deg, 20.0);
  EXPECT_GE(s.min_triangle_angle_near_rims_deg, 10.0);
  std::ostringstream os;
  os << all.num_triangles() << " triangles, " << cuts.size() << " cuts: wall s (cpu s): topology "
     << t_topo << " (" << c_topo << "), truncation " << s.seconds_truncation << " (" << c_trunc
     << "), capping " << s.seconds_capping << " (" << c_cap << "), truncate_and_cap with checks "
     << t_total << " (" << c_total << ")";
  log_info(os.str());
  RecordProperty("timings", os.str());
}

}  // namespace
}  // namespace arbor

#ifdef ARBOR_CAPPING_PHANTOM_TESTS
#include "phantoms/phantom.h"
#include "surface/extract.h"

namespace arbor {
namespace {

// Marching cubes of the exact signed distance of a phantom tree, cut at every tip by the
// plane two radii inside the end, orthogonal to the tip axis (the phantom's truth).
void check_phantom(const PhantomTree& tree, const char* name) {
  const double r = tree.tips[0].radius;
  const ImageGeometry g = phantom_geometry(tree, r / 8.0);
  const TriMesh surf = extract_isosurface(signed_distance_field(tree, g), 0.0);
  std::vector<CutPlane> cuts;
  for (const PhantomTip& tip : tree.tips)
    cuts.push_back(CutPlane{tip.end - 2.0 * tip.radius * tip.axis, tip.axis, tip.radius});
  // Marching cubes has slivers of its own: the smallest angle of the input triangles near
  // the cuts (within 0.15 r of a plane, 2 r of its point) bounds what the rim can get.
  double input_near = 180.0;
  for (int32_t t = 0; t < surf.num_triangles(); ++t) {
    const Tri& f = surf.triangles[t];
    const Vec3 c = (surf.points[f[0]] + surf.points[f[1]] + surf.points[f[2]]) / 3.0;
    for (const CutPlane& cp : cuts)
      if (std::abs(cp.normal.dot(c - cp.point)) < 0.15 * r && (c - cp.point).norm() < 2 * r)
        input_near = std::min(input_near, min_triangle_angle_deg(surf, t));
  }
  const CappedSurface s = truncate_and_cap(surf, build_topology(surf), cuts);
  EXPECT_TRUE(s.rejected.empty()) << name << ": " << s.rejected.front().message();
  ASSERT_EQ(s.outlets.size(), tree.tips.size()) << name;
  const MeshReport rep = check_mesh(s.mesh, name);
  EXPECT_TRUE(rep.closed && rep.outward) << name;
  EXPECT_EQ(rep.components, 1) << name;
  EXPECT_EQ(rep.euler, 2) << name;
  // Each outlet sits at its tip's cut, faces along the tip axis, has the tube's area.
  std::vector<char> seen(cuts.size(), 0);
  for (const OutletInfo& o : s.outlets) {
    int best = -1;
    for (size_t k = 0; k < cuts.size(); ++k)
      if (best < 0 || (o.center - cuts[k].point).norm() < (o.center - cuts[best].point).norm())
        best = static_cast<int>(k);
    EXPECT_FALSE(seen[best]) << name << ": two outlets at tip " << best;
    seen[best] = 1;
    EXPECT_LT((o.center - cuts[best].point).norm(), 0.05 * r) << name << " outlet " << o.id;
    EXPECT_GT(o.normal.dot(cuts[best].normal), 1.0 - 1e-9) << name << " outlet " << o.id;
    EXPECT_NEAR(o.area, M_PI * r * r, 0.03 * M_PI * r * r) << name << " outlet " << o.id;
  }
  // Ids 2…N+1 by decreasing area.
  for (size_t i = 0; i < s.outlets.size(); ++i) {
    EXPECT_EQ(s.outlets[i].id, static_cast<int32_t>(i) + 2);
    if (i > 0) EXPECT_GE(s.outlets[i - 1].area, s.outlets[i].area * (1 - 1e-9));
  }
  // Volume: the tree minus, per tip, a hemisphere and one radius of tube.
  const double removed = tree.tips.size() * (2.0 / 3.0 + 1.0) * M_PI * r * r * r;
  const double expected = phantom_volume(tree, r / 10.0) - removed;
  EXPECT_NEAR(rep.volume, expected, 0.02 * expected) << name;
  // Marching cubes leaves rim edges far shorter than the mean where the plane meets its
  // tiny triangles, and slivers (input_near, below 0.3°) next to the cuts; the band
  // improvement after the cut collapses, splits, flips and relaxes them away (measured
  // 28.7° / 17.4° on the Y and 23.7° / 22.9° on the trifurcation, cap / wall next to rims).
  EXPECT_GE(s.min_rim_angle_deg, 20.0) << name;
  EXPECT_GE(s.min_triangle_angle_near_rims_deg, 10.0) << name;
  EXPECT_GE(s.min_triangle_angle_near_rims_deg, 0.5 * input_near) << name;
  test::expect_rerun_unchanged(s, name);
  log_info(std::string(name) + ": " + std::to_string(surf.num_triangles()) + " triangles, " +
           std::to_string(s.outlets.size()) + " outlets, volume " + std::to_string(rep.volume) +
           " vs " + std::to_string(expected) + ", min cap angle " +
           std::to_string(s.min_rim_angle_deg) + ", min wall angle near rims " +
           std::to_string(s.min_triangle_angle_near_rims_deg) + " (input near the cuts " +
           std::to_string(input_near) + ")");
}

TEST(TruncateAndCapPhantom, YBifurcationThreeCuts) {
  check_phantom(make_y_bifurcation(1.0, 35.0), "Y");
}

TEST(TruncateAndCapPhantom, CutBelowAJunctionIsRejected) {
  // A tree with two generations: a plane across a first-generation branch, facing its
  // junction, would cut off a subtree (two branches), not a tip.
  PhantomParams pp;
  pp.generations = 2;
  const PhantomTree tree = make_phantom_tree(pp);
  int32_t seg = -1;
  for (size_t s = 0; s < tree.segments.size(); ++s)
    if (tree.segments[s].parent == 0) {
      seg = static_cast<int32_t>(s);
      break;
    }
  ASSERT_GE(seg, 0);
  int children = 0;
  for (const PhantomSegment& s : tree.segments) children += s.parent == seg;
  ASSERT_EQ(children, 2);
  const PhantomSegment& s1 = tree.segments[seg];
  const Vec3 a = s1.axis.front(), b = s1.axis.back();
  const double r1 = 0.5 * (s1.radius_start + s1.radius_end);
  const ImageGeometry g = phantom_geometry(tree, tree.segments.back().radius_end / 6.0);
  const TriMesh surf = extract_isosurface(signed_distance_field(tree, g), 0.0);
  const CutPlane cut{a + 0.4 * (b - a), (b - a).normalized(), r1};
  const CutResult r = truncate_surface(surf, build_topology(surf), {cut});
  EXPECT_TRUE(r.rims.empty());
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].find("larger than a tip"), std::string::npos) << r.rejected[0];
  // The same plane facing the other way keeps the subtree and would remove the rest: also
  // rejected (the removed side is the larger one).
  const CutResult q =
      truncate_surface(surf, build_topology(surf), {CutPlane{cut.point, -cut.normal, r1}});
  ASSERT_EQ(q.rejected.size(), 1u);
  EXPECT_NE(q.rejected[0].find("larger than"), std::string::npos) << q.rejected[0];
}

TEST(TruncateAndCapPhantom, IdsStableUnderReordering) {
  const PhantomTree tree = make_y_bifurcation(1.0, 35.0);
  const ImageGeometry g = phantom_geometry(tree, 1.0 / 8.0);
  const TriMesh surf = extract_isosurface(signed_distance_field(tree, g), 0.0);
  std::vector<CutPlane> cuts;
  for (const PhantomTip& tip : tree.tips)
    cuts.push_back(CutPlane{tip.end - 2.0 * tip.radius * tip.axis, tip.axis, tip.radius});
  // Reverse the vertex order and the triangle order, rotate the corners.
  TriMesh rev;
  const int32_t nv = surf.num_vertices();
  for (int32_t v = nv - 1; v >= 0; --v) rev.points.push_back(surf.points[v]);
  for (int32_t t = surf.num_triangles() - 1; t >= 0; --t) {
    const Tri& f = surf.triangles[t];
    rev.triangles.push_back({nv - 1 - f[1], nv - 1 - f[2], nv - 1 - f[0]});
  }
  const CappedSurface a = truncate_and_cap(surf, build_topology(surf), cuts);
  const CappedSurface b = truncate_and_cap(rev, build_topology(rev), cuts);
  ASSERT_EQ(a.outlets.size(), 3u);
  ASSERT_EQ(b.outlets.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.outlets[i].id, b.outlets[i].id);
    EXPECT_LT((a.outlets[i].center - b.outlets[i].center).norm(), 1e-9) << "outlet " << i;
    EXPECT_NEAR(a.outlets[i].area, b.outlets[i].area, 1e-9);
    EXPECT_EQ(a.outlets[i].role, b.outlets[i].role);
  }
}

TEST(TruncateAndCapPhantom, TrifurcationFourCuts) {
  check_phantom(make_trifurcation(1.0), "trifurcation");
}

}  // namespace
}  // namespace arbor
#endif

namespace arbor {
namespace {

TEST(TruncateAndCap, CapThroughAnotherSurfaceIsRetriedWithAMovedPlane) {
  // A small sphere (r = 0.3) floats inside the tube right where the cap at z = 8 would be:
  // valid input (two disjoint closed surfaces), but that cap would cut through the sphere.
  // The planes 0.25 r above and below still meet it; 0.5 r towards the tip is clear.
  const TriMesh m = capsule_with_inner_ball(48);
  EXPECT_NO_THROW(require_no_self_intersection(m, "input"));
  const std::vector<CutPlane> cuts = {plane_at(2.0, 0.0, false), plane_at(8.0, 0.0, true)};
  const CappedSurface s = truncate_and_cap(m, build_topology(m), cuts);
  EXPECT_TRUE(s.rejected.empty());
  ASSERT_EQ(s.outlets.size(), 2u);
  EXPECT_EQ(s.retried, 1);
  EXPECT_EQ(s.passes, 4);  // as given, +0.25 r, -0.25 r, +0.5 r
  const int top = s.outlets[0].center.z() > s.outlets[1].center.z() ? 0 : 1;
  EXPECT_EQ(s.outlet_cut[top], 1);
  EXPECT_DOUBLE_EQ(s.outlet_shift[top], 0.5 * kR);
  EXPECT_NEAR(s.outlets[top].center.z(), 8.5, 1e-9);
  EXPECT_EQ(s.outlet_cut[1 - top], 0);
  EXPECT_DOUBLE_EQ(s.outlet_shift[1 - top], 0.0);
  EXPECT_FALSE(find_self_intersection(s.mesh).found);
}

TEST(TruncateAndCap, CutThatFailsEveryTryIsLeftOutAndTheRestKept) {
  // A rod (a thin capsule along the axis, z 6.5…9.5) inside the tube: every plane tried
  // for the cut at z = 8 (7.5 … 8.5) would cap through it. The cut is left out with its
  // reason; the other outlet is made; the result is closed and free of crossings.
  TriMesh m = make_capsule(kR, kL, 48);
  const TriMesh rod = make_capsule(0.25, 3.0, 16);
  const int32_t off = m.num_vertices();
  for (const Vec3& p : rod.points) m.points.push_back(p + Vec3(0, 0, 6.5));
  for (const Tri& f : rod.triangles) m.triangles.push_back({f[0] + off, f[1] + off, f[2] + off});
  ASSERT_NO_THROW(require_no_self_intersection(m, "input"));
  const std::vector<CutPlane> cuts = {plane_at(2.0, 0.0, false), plane_at(8.0, 0.0, true)};
  const CappedSurface s = truncate_and_cap(m, build_topology(m), cuts);
  ASSERT_EQ(s.rejected.size(), 1u);
  EXPECT_EQ(s.rejected[0].cut, 1);
  EXPECT_EQ(s.rejected[0].center, Vec3(0, 0, 8));
  EXPECT_EQ(s.rejected[0].radius, kR);
  EXPECT_EQ(s.rejected[0].tries, 8);
  EXPECT_NE(s.rejected[0].reason.find("crosses the surface near ("), std::string::npos)
      << s.rejected[0].reason;
  ASSERT_EQ(s.outlets.size(), 1u);
  EXPECT_NEAR(s.outlets[0].center.z(), 2.0, 1e-9);
  EXPECT_EQ(s.outlet_cut[0], 0);
  const Topology t = build_topology(s.mesh);
  EXPECT_TRUE(is_closed(t));
  EXPECT_FALSE(find_self_intersection(s.mesh).found);
  // Labels: wall 1, the one outlet 2.
  for (int32_t l : s.mesh.face_labels) EXPECT_TRUE(l == 1 || l == 2) << l;
}

}  // namespace
}  // namespace arbor
