#include "volume/quality.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "core/log.h"
#include "fixtures.h"
#include "volume_test_util.h"

namespace arbor {
namespace {

struct Quiet {
  Quiet() { set_verbosity(Verbosity::quiet); }
};
const Quiet quiet_logs;

const double kDeg = 180.0 / M_PI;

TEST(Quality, RegularTetrahedron) {
  const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
  double lo, hi;
  tet_dihedral_range_deg(a, b, c, d, lo, hi);
  EXPECT_NEAR(lo, std::acos(1.0 / 3.0) * kDeg, 1e-9);  // 70.5288°
  EXPECT_NEAR(hi, std::acos(1.0 / 3.0) * kDeg, 1e-9);
  EXPECT_NEAR(tet_radius_edge(a, b, c, d), std::sqrt(6.0) / 4.0, 1e-12);
}

TEST(Quality, CornerTetrahedron) {
  // Right-angled corner: 90° at the three axis edges, acos(1/√3) at the others;
  // circumradius √3/2 over shortest edge 1.
  const Vec3 o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  double lo, hi;
  tet_dihedral_range_deg(o, x, y, z, lo, hi);
  EXPECT_NEAR(lo, std::acos(1.0 / std::sqrt(3.0)) * kDeg, 1e-9);
  EXPECT_NEAR(hi, 90.0, 1e-9);
  EXPECT_NEAR(tet_radius_edge(o, x, y, z), std::sqrt(3.0) / 2.0, 1e-12);
  // Orientation does not matter.
  tet_dihedral_range_deg(o, y, x, z, lo, hi);
  EXPECT_NEAR(hi, 90.0, 1e-9);
}

TEST(Quality, FlatTetIsInfinitelyBad) {
  double lo, hi;
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(1, 1, 0);
  tet_dihedral_range_deg(a, b, c, d, lo, hi);
  // Four points in a plane: the dihedral angles collapse to 0 and open to 180 degrees.
  EXPECT_NEAR(lo, 0.0, 1e-9);
  EXPECT_NEAR(hi, 180.0, 1e-9);
  EXPECT_TRUE(std::isinf(tet_radius_edge(a, b, c, d)));
  // Lifted 0.001 off the plane it is a sliver: dihedral angles near 0 and 180 degrees
  // (0.057 and 179.92 measured), yet its radius-edge ratio stays that of the square's
  // circle (sqrt(1/2)): only the dihedral angles see a sliver.
  const Vec3 e(1, 1, 1e-3);
  tet_dihedral_range_deg(a, b, c, e, lo, hi);
  EXPECT_LT(lo, 0.1);
  EXPECT_GT(hi, 179.9);
  EXPECT_NEAR(tet_radius_edge(a, b, c, e), std::sqrt(0.5), 1e-6);
}

// A unit cube cut into the six Kuhn tets around its diagonal, with its 12 boundary faces.
TetMesh kuhn_cube() {
  TetMesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) m.points.push_back(Vec3(i, j, k));
  auto id = [](int i, int j, int k) { return i + 2 * j + 4 * k; };
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    int c[3] = {0, 0, 0};
    std::array<int32_t, 4> t;
    t[0] = id(0, 0, 0);
    for (int s = 0; s < 3; ++s) {
      c[p[s]] = 1;
      t[s + 1] = id(c[0], c[1], c[2]);
    }
    const double v =
        (m.points[t[1]] - m.points[t[0]])
            .dot((m.points[t[2]] - m.points[t[0]]).cross(m.points[t[3]] - m.points[t[0]]));
    if (v < 0) std::swap(t[2], t[3]);
    m.tets.push_back(t);
  }
  // Boundary: faces used by one tet, labelled 2 on x = 0, 1 elsewhere.
  for (size_t t = 0; t < m.tets.size(); ++t)
    for (int i = 0; i < 4; ++i) {
      Tri f{m.tets[t][(i + 1) % 4], m.tets[t][(i + 2) % 4], m.tets[t][(i + 3) % 4]};
      // A face is on the boundary when all its corners share a coordinate value 0 or 1.
      bool on = false;
      for (int ax = 0; ax < 3; ++ax)
        for (double v : {0.0, 1.0}) {
          bool all = true;
          for (int32_t q : f) all = all && m.points[q][ax] == v;
          on = on || all;
        }
      if (!on) continue;
      bool x0 = true;
      for (int32_t q : f) x0 = x0 && m.points[q].x() == 0;
      m.boundary_faces.push_back(f);
      m.boundary_labels.push_back(x0 ? 2 : 1);
      m.boundary_face_tet.push_back(static_cast<int32_t>(t));
    }
  return m;
}

