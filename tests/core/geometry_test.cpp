#include "core/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/errors.h"
#include "core/shapes.h"

using namespace arbor;

TEST(Geometry, CapsuleVolumeAndAreaApproachAnalytic) {
  const double r = 1.5, L = 6.0;
  const TriMesh m = make_capsule(r, L, 128);
  const double v_true = M_PI * r * r * L + 4.0 / 3.0 * M_PI * r * r * r;
  const double a_true = 2 * M_PI * r * L + 4 * M_PI * r * r;
  EXPECT_NEAR(signed_volume(m) / v_true, 1.0, 2e-3);
  EXPECT_NEAR(surface_area(m) / a_true, 1.0, 2e-3);
  const auto va = vertex_areas(m);
  EXPECT_NEAR(std::accumulate(va.begin(), va.end(), 0.0), surface_area(m), 1e-9);
}

TEST(Geometry, SignedVolumeIsTranslationInvariant) {
  const TriMesh a = make_icosphere(1.0, 3);
  const TriMesh b = make_icosphere(1.0, 3, Vec3(1e4, -2e4, 3e4));
  EXPECT_NEAR(signed_volume(a), signed_volume(b), 1e-7);
  EXPECT_GT(signed_volume(a), 4.0);  // 4/3 π ≈ 4.19
}

TEST(Geometry, FlatEndCapsuleVolume) {
  const double r = 1.0, L = 3.0;
  const TriMesh m = make_capsule_flat_end(r, L, 96);
  EXPECT_NEAR(signed_volume(m) / (M_PI * r * r * L + 2.0 / 3.0 * M_PI * r * r * r), 1.0, 3e-3);
}

TEST(Geometry, BoundingBoxAndAngles) {
  const TriMesh m = make_tetrahedron();
  const BoundingBox b = bounding_box(m);
  EXPECT_NEAR(b.size().x(), 2.0 / std::sqrt(3.0), 1e-12);
  for (int32_t t = 0; t < m.num_triangles(); ++t)
    EXPECT_NEAR(min_triangle_angle_deg(m, t), 60.0, 1e-9);
}

namespace {
std::string validate_error(const TriMesh& m, const std::string& what) {
  try {
    validate_mesh(m, what);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "no exception";
}
}  // namespace

TEST(ValidateMesh, AcceptsATetrahedron) {
  EXPECT_NO_THROW(validate_mesh(make_tetrahedron(), "tet"));
}

// One test per bad input (docs/errors.md), each with its exact message.
TEST(ValidateMeshBadInput, NanCoordinate) {
  TriMesh nan = make_tetrahedron();
  nan.points[2] = Vec3(0.5, std::nan(""), 2);
  EXPECT_EQ(validate_error(nan, "in.stl"),
            "in.stl: vertex 2 has a non-finite coordinate (0.5, nan, 2)");
}

TEST(ValidateMeshBadInput, Empty) {
  EXPECT_EQ(validate_error(TriMesh{}, "empty"), "empty: the surface is empty (no triangles)");
}

TEST(ValidateMeshBadInput, VertexIndexOutOfRange) {
  TriMesh bad = make_tetrahedron();
  bad.triangles[1][2] = 17;
  EXPECT_EQ(validate_error(bad, "bad"),
            "bad: triangle 1 refers to vertex 17 but there are 4 vertices");
}

TEST(ValidateMeshBadInput, DegenerateTriangle) {
  TriMesh bad = make_tetrahedron();
  bad.triangles[3] = {1, 2, 1};
  EXPECT_EQ(validate_error(bad, "bad"), "bad: triangle 3 is degenerate (vertices 1, 2, 1)");
}

TEST(ValidateMeshBadInput, LabelCountNotMatchingTriangles) {
  TriMesh bad = make_tetrahedron();
  bad.face_labels = {1, 1};
  EXPECT_EQ(validate_error(bad, "bad"), "bad: 2 face labels for 4 triangles");
}
