// Flat ends of vessels cut aslant (outlets/oblique_flat_end.h): a Y whose branches leave
// the image's field of view obliquely, from its label (0.15 mm voxels, the tubes 1 mm in
// radius), marching cubes and 20 volume-conserving sweeps, as the surface stage makes it.
// The faces on the border are ellipses, a little domed and round-rimmed by the smoothing.
#include "outlets/oblique_flat_end.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/topology.h"
#include "outlets/find_outlets.h"
#include "phantoms/phantom_fov.h"
#include "phantoms/phantom_score.h"
#include "surface/extract.h"
#include "surface/smooth.h"

namespace arbor {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

struct Case {
  TriMesh surface;
  std::vector<PhantomTip> ends;  // the root's round end, then the two border ends
};

// The Y with its branches `angle_deg` off −z (7 mm long), the image cut `below` mm under
// its junction (at z = −7), the branches leaving it below / cos(angle) along them,
// `angle_deg` aslant.
Case y_leaving_the_image(double angle_deg, double below) {
  const PhantomTree y = make_y_bifurcation(1.0, angle_deg);
  const ImageGeometry g = phantom_geometry(y, 0.15);
  const double top = g.origin.z() + g.spacing.z() * static_cast<double>(g.size[2] - 1);
  const FieldOfView fov = crop_field_of_view(
      y, g, 2, (top + 7.0 + below) / (g.spacing.z() * static_cast<double>(g.size[2])));
  Case c;
  c.ends = fov.tips;
  c.surface = extract_surface(rasterize_mask(y, fov.geometry));
  smooth_surface(c.surface, SmoothParams{});
  return c;
}

std::vector<FlatEnd> flat_ends(const TriMesh& m, const OutletParams& p) {
  const Topology topo = build_topology(m);
  const TipContext ctx = make_tip_context(m, topo, 0);
  Workspace ws(m);
  return find_flat_ends(ctx, ws, p);
}

// Each border end has one flat end: its plane orthogonal to the branch (within 5°), on its
// axis (within a tenth of its radius), inside the image within 2 radii of the face, and
// of the branch's radius (within 10 %).
void expect_at_the_border_ends(const Case& c, const std::vector<FlatEnd>& found) {
  ASSERT_EQ(c.ends.size(), 3u);
  ASSERT_EQ(found.size(), 2u);
  for (int k = 1; k <= 2; ++k) {
    const PhantomTip& e = c.ends[k];
    const FlatEnd* best = nullptr;
    for (const FlatEnd& f : found)
      if (!best || (f.plane.point - e.end).norm() < (best->plane.point - e.end).norm()) best = &f;
    ASSERT_TRUE(best->plane.ok);
    const Vec3 d = best->plane.point - e.end;
    const double along = d.dot(e.axis), off = (d - along * e.axis).norm();
    std::printf(
        "  border end %d: plane %.1f deg off the branch, %.3f r off its axis, %.2f r "
        "inside, radius %.3f r\n",
        k, angle_deg(best->plane.normal, e.axis), off / e.radius, -along / e.radius,
        best->plane.radius / e.radius);
    EXPECT_LT(angle_deg(best->plane.normal, e.axis), 5.0);
    EXPECT_LT(off, 0.1 * e.radius);
    EXPECT_LT(along, 0.0);
    EXPECT_GT(along, -2.0 * e.radius);
    EXPECT_NEAR(best->plane.radius, e.radius, 0.1 * e.radius);
  }
}

TEST(ObliqueFlatEnds, BranchesLeavingTheImageAt40Degrees) {
  const Case c = y_leaving_the_image(40.0, 4.0);  // 5.2 mm along the branches
  expect_at_the_border_ends(c, flat_ends(c.surface, OutletParams{}));
  // Without the pass: neither end is a flat end (the faces lean 40°, domed, round-rimmed).
  OutletParams off;
  off.oblique_flat_end_deg = 0;
  EXPECT_TRUE(flat_ends(c.surface, off).empty());
}

TEST(ObliqueFlatEnds, BranchesLeavingTheImageAt55Degrees) {
  const Case c = y_leaving_the_image(55.0, 3.0);  // 5.2 mm along the branches
  expect_at_the_border_ends(c, flat_ends(c.surface, OutletParams{}));
  // A bound under the lean refuses their orthogonal cuts; the faces are then last resorts,
  // in the border's plane.
  OutletParams tight;
  tight.oblique_flat_end_deg = 45;
  const std::vector<FlatEnd> faces = flat_ends(c.surface, tight);
  ASSERT_EQ(faces.size(), 2u);
  for (const FlatEnd& f : faces) {
    EXPECT_TRUE(f.last_resort);
    EXPECT_LT(angle_deg(f.plane.normal, Vec3(0, 0, -1)), 1.0);
  }
  tight.border_face_share = 0;
  EXPECT_TRUE(flat_ends(c.surface, tight).empty());
}

// The whole Y, its ends round: no flat end anywhere on its wall or tips.
TEST(ObliqueFlatEnds, NoneOnARoundEndedY) {
  const PhantomTree y = make_y_bifurcation(1.0, 40.0);
  TriMesh m = extract_surface(rasterize_mask(y, phantom_geometry(y, 0.15)));
  smooth_surface(m, SmoothParams{});
  EXPECT_TRUE(flat_ends(m, OutletParams{}).empty());
}

// Branches leaving the image 55° aslant 1.6 mm under their junction, 2.8 mm along them:
// less than their radius past their bases, so no orthogonal cut fits between the junction
// and the faces, and each end is its face, in the border's plane (a last resort, which
// find_outlets keeps because no grown tip reaches it).
TEST(ObliqueFlatEnds, BranchesLeavingTheImageByTheirJunction) {
  const Case c = y_leaving_the_image(55.0, 1.6);
  ASSERT_EQ(c.ends.size(), 3u);
  const std::vector<FlatEnd> found = flat_ends(c.surface, OutletParams{});
  ASSERT_EQ(found.size(), 2u);
  const double across = 1.0 / std::cos(55.0 * M_PI / 180.0);  // the face's long semi-axis
  for (int k = 1; k <= 2; ++k) {
    const PhantomTip& e = c.ends[k];
    EXPECT_EQ(e.base, Vec3(0, 0, -7));  // the junction: too short a tube
    ASSERT_GT(e.opening_radius, 0.0);
    const FlatEnd* best = nullptr;
    for (const FlatEnd& f : found)
      if (!best || (f.plane.point - e.opening).norm() < (best->plane.point - e.opening).norm())
        best = &f;
    ASSERT_TRUE(best->plane.ok);
    EXPECT_TRUE(best->last_resort);
    const Vec3 d = best->plane.point - e.opening;
    std::printf(
        "  border end %d: plane %.2f deg off the border's, %.3f inside, %.3f of the "
        "opening's radius from its centre, radius %.2f\n",
        k, angle_deg(best->plane.normal, e.opening_normal), -d.dot(e.opening_normal),
        (d - d.z() * Vec3::UnitZ()).norm() / e.opening_radius, best->plane.radius);
    EXPECT_LT(angle_deg(best->plane.normal, e.opening_normal), 1.0);
    EXPECT_GT(-d.dot(e.opening_normal), 0.0);      // inside the image
    EXPECT_LT(-d.dot(e.opening_normal), 0.5);      // by under half a radius
    EXPECT_LT(d.norm(), 0.35 * e.opening_radius);  // in the face
    EXPECT_GT(best->plane.radius, 1.0);            // the ellipse's mean radius
    EXPECT_LT(best->plane.radius, across);
  }
  // Without the last resort: no flat end.
  OutletParams never;
  never.border_face_share = 0;
  EXPECT_TRUE(flat_ends(c.surface, never).empty());
  // Through find_outlets the sphere growth reaches both ends first here, with planes on
  // their tubes (12–14° off them), so the last resorts are left out; all three ends found.
  const Topology topo = build_topology(c.surface);
  const OutletResult r = find_outlets(c.surface, topo, OutletParams{});
  std::vector<FoundPlane> planes;
  for (const Tip& t : r.tips) planes.push_back({t.center, t.normal});
  const PhantomScore s = score_against_truth(c.ends, planes);
  EXPECT_EQ(s.found, 3);
  EXPECT_EQ(s.matched, 3);
}

}  // namespace
}  // namespace arbor
