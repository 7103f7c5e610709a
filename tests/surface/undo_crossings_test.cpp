// Smoothing must never make two parts of a surface cross: vessels that nearly touch in
// the mask stay apart after smoothing, and TetGen meshes the result.
#include "surface/undo_crossings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/mesh_check.h"
#include "core/shapes.h"
#include "surface/extract.h"
#include "surface/smooth.h"
#include "surface_test_util.h"
#include "volume/tetrahedralize.h"

namespace arbor {
namespace {

using test::closest_on_segment;
using test::make_geometry;
using test::rasterize;

// A hairpin: two parallel vessels of radius r joined at the bottom, their walls `gap`
// apart, tilted about y by `tilt_deg` so that the gap runs obliquely through the voxels.
MaskImage hairpin(double r, double gap, double spacing, double tilt_deg) {
  const double x0 = r + 0.5 * gap, h = 14.0 * r;
  const Eigen::Matrix3d rot = test::rotation(Vec3(0, 1, 0), tilt_deg);
  const Vec3 a = rot * Vec3(x0, 0, h), b = rot * Vec3(x0, 0, 0), c = rot * Vec3(-x0, 0, 0),
             d = rot * Vec3(-x0, 0, h);
  BoundingBox box;
  for (const Vec3& p : {a, b, c, d}) box.extend(p);
  const Vec3 lo = box.min - Vec3::Constant(r + 4 * spacing);
  const Vec3 size = box.size() + Vec3::Constant(2 * (r + 4 * spacing));
  MaskImage mask;
  mask.geometry = make_geometry(
      {static_cast<int64_t>(size.x() / spacing) + 1, static_cast<int64_t>(size.y() / spacing) + 1,
       static_cast<int64_t>(size.z() / spacing) + 1},
      lo, Vec3::Constant(spacing), Eigen::Matrix3d::Identity());
  rasterize(mask, [&](const Vec3& p) {
    const double da = (p - closest_on_segment(p, a, b)).norm();
    const double db = (p - closest_on_segment(p, b, c)).norm();
    const double dc = (p - closest_on_segment(p, c, d)).norm();
    return std::min({da, db, dc}) <= r;
  });
  return mask;
}

TEST(UndoCrossings, VesselsHalfAVoxelApartStayApartAndTetGenMeshesThem) {
  // Radius 3 voxels, walls 0.5 voxel apart: in the mask the legs are one voxel apart or
  // touch at a corner, and plain smoothing pulls the two staircases through each other.
  const double spacing = 0.25, r = 3 * spacing;
  const MaskImage mask = hairpin(r, 0.5 * spacing, spacing, 20.0);
  TriMesh surf = extract_surface(mask);
  const Topology topo = build_topology(surf);
  ASSERT_TRUE(is_closed(topo));
  ASSERT_FALSE(find_self_intersection(surf).found) << "marching cubes itself crosses";

  SmoothParams plain;
  plain.undo_crossings = false;
  TriMesh crossed = surf;
  smooth_surface(crossed, plain);
  const auto crossings = find_self_intersections(crossed, "plain smoothing");
  ASSERT_GT(crossings.size(), 0u) << "the fixture no longer makes smoothing cross itself";

  TriMesh fixed = surf;
  const SmoothSummary s = smooth_surface(fixed, SmoothParams{});
  EXPECT_EQ(s.crossings.crossings, static_cast<int64_t>(crossings.size()));
  EXPECT_GT(s.crossings.vertices_restored, 0);
  EXPECT_GE(s.crossings.rounds, 1);
  EXPECT_TRUE(find_self_intersections(fixed, "guarded smoothing").empty());
  // Only a small patch goes back: the rest is exactly the plainly smoothed surface.
  int32_t differ = 0;
  for (int32_t v = 0; v < fixed.num_vertices(); ++v) differ += fixed.points[v] != crossed.points[v];
  EXPECT_EQ(differ, s.crossings.vertices_restored);
  EXPECT_LT(differ, fixed.num_vertices() / 10);
  // Plain smoothing keeps the volume to round-off; the restored patch moves it a little
  // (measured 1.0e-3 relative on this 4.7 k-triangle hairpin, 1.5e-6 on the shared aorta).
  const double v0 = signed_volume(surf), v1 = signed_volume(fixed);
  EXPECT_NEAR(signed_volume(crossed), v0, 1e-12 * v0);
  EXPECT_NEAR(v1, v0, 2e-3 * v0);

  // TetGen accepts it (it refuses a surface that crosses itself).
  TriMesh labelled = fixed;
  labelled.face_labels.assign(labelled.triangles.size(), 1);
  VolumeParams vp;
  vp.edge_length = 2 * spacing;
  const TetMesh tets = tetrahedralize_surface(labelled, vp);
  EXPECT_GT(tets.tets.size(), 100u);
  std::printf(
      "[hairpin] %d triangles; plain smoothing: %zu crossing pairs; guarded: %d vertices "
      "restored in %d rounds; volume %.6f -> %.6f; %zu tets\n",
      surf.num_triangles(), crossings.size(), s.crossings.vertices_restored, s.crossings.rounds, v0,
      v1, tets.tets.size());
}

TEST(UndoCrossings, NothingToUndoLeavesTheSurfaceAlone) {
  TriMesh s = make_icosphere(1.0, 3);
  const std::vector<Vec3> before = s.points;
  for (Vec3& p : s.points) p *= 1.01;
  const std::vector<Vec3> scaled = s.points;
  const UndoCrossingsReport r = undo_crossings(s, build_topology(s), before, "sphere");
  EXPECT_EQ(r.crossings, 0);
  EXPECT_EQ(r.vertices_restored, 0);
  EXPECT_EQ(r.rounds, 0);
  EXPECT_EQ(s.points, scaled);
}

TEST(UndoCrossings, PokedVertexGoesBack) {
  // One vertex of a sphere pushed through the far side: restoring its neighbourhood
  // removes the crossing; vertices far from it keep their (moved) positions.
  TriMesh s = make_icosphere(1.0, 3);
  const std::vector<Vec3> before = s.points;
  for (Vec3& p : s.points) p *= 1.01;
  int32_t top = 0;
  for (int32_t v = 0; v < s.num_vertices(); ++v)
    if (s.points[v].z() > s.points[top].z()) top = v;
  s.points[top] = Vec3(0, 0, -1.3);
  const UndoCrossingsReport r = undo_crossings(s, build_topology(s), before, "sphere");
  EXPECT_GT(r.crossings, 0);
  EXPECT_TRUE(find_self_intersections(s, "after").empty());
  EXPECT_EQ(s.points[top], before[top]);
  int32_t kept = 0;
  for (int32_t v = 0; v < s.num_vertices(); ++v) kept += s.points[v] == 1.01 * before[v];
  EXPECT_EQ(kept + r.vertices_restored, s.num_vertices());
  EXPECT_LT(r.vertices_restored, s.num_vertices() / 4);
}

TEST(UndoCrossings, BadInput) {
  TriMesh s = make_icosphere(1.0, 1);
  const Topology t = build_topology(s);
  EXPECT_THROW(undo_crossings(s, t, {}, "x"), InvalidInput);
  EXPECT_THROW(undo_crossings(s, t, s.points, "x", 0), InvalidInput);
  TriMesh other = make_icosphere(1.0, 2);
  EXPECT_THROW(undo_crossings(s, build_topology(other), s.points, "x"), InvalidInput);
}

}  // namespace
}  // namespace arbor
