#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/errors.h"
#include "core/geometry.h"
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
  for (int32_t t = 0; t < m.num_triangles(); ++t) EXPECT_NEAR(min_triangle_angle_deg(m, t), 60.0, 1e-9);
}

TEST(ValidateMesh, RejectsNaNEmptyAndBadIndices) {
  TriMesh m = make_tetrahedron();
  EXPECT_NO_THROW(validate_mesh(m, "tet"));
  TriMesh nan = m;
  nan.points[2].y() = std::nan("");
  try {
    validate_mesh(nan, "in.stl");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("in.stl: vertex 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(validate_mesh(TriMesh{}, "empty"), InvalidInput);
  TriMesh bad = m;
  bad.triangles[1][2] = 17;
  EXPECT_THROW(validate_mesh(bad, "bad"), InvalidInput);
}
