// Coarse triangulations of phantom trees (surface/decimate.h).
#include "surface/decimate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "core/shapes.h"
#include "phantoms/phantom.h"
#include "surface/extract.h"
#include "surface/smooth.h"
#include "workflows/phantom_families.h"

namespace arbor {
namespace {

// Triangles the plane through the axis point at arc fraction 0.5 of segment s, orthogonal
// to the axis there, cuts within 1.6 radii of it: the triangles around the circumference.
int triangles_around(const TriMesh& m, const PhantomSegment& s) {
  std::vector<double> arc(s.axis.size(), 0.0);
  for (size_t i = 1; i < s.axis.size(); ++i)
    arc[i] = arc[i - 1] + (s.axis[i] - s.axis[i - 1]).norm();
  const double half = 0.5 * arc.back();
  size_t i = 0;
  while (i + 2 < s.axis.size() && arc[i + 1] < half) ++i;
  const Vec3 t = (s.axis[i + 1] - s.axis[i]).normalized();
  const Vec3 c = s.axis[i] + t * (half - arc[i]);
  const double r = std::max(s.radius_start, s.radius_end);
  int n = 0;
  for (const Tri& tri : m.triangles) {
    // The segment where the plane cuts the triangle; counted when its middle is near c.
    Vec3 cut[2];
    int k = 0;
    for (int e = 0; e < 3 && k < 2; ++e) {
      const Vec3& a = m.points[tri[e]];
      const Vec3& b = m.points[tri[(e + 1) % 3]];
      const double da = (a - c).dot(t), db = (b - c).dot(t);
      if ((da < 0) != (db < 0)) cut[k++] = a + (b - a) * (da / (da - db));
    }
    if (k == 2 && (0.5 * (cut[0] + cut[1]) - c).norm() < 1.6 * r) ++n;
  }
  return n;
}

TEST(Decimate, CapsuleStaysClosedWithItsVolumeAndTheTargetCount) {
  const TriMesh capsule = make_capsule(1.0, 6.0, 48);
  const MeshReport in = check_mesh(capsule, "capsule");
  for (DecimateMethod m : {DecimateMethod::quadric, DecimateMethod::pro}) {
    const TriMesh d = decimate_surface(capsule, 0.8, DecimateParams{m});
    const MeshReport r = check_mesh(d, "decimated capsule");  // builds the topology: manifold
    EXPECT_TRUE(r.closed);
    EXPECT_TRUE(r.outward);
    EXPECT_EQ(r.components, 1);
    EXPECT_EQ(r.euler, 2);
    EXPECT_NEAR(r.volume / in.volume, 1.0, 0.02);
    EXPECT_NEAR(static_cast<double>(r.triangles) / in.triangles, 0.2, 0.01);
    std::printf("  capsule %s: %d -> %d triangles, volume %+.3f %%\n",
                m == DecimateMethod::quadric ? "quadric" : "pro", in.triangles, r.triangles,
                100 * (r.volume / in.volume - 1));
  }
  EXPECT_EQ(decimate_surface(capsule, 0.0).num_triangles(), capsule.num_triangles());
  // Deterministic.
  EXPECT_EQ(decimate_surface(capsule, 0.8).points, decimate_surface(capsule, 0.8).points);
}

TEST(Decimate, CoarseFamilyThinVesselsAreCoarse) {
  const PhantomParams p = coarse_family(1);
  const PhantomTree tree = make_phantom_tree(p);
  // family_surface's steps for the coarse family, to compare before and after.
  TriMesh fine = extract_surface(rasterize_mask(tree, phantom_geometry(tree, phantom_spacing(p))));
  smooth_surface(fine, SmoothParams{});
  const MeshReport in = check_mesh(fine, "smoothed coarse family");
  Stopwatch sw;
  const TriMesh d = decimate_surface(fine, kCoarseFamilyReduction);
  const double seconds = sw.seconds();
  const MeshReport r = check_mesh(d, "coarse family");
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.euler, 2);
  EXPECT_FALSE(find_self_intersection(d).found);
  EXPECT_NEAR(static_cast<double>(r.triangles) / in.triangles, 1.0 - kCoarseFamilyReduction,
              0.0005);
  std::vector<int> children(tree.segments.size(), 0), around;
  for (const auto& s : tree.segments)
    if (s.parent >= 0) ++children[s.parent];
  for (size_t s = 1; s < tree.segments.size(); ++s)
    if (children[s] == 0) around.push_back(triangles_around(d, tree.segments[s]));
  std::sort(around.begin(), around.end());
  std::printf(
      "  coarse_family(1): %zu tips, %d -> %d triangles (reduction %.3f) in %.1f s; triangles "
      "around the %zu "
      "leaf tubes: min %d, median %d, max %d; volume %+.1f %%\n",
      tree.tips.size(), in.triangles, r.triangles, kCoarseFamilyReduction, seconds, around.size(),
      around.front(), around[around.size() / 2], around.back(), 100 * (r.volume / in.volume - 1));
  // A cross-section of a thin vessel crosses 16–27 triangles (8–13 vertices around).
  EXPECT_GE(around.front(), 14);
  EXPECT_LE(around[around.size() / 2], 24);
  EXPECT_LE(around.back(), 30);
  EXPECT_NEAR(r.volume / in.volume, 1.0, 0.01);
}

TEST(Decimate, BadInput) {
  const TriMesh capsule = make_capsule(1.0, 6.0, 24);
  EXPECT_THROW(decimate_surface(capsule, 1.0), InvalidInput);
  EXPECT_THROW(decimate_surface(capsule, -0.1), InvalidInput);
  try {
    decimate_surface(make_open_cylinder(1.0, 3.0, 16, 4), 0.5);
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "decimate_surface: the input must be one closed manifold component"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace arbor