// OpenFOAM's boundaryFaceSkewness: a tet on a small base face (legs 0.1 at z = 0) whose
// apex leans 2 sideways at height 4. The base's skewness is the owner centroid's lateral
// offset from the face centre, |sv| = |(s/3 − (s + x0)/4, s/12)|, over 0.4 times its height
// above the face (H/4): the base is too small to set the normalising distance. The
// internal faces' floor, 0.2 |d|, would give twice this (2.459); checkMesh's 3.33 on the
// capped coarse phantom was reported as 6.67 so. The long side faces are far less skewed.
TEST(Quality, BoundaryFaceSkewnessIsOpenFoams) {
  const double s = 0.1, x0 = 2.0, h = 4.0;
  TetMesh m;
  m.points = {Vec3(0, 0, 0), Vec3(s, 0, 0), Vec3(0, s, 0), Vec3(x0, 0, h)};
  m.tets = {{0, 1, 2, 3}};
  ASSERT_GT(tet_volume(m, 0), 0);
  for (int i = 0; i < 4; ++i) {
    m.boundary_faces.push_back({(i + 1) % 4, (i + 2) % 4, (i + 3) % 4});
    m.boundary_labels.push_back(1);
    m.boundary_face_tet.push_back(0);
  }
  const MeshQuality q = mesh_quality(m, TriMesh{});
  const double sv = std::hypot(s / 3 - (s + x0) / 4, s / 12);
  EXPECT_NEAR(q.max_skewness, sv / (0.4 * h / 4), 1e-12);  // 1.2294
  EXPECT_EQ(q.max_non_orthogonality_deg, 0.0);             // no internal face
}

TEST(Quality, KuhnCube) {
  const TetMesh m = kuhn_cube();
  ASSERT_EQ(m.boundary_faces.size(), 12u);
  const TriMesh box = test::make_labelled_box(1, 1, 1, 1, 1, 1);
  const MeshQuality q = mesh_quality(m, box);
  EXPECT_EQ(q.tets, 6);
  EXPECT_EQ(q.points, 8);
  EXPECT_NEAR(q.volume, 1.0, 1e-12);
  EXPECT_NEAR(q.surface_volume, 1.0, 1e-12);
  // Kuhn tets: dihedral angles 45°, 60° and 90°; circumradius √3/2, shortest edge 1.
  EXPECT_NEAR(q.min_dihedral_deg, 45.0, 1e-9);
  EXPECT_NEAR(q.median_dihedral_deg, 45.0, 1e-9);
  EXPECT_NEAR(q.max_dihedral_deg, 90.0, 1e-9);
  ASSERT_EQ(q.radius_edge_percentiles.size(), 5u);
  for (double r : q.radius_edge_percentiles) EXPECT_NEAR(r, std::sqrt(3.0) / 2.0, 1e-12);
  ASSERT_EQ(q.per_id.size(), 2u);
  EXPECT_EQ(q.per_id[0].id, 1);
  EXPECT_EQ(q.per_id[0].faces, 10);
  EXPECT_NEAR(q.per_id[0].area, 5.0, 1e-12);
  EXPECT_EQ(q.per_id[1].id, 2);
  EXPECT_EQ(q.per_id[1].faces, 2);
  EXPECT_NEAR(q.per_id[1].area, 1.0, 1e-12);

  const nlohmann::json j = quality_json(q);
  EXPECT_EQ(j.at("format"), "arbormesh.mesh-quality/1");
  EXPECT_EQ(j.at("tets").get<int64_t>(), 6);
  EXPECT_NEAR(j.at("radius_edge").at("p99.9").get<double>(), std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NEAR(j.at("radius_edge").at("max").get<double>(), std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NEAR(j.at("volume_relative_difference").get<double>(), 0.0, 1e-12);
  ASSERT_EQ(j.at("surfaces").size(), 2u);
  EXPECT_EQ(j.at("surfaces")[1].at("id").get<int>(), 2);
  EXPECT_EQ(j.at("surfaces")[1].at("faces").get<int>(), 2);
}

TEST(Quality, PercentilesAreNearestRank) {
  // 1000 tets: one bad sliver-like tet among regular ones changes only the max.
  TetMesh m;
  const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 off(3.0 * i, 0, 0);
    const int32_t base = static_cast<int32_t>(m.points.size());
    m.points.insert(m.points.end(), {a + off, b + off, c + off,
                                     i == 0 ? Vec3(d + off + Vec3(0, 0, 5)) : Vec3(d + off)});
    std::array<int32_t, 4> t{base, base + 1, base + 2, base + 3};
    m.tets.push_back(t);
  }
  const MeshQuality q = mesh_quality(m, TriMesh{});
  const double reg = std::sqrt(6.0) / 4.0;
  EXPECT_NEAR(q.radius_edge_percentiles[0], reg, 1e-12);
  EXPECT_NEAR(q.radius_edge_percentiles[3], reg, 1e-12);  // 99.9 %: rank 999 of 1000
  EXPECT_GT(q.radius_edge_percentiles[4], reg + 0.1);     // the stretched one
  EXPECT_EQ(q.surface_volume, 0.0);
}

TEST(Quality, SameFiguresForAnyThreadCount) {
  const TetMesh& m = test::small_cylinder_mesh();
  const TriMesh s = test::make_capped_cylinder(1.0, 2.0, 16, 6);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const nlohmann::json one = quality_json(mesh_quality(m, s));
  omp_set_num_threads(2);
  const nlohmann::json two = quality_json(mesh_quality(m, s));
  omp_set_num_threads(saved);
  // dump(): every double printed to round-trip, so equal text is equal numbers.
  EXPECT_EQ(one.dump(), two.dump());
  EXPECT_GT(one.at("tets").get<int64_t>(), 100);
  EXPECT_GT(one.at("openfoam").at("max_skewness").get<double>(), 0.0);
  EXPECT_GT(one.at("openfoam").at("max_non_orthogonality_deg").get<double>(), 0.0);
}

}  // namespace
}  // namespace arbor
