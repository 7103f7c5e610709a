// Tests of order_and_label: ids by decreasing area, ties by centre, stable under
// reordering of the input, inlet choice, and the measured figures.
#include "outlets/label_outlets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/errors.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "outlets/truncate_and_cap.h"

namespace arbor {
namespace {

constexpr double kR = 1.0, kL = 10.0;

// z of the ring of make_capsule(kR, kL, n) nearest `target`: a cut there has the regular
// n-gon of the ring as its rim.
double ring_z(double target, int n) {
  const TriMesh caps = make_capsule(kR, kL, n);
  double best = 1e300;
  for (const Vec3& p : caps.points)
    if (std::abs(p.z() - target) < std::abs(best - target)) best = p.z();
  return best;
}

CutPlane plane_at(double z, double tilt_deg, bool up) {
  const double a = tilt_deg * M_PI / 180.0;
  Vec3 n(std::sin(a), 0.0, std::cos(a));
  if (!up) n = -n;
  return CutPlane{Vec3(0, 0, z), n, kR};
}

// The same surface with vertices and triangles permuted (and triangle corners rotated).
TriMesh shuffled(const TriMesh& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<int32_t> perm(m.points.size());
  for (size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int32_t>(i);
  std::shuffle(perm.begin(), perm.end(), rng);
  TriMesh out;
  out.points.resize(m.points.size());
  for (size_t v = 0; v < perm.size(); ++v) out.points[perm[v]] = m.points[v];
  std::vector<int32_t> order(m.triangles.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int32_t>(i);
  std::shuffle(order.begin(), order.end(), rng);
  for (int32_t t : order) {
    const Tri& f = m.triangles[t];
    const int r = static_cast<int>(rng() % 3);
    out.triangles.push_back({perm[f[r]], perm[f[(r + 1) % 3]], perm[f[(r + 2) % 3]]});
  }
  return out;
}

std::vector<OutletInfo> outlets_of(const TriMesh& surface, const std::vector<CutPlane>& cuts,
                                   std::optional<Vec3> inlet = std::nullopt) {
  return truncate_and_cap(surface, build_topology(surface), cuts, inlet).outlets;
}

TEST(OrderAndLabel, DecreasingAreaStableUnderShuffling) {
  const TriMesh caps = make_capsule(kR, kL, 48);
  // Three cap sizes: orthogonal (π), 25° (π/cos25), 45° (π/cos45) — on a long capsule cut
  // at both ends and once more on a second capsule alongside.
  TriMesh two = caps;
  const int32_t off = two.num_vertices();
  for (const Vec3& p : caps.points) two.points.push_back(p + Vec3(5, 0, 0));
  for (const Tri& f : caps.triangles) two.triangles.push_back({f[0] + off, f[1] + off, f[2] + off});
  std::vector<CutPlane> cuts = {
      plane_at(2.0, 0.0, false), plane_at(8.0, 25.0, true),
      CutPlane{Vec3(5, 0, 8), Vec3(std::sin(M_PI / 4), 0, std::cos(M_PI / 4)), kR}};
  const std::vector<OutletInfo> ref = outlets_of(two, cuts);
  ASSERT_EQ(ref.size(), 3u);
  EXPECT_NEAR(ref[0].center.x(), 5.0, 1e-3);  // 45°: the largest
  EXPECT_NEAR(ref[1].center.x(), 0.0, 1e-3);
  EXPECT_NEAR(ref[1].center.z(), 8.0, 1e-3);  // 25°
  EXPECT_NEAR(ref[2].center.z(), 2.0, 1e-9);  // orthogonal: the smallest
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(ref[i].id, static_cast<int32_t>(i) + 2);
  EXPECT_GT(ref[0].area, ref[1].area);
  EXPECT_GT(ref[1].area, ref[2].area);
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<OutletInfo> s = outlets_of(shuffled(two, seed), cuts);
    ASSERT_EQ(s.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(s[i].id, ref[i].id);
      EXPECT_LT((s[i].center - ref[i].center).norm(), 1e-9) << "seed " << seed << " outlet " << i;
      EXPECT_NEAR(s[i].area, ref[i].area, 1e-9);
    }
  }
}

TEST(OrderAndLabel, EqualAreasOrderedByCentre) {
  const TriMesh caps = make_capsule(kR, kL, 48);
  const double z2 = ring_z(2.0, 48), z8 = ring_z(8.0, 48);
  const std::vector<CutPlane> cuts = {plane_at(z8, 0.0, true), plane_at(z2, 0.0, false)};
  for (unsigned seed : {0u, 7u, 11u}) {
    const TriMesh m = seed == 0 ? caps : shuffled(caps, seed);
    const std::vector<OutletInfo> o = outlets_of(m, cuts);
    ASSERT_EQ(o.size(), 2u);
    // Areas equal to rounding: the lower centre (z = 2) comes first.
    EXPECT_NEAR(o[0].area, o[1].area, 1e-9 * o[0].area);
    EXPECT_NEAR(o[0].center.z(), z2, 1e-9) << "seed " << seed;
    EXPECT_NEAR(o[1].center.z(), z8, 1e-9) << "seed " << seed;
    EXPECT_EQ(o[0].role, "inlet");
  }
}

TEST(OrderAndLabel, FiguresOfACap) {
  const TriMesh caps = make_capsule(kR, kL, 64);
  const std::vector<OutletInfo> o = outlets_of(
      caps, {plane_at(ring_z(2.0, 64), 0.0, false), plane_at(ring_z(8.0, 64), 0.0, true)});
  ASSERT_EQ(o.size(), 2u);
  const double n = 64, polygon_area = 0.5 * n * std::sin(2 * M_PI / n),
               polygon_perimeter = 2 * n * std::sin(M_PI / n);
  for (const OutletInfo& x : o) {
    EXPECT_NEAR(x.area, polygon_area, 1e-9);
    EXPECT_NEAR(x.perimeter, polygon_perimeter, 1e-9);
    EXPECT_NEAR(x.radius, std::sqrt(polygon_area / M_PI), 1e-12);
    EXPECT_NEAR(std::hypot(x.center.x(), x.center.y()), 0.0, 1e-9);
    EXPECT_NEAR(std::abs(x.normal.z()), 1.0, 1e-12);
    EXPECT_GT(x.normal.z() * (x.center.z() - 5.0), 0.0);  // outward
  }
}

TEST(OrderAndLabel, InletNearestPoint) {
  const TriMesh caps = make_capsule(kR, kL, 32);
  const std::vector<CutPlane> cuts = {plane_at(2.0, 0.0, false), plane_at(8.0, 30.0, true)};
  const auto a = outlets_of(caps, cuts);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].role, "inlet");  // default: the largest (the 30° cap)
  const auto b = outlets_of(caps, cuts, Vec3(0, 0, 1));
  EXPECT_EQ(b[0].role, "outlet");
  EXPECT_EQ(b[1].role, "inlet");
  EXPECT_NEAR(b[1].center.z(), 2.0, 1e-9);
}

TEST(OrderAndLabel, RelabelsWallAndCaps) {
  TriMesh m = make_tetrahedron();
  m.face_labels = {9, -4, 9, 3};
  const auto o = order_and_label(m, {-4, 3});
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(m.face_labels[0], 1);
  EXPECT_EQ(m.face_labels[2], 1);
  EXPECT_TRUE((m.face_labels[1] == 2 && m.face_labels[3] == 3) ||
              (m.face_labels[1] == 3 && m.face_labels[3] == 2));
}

TEST(OrderAndLabel, BadInput) {
  TriMesh m = make_tetrahedron();
  EXPECT_THROW(order_and_label(m, {2}), InvalidInput);  // no labels
  m.face_labels = {1, 2, 2, 3};
  EXPECT_THROW(order_and_label(m, {1}), InvalidInput);     // the wall label
  EXPECT_THROW(order_and_label(m, {2, 2}), InvalidInput);  // duplicate
  EXPECT_THROW(order_and_label(m, {7}), InvalidInput);     // names no triangle
}

}  // namespace
}  // namespace arbor
