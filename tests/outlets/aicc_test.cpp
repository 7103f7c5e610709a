#include "outlets/aicc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/shapes.h"
#include "core/topology.h"

namespace arbor {
namespace {

TEST(Aicc, SphereCentreAndWeights) {
  const double R = 2.5;
  const Vec3 o(1, -2, 0.5);
  const TriMesh m = make_icosphere(R, 4, o);
  const Topology topo = build_topology(m);
  const Curvatures c = compute_curvatures(m, topo);
  const IccField f = compute_icc(m, c);
  double wsum = 0;
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    EXPECT_NEAR(f.irc[v], R, 0.01 * R);
    wsum += f.weight[v];
  }
  // Σ κ² a = area / R² = 4π on a sphere
  EXPECT_NEAR(wsum, 4 * M_PI, 0.02 * 4 * M_PI);
  std::vector<int32_t> all(m.num_vertices());
  std::iota(all.begin(), all.end(), 0);
  Vec3 a;
  ASSERT_TRUE(average_icc(m, c, f, all, nullptr, &a));
  EXPECT_LT((a - o).norm(), 1e-3 * R);
  // a patch (a cap around one vertex): the fit's O(h²) bias of the IRC no longer cancels
  // by symmetry, so the bound is the curvature accuracy (finer sphere)
  const TriMesh fine = make_icosphere(R, 5, o);
  const Topology fine_topo = build_topology(fine);
  const Curvatures fc = compute_curvatures(fine, fine_topo);
  const IccField ff = compute_icc(fine, fc);
  std::vector<int32_t> cap;
  for (int32_t v = 0; v < fine.num_vertices(); ++v)
    if ((fine.points[v] - fine.points[0]).norm() < 0.8 * R) cap.push_back(v);
  ASSERT_TRUE(average_icc(fine, fc, ff, cap, nullptr, &a));
  EXPECT_LT((a - o).norm(), 5e-3 * R);
  // with the previous centre inside, every vertex is visible: same result
  Vec3 b;
  ASSERT_TRUE(average_icc(fine, fc, ff, cap, &o, &b));
  EXPECT_LT((a - b).norm(), 1e-12);
}

TEST(Aicc, CylinderPatchLiesOnTheAxis) {
  const double r = 1.5;
  const TriMesh m = make_open_cylinder(r, 6.0, 64, 100);
  const Topology topo = build_topology(m);
  const Curvatures c = compute_curvatures(m, topo);
  const IccField f = compute_icc(m, c);
  std::vector<int32_t> band;
  for (int32_t v = 0; v < m.num_vertices(); ++v)
    if (m.points[v].z() > 2.5 && m.points[v].z() < 3.5) band.push_back(v);
  Vec3 a;
  ASSERT_TRUE(average_icc(m, c, f, band, nullptr, &a));
  EXPECT_LT(std::hypot(a.x(), a.y()), 1e-3 * r);
  EXPECT_NEAR(a.z(), 3.0, 0.05);
  // half of the band: the ICCs still lie on the axis
  std::vector<int32_t> half;
  for (int32_t v : band)
    if (m.points[v].x() > 0.1) half.push_back(v);
  ASSERT_TRUE(average_icc(m, c, f, half, nullptr, &a));
  EXPECT_LT(std::hypot(a.x(), a.y()), 0.02 * r);
}

TEST(Aicc, VisibilityDropsVerticesFacingThePreviousCentre) {
  const TriMesh m = make_capsule(1.0, 6.0, 32);
  const Topology topo = build_topology(m);
  const Curvatures c = compute_curvatures(m, topo);
  const IccField f = compute_icc(m, c);
  std::vector<int32_t> all(m.num_vertices());
  std::iota(all.begin(), all.end(), 0);
  const Vec3 far(0, 0, 20);  // beyond the top end: the top cap faces it
  std::vector<int32_t> visible;
  for (int32_t v : all)
    if (c.normals[v].dot(far - m.points[v]) < 0) visible.push_back(v);
  ASSERT_LT(visible.size(), all.size());
  Vec3 a, b, plain;
  ASSERT_TRUE(average_icc(m, c, f, all, &far, &a));
  ASSERT_TRUE(average_icc(m, c, f, visible, nullptr, &b));
  ASSERT_TRUE(average_icc(m, c, f, all, nullptr, &plain));
  EXPECT_LT((a - b).norm(), 1e-12);
  EXPECT_LT(a.z(), plain.z() - 0.1);  // the top cap no longer pulls the centre up
}

TEST(Aicc, NoWeightGivesFalse) {
  const TriMesh m = make_saddle(1.0, 10, 0.0);  // a flat square: no interior centre
  const Topology topo = build_topology(m);
  const Curvatures c = compute_curvatures(m, topo);
  const IccField f = compute_icc(m, c);
  std::vector<int32_t> all(m.num_vertices());
  std::iota(all.begin(), all.end(), 0);
  Vec3 a(7, 7, 7);
  EXPECT_FALSE(average_icc(m, c, f, all, nullptr, &a));
  EXPECT_EQ(a, Vec3(7, 7, 7));
}

}  // namespace
}  // namespace arbor
