#include "surface/extract.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/mesh_check.h"
#include "surface_test_util.h"

namespace arbor {
namespace {

using test::make_geometry;
using test::rasterize;

struct SphereCase {
  Vec3 center;
  double radius;
};

void expect_closed_outward_one(const TriMesh& m, const std::string& what) {
  const MeshReport r = check_mesh(m, what);
  EXPECT_TRUE(r.closed) << what << ": " << r.border_edges << " border edges";
  EXPECT_EQ(r.components, 1) << what;
  EXPECT_TRUE(r.outward) << what << ": volume " << r.volume;
  EXPECT_EQ(r.euler, 2) << what;  // genus 0
}

TEST(ExtractSurface, SphereFlippedAxesNonUnitSpacingPhysicalFrame) {
  // direction diag(−1, −1, 1) (LPS-like), anisotropic spacing, offset origin.
  Eigen::Matrix3d dir = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  MaskImage mask;
  mask.geometry = make_geometry({40, 36, 44}, Vec3(10, -5, 3), Vec3(0.7, 0.9, 0.8), dir);
  const Vec3 center = mask.geometry.to_world(Vec3(19.3, 17.6, 21.2));
  const double R = 11.0;
  rasterize(mask, [&](const Vec3& p) { return (p - center).norm() <= R; });

  const TriMesh m = extract_surface(mask);
  expect_closed_outward_one(m, "sphere");
  const double v = signed_volume(m), v_true = 4.0 / 3.0 * M_PI * R * R * R;
  EXPECT_NEAR(v / v_true, 1.0, 0.03) << "volume " << v << " vs " << v_true;
  // Centroid of the solid equals the analytic centre in world coordinates.
  const Vec3 c = test::volume_centroid(m);
  EXPECT_LT((c - center).norm(), 0.5 * 0.7) << "centroid " << c.transpose();
  // Every point lies within a voxel diagonal of the analytic sphere (physical frame).
  double max_dev = 0;
  for (const Vec3& p : m.points) max_dev = std::max(max_dev, std::abs((p - center).norm() - R));
  EXPECT_LT(max_dev, 0.9) << "max radial deviation";
  std::printf(
      "[ figures  ] sphere: V=%d T=%d volume/analytic=%.4f centroid error=%.4f mm "
      "max radial dev=%.3f mm\n",
      m.num_vertices(), m.num_triangles(), v / v_true, (c - center).norm(), max_dev);
}

TEST(ExtractSurface, CapsuleRotatedDirection) {
  const Eigen::Matrix3d dir = test::rotation(Vec3(1, 2, 3), 30.0);
  MaskImage mask;
  mask.geometry = make_geometry({48, 40, 36}, Vec3(-12, 4, 7), Vec3(0.6, 0.6, 1.0), dir);
  const Vec3 a = mask.geometry.to_world(Vec3(12, 20, 18)),
             b = mask.geometry.to_world(Vec3(36, 21, 17));
  const double r = 5.5;
  rasterize(mask,
            [&](const Vec3& p) { return (p - test::closest_on_segment(p, a, b)).norm() <= r; });

  const TriMesh m = extract_surface(mask);
  expect_closed_outward_one(m, "capsule");
  const double L = (b - a).norm();
  const double v_true = M_PI * r * r * L + 4.0 / 3.0 * M_PI * r * r * r;
  const double v = signed_volume(m);
  EXPECT_NEAR(v / v_true, 1.0, 0.03) << "volume " << v << " vs " << v_true;
  const Vec3 c = test::volume_centroid(m);
  EXPECT_LT((c - 0.5 * (a + b)).norm(), 0.5 * 0.6);
  std::printf("[ figures  ] capsule: T=%d volume/analytic=%.4f centroid error=%.4f mm\n",
              m.num_triangles(), v / v_true, (c - 0.5 * (a + b)).norm());
}

TEST(ExtractSurface, ReflectingDirectionStaysOutward) {
  // det(direction) = −1: the triangle order must be reversed to stay outward.
  Eigen::Matrix3d dir = Eigen::Vector3d(1, 1, -1).asDiagonal();
  dir = test::rotation(Vec3(0, 1, 1), 20.0) * dir;
  ASSERT_LT(dir.determinant(), 0);
  MaskImage mask;
  mask.geometry = make_geometry({30, 30, 30}, Vec3(1, 2, 3), Vec3(1.0, 0.8, 1.2), dir);
  const Vec3 center = mask.geometry.to_world(Vec3(15, 14, 15));
  rasterize(mask, [&](const Vec3& p) { return (p - center).norm() <= 8.0; });
  const TriMesh m = extract_surface(mask);
  expect_closed_outward_one(m, "reflected sphere");
  EXPECT_NEAR(signed_volume(m) / (4.0 / 3.0 * M_PI * 512.0), 1.0, 0.03);
  EXPECT_LT((test::volume_centroid(m) - center).norm(), 0.4);
}

TEST(ExtractSurface, ObjectTouchingTheBorderIsClosed) {
  // A sphere centred on an image corner: cut by three faces of the image box.
  MaskImage mask;
  mask.geometry =
      make_geometry({20, 20, 20}, Vec3::Zero(), Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  const int64_t n = rasterize(mask, [&](const Vec3& p) { return p.norm() <= 12.0; });
  const TriMesh m = extract_surface(mask);
  expect_closed_outward_one(m, "corner sphere");
  // Marching cubes at 0.5 closes the object half a voxel beyond the border voxel centres:
  // compare with the voxel count volume.
  EXPECT_NEAR(signed_volume(m) / static_cast<double>(n), 1.0, 0.05);

  // A completely full image: the box itself.
  MaskImage full;
  full.geometry =
      make_geometry({6, 7, 8}, Vec3::Zero(), Vec3(0.5, 0.5, 0.5), Eigen::Matrix3d::Identity());
  full.voxels.assign(full.geometry.num_voxels(), 1);
  const TriMesh box = extract_surface(full);
  expect_closed_outward_one(box, "full image");
  EXPECT_NEAR(signed_volume(box) / (6 * 7 * 8 * 0.125), 1.0, 0.1);
}

TEST(ExtractSurface, LargestComponentOrAll) {
  MaskImage mask;
  mask.geometry =
      make_geometry({40, 20, 20}, Vec3::Zero(), Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  const Vec3 c1(10, 10, 10), c2(30, 10, 10);
  rasterize(mask, [&](const Vec3& p) { return (p - c1).norm() <= 6 || (p - c2).norm() <= 4; });
  const TriMesh big = extract_surface(mask);
  expect_closed_outward_one(big, "largest");
  EXPECT_LT((test::volume_centroid(big) - c1).norm(), 0.5);
  EXPECT_NEAR(signed_volume(big) / (4.0 / 3.0 * M_PI * 216.0), 1.0, 0.05);

  ExtractParams all;
  all.largest_component = false;
  const TriMesh both = extract_surface(mask, all);
  const MeshReport r = check_mesh(both, "both");
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.components, 2);
  EXPECT_TRUE(r.outward);
  EXPECT_NEAR(r.volume / (4.0 / 3.0 * M_PI * (216.0 + 64.0)), 1.0, 0.05);
}

TEST(ExtractSurface, NonBinaryMaskValuesCountAsSet) {
  MaskImage mask;
  mask.geometry =
      make_geometry({16, 16, 16}, Vec3::Zero(), Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  rasterize(mask, [&](const Vec3& p) { return (p - Vec3(8, 8, 8)).norm() <= 5; });
  MaskImage m255 = mask;
  for (uint8_t& v : m255.voxels) v = v ? 255 : 0;
  const TriMesh a = extract_surface(mask), b = extract_surface(m255);
  // Identical output (also: the same input twice gives the same arrays, deterministic).
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.triangles, b.triangles);
  const TriMesh a2 = extract_surface(mask);
  EXPECT_EQ(a.points, a2.points);
  EXPECT_EQ(a.triangles, a2.triangles);
}

TEST(ExtractSurface, EmptyMaskIsStageError) {
  MaskImage mask;
  mask.geometry =
      make_geometry({8, 8, 8}, Vec3::Zero(), Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  mask.voxels.assign(512, 0);
  try {
    extract_surface(mask);
    FAIL() << "no exception";
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("mask is empty (no voxel set)"), std::string::npos)
        << e.what();
  }
}

TEST(ExtractSurface, BadGeometryIsInvalidInput) {
  MaskImage mask;
  mask.geometry =
      make_geometry({8, 8, 8}, Vec3::Zero(), Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  mask.voxels.assign(100, 1);  // wrong count
  EXPECT_THROW(extract_surface(mask), InvalidInput);
  mask.voxels.assign(512, 1);
  mask.geometry.spacing = Vec3(1, 0, 1);
  EXPECT_THROW(extract_surface(mask), InvalidInput);
  mask.geometry.spacing = Vec3(1, 1, 1);
  mask.geometry.direction = Eigen::Matrix3d::Zero();
  EXPECT_THROW(extract_surface(mask), InvalidInput);
  mask.geometry.direction = Eigen::Matrix3d::Identity();
  mask.geometry.size = {8, 0, 8};
  EXPECT_THROW(extract_surface(mask), InvalidInput);
}

// Signed distance of a sphere sampled on a grid, value < 0 inside.
GrayImage sphere_sdf(const ImageGeometry& g, const Vec3& c, double R) {
  GrayImage f;
  f.geometry = g;
  f.voxels.resize(g.num_voxels());
  for (int64_t k = 0; k < g.size[2]; ++k)
    for (int64_t j = 0; j < g.size[1]; ++j)
      for (int64_t i = 0; i < g.size[0]; ++i)
        f.at(i, j, k) = static_cast<float>((g.to_world(Vec3(i, j, k)) - c).norm() - R);
  return f;
}

TEST(ExtractIsosurface, SignedDistanceSphereIsAnalyticQuality) {
  const Eigen::Matrix3d dir = test::rotation(Vec3(1, -1, 2), 40.0);
  const ImageGeometry g = make_geometry({36, 36, 36}, Vec3(5, 6, 7), Vec3(0.5, 0.6, 0.55), dir);
  const Vec3 c = g.to_world(Vec3(17.5, 18.2, 17.1));
  const double R = 7.0;
  const TriMesh m = extract_isosurface(sphere_sdf(g, c, R), 0.0);
  expect_closed_outward_one(m, "sdf sphere");
  const double v = signed_volume(m), v_true = 4.0 / 3.0 * M_PI * R * R * R;
  EXPECT_NEAR(v / v_true, 1.0, 0.005);
  double max_dev = 0;
  for (const Vec3& p : m.points) max_dev = std::max(max_dev, std::abs((p - c).norm() - R));
  EXPECT_LT(max_dev, 0.05);  // a tenth of a voxel
  std::printf("[ figures  ] sdf sphere: T=%d volume/analytic=%.5f max radial dev=%.4f mm\n",
              m.num_triangles(), v / v_true, max_dev);
}

TEST(ExtractIsosurface, GridValuesExactlyAtTheLevelGiveNoDegenerateTriangles) {
  // Radius 5 on a unit grid centred on a grid point: (5,0,0), (3,4,0), ... lie exactly on
  // the level set, so many contour points would coincide without the nudge.
  const ImageGeometry g =
      make_geometry({15, 15, 15}, Vec3::Zero(), Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  const GrayImage f = sphere_sdf(g, Vec3(7, 7, 7), 5.0);
  int64_t exact = 0;
  for (float x : f.voxels) exact += x == 0.0f;
  ASSERT_GT(exact, 20);
  const TriMesh m = extract_isosurface(f, 0.0);
  expect_closed_outward_one(m, "exact-level sphere");
  double min_area = 1e300;
  for (int32_t t = 0; t < m.num_triangles(); ++t)
    min_area = std::min(min_area, triangle_area(m, t));
  EXPECT_GT(min_area, 0.0);
  // Chords of a radius-5-voxel sphere: the inscribed surface lacks ~2.4 % of the volume.
  EXPECT_NEAR(signed_volume(m) / (4.0 / 3.0 * M_PI * 125.0), 1.0, 0.035);
}

TEST(ExtractIsosurface, LevelOtherThanZeroAndBadInput) {
  const ImageGeometry g =
      make_geometry({20, 20, 20}, Vec3::Zero(), Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  // Inside is value < level: the level 2 set of a radius-4 SDF is a radius-6 sphere.
  GrayImage f = sphere_sdf(g, Vec3(10, 10, 10), 4.0);
  const TriMesh m = extract_isosurface(f, 2.0);
  expect_closed_outward_one(m, "level 2");
  EXPECT_NEAR(signed_volume(m) / (4.0 / 3.0 * M_PI * 216.0), 1.0, 0.025);  // R = 6 voxels

  EXPECT_THROW(extract_isosurface(f, -100.0), StageError);  // nothing below the level
  f.voxels[37] = std::nanf("");
  EXPECT_THROW(extract_isosurface(f, 0.0), InvalidInput);
  f.voxels.pop_back();
  EXPECT_THROW(extract_isosurface(f, 0.0), InvalidInput);
}

}  // namespace
}  // namespace arbor
