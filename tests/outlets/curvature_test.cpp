#include "outlets/curvature.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/shapes.h"
#include "core/topology.h"

namespace arbor {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

struct SphereErr {
  double k_err = 0, n_err_deg = 0;
};

SphereErr sphere_errors(int level, double R) {
  const TriMesh m = make_icosphere(R, level, Vec3(1, 2, 3));
  const Topology topo = build_topology(m);
  const Curvatures c = compute_curvatures(m, topo);
  SphereErr e;
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    e.k_err = std::max(e.k_err, std::abs(c.k1[v] * R + 1));
    e.k_err = std::max(e.k_err, std::abs(c.k2[v] * R + 1));
    e.n_err_deg = std::max(e.n_err_deg, angle_deg(c.normals[v], m.points[v] - Vec3(1, 2, 3)));
  }
  return e;
}

TEST(Curvature, IcosphereIsUniformlyConvex) {
  const SphereErr e = sphere_errors(4, 2.0);
  EXPECT_LT(e.k_err, 0.01);
  EXPECT_LT(e.n_err_deg, 0.5);
}

TEST(Curvature, ErrorFallsWithRefinement) {
  const SphereErr e3 = sphere_errors(3, 1.0), e4 = sphere_errors(4, 1.0),
                  e5 = sphere_errors(5, 1.0);
  EXPECT_LT(e4.k_err, e3.k_err);
  EXPECT_LT(e5.k_err, e4.k_err);
  EXPECT_LT(e5.k_err, 0.5 * e3.k_err);
}

TEST(Curvature, CylinderAwayFromBorder) {
  const double r = 1.5;
  const TriMesh m = make_open_cylinder(r, 6.0, 64, 100);
  const Topology topo = build_topology(m);
  const Curvatures c = compute_curvatures(m, topo);
  int tested = 0;
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    const Vec3& p = m.points[v];
    // every vertex has a finite value, including the border
    ASSERT_TRUE(std::isfinite(c.k1[v]) && std::isfinite(c.k2[v]));
    ASSERT_NEAR(c.normals[v].norm(), 1.0, 1e-9);
    if (p.z() < 1.0 || p.z() > 5.0) continue;
    ++tested;
    EXPECT_NEAR(c.k1[v] * r, -1.0, 0.02) << v;
    EXPECT_NEAR(c.k2[v] * r, 0.0, 0.02) << v;
    EXPECT_LT(angle_deg(c.normals[v], Vec3(p.x(), p.y(), 0)), 0.5);
    // principal direction of the circumferential curvature is tangent to the circle
    EXPECT_LT(std::abs(c.d1[v].z()), 0.05);
    EXPECT_GT(std::abs(c.d2[v].z()), 0.99);
  }
  EXPECT_GT(tested, 1000);
}

TEST(Curvature, TorusEquators) {
  const double R = 3.0, r = 1.0;
  const TriMesh m = make_torus(R, r, 240, 80);
  const Topology topo = build_topology(m);
  const Curvatures c = compute_curvatures(m, topo);
  int outer = 0, inner = 0;
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    const Vec3& p = m.points[v];
    const double rho = std::hypot(p.x(), p.y());
    const Vec3 axis_pt = Vec3(p.x(), p.y(), 0) * (R / rho);
    EXPECT_LT(angle_deg(c.normals[v], p - axis_pt), 0.5);
    if (std::abs(p.z()) > 1e-9) continue;
    if (rho > R) {  // outer equator: −1/r around the tube, −1/(R + r) along it
      ++outer;
      EXPECT_NEAR(c.k1[v], -1.0 / r, 0.01 / r);
      EXPECT_NEAR(c.k2[v], -1.0 / (R + r), 0.01 / r);
    } else {  // inner equator: −1/r and +1/(R − r)
      ++inner;
      EXPECT_NEAR(c.k1[v], -1.0 / r, 0.01 / r);
      EXPECT_NEAR(c.k2[v], 1.0 / (R - r), 0.01 / r);
    }
  }
  EXPECT_EQ(outer, 240);
  EXPECT_EQ(inner, 240);
}

TEST(Curvature, SaddleCentre) {
  const double k = 0.5;
  const TriMesh m = make_saddle(1.0, 40, k);
  const Topology topo = build_topology(m);
  const Curvatures c = compute_curvatures(m, topo);
  const int32_t centre = 20 * 41 + 20;
  ASSERT_NEAR(m.points[centre].norm(), 0.0, 1e-12);
  EXPECT_NEAR(c.k1[centre], -k, 0.01 * k);
  EXPECT_NEAR(c.k2[centre], k, 0.01 * k);
  EXPECT_LT(angle_deg(c.normals[centre], Vec3::UnitZ()), 0.5);
  // the convex direction (k1 < 0) of z = k(x² − y²)/2 with upward normal is y
  EXPECT_GT(std::abs(c.d1[centre].y()), 0.99);
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    ASSERT_TRUE(std::isfinite(c.k1[v]));
    ASSERT_LE(c.k1[v], c.k2[v]);
  }
}

TEST(Curvature, SameResultWithOneOrTwoThreads) {
  const TriMesh m = make_torus(3.0, 1.0, 120, 40);
  const Topology topo = build_topology(m);
  const Curvatures a = compute_curvatures(m, topo, 1), b = compute_curvatures(m, topo, 2);
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    ASSERT_EQ(a.k1[v], b.k1[v]);
    ASSERT_EQ(a.k2[v], b.k2[v]);
    ASSERT_EQ(a.normals[v], b.normals[v]);
  }
}

}  // namespace
}  // namespace arbor
