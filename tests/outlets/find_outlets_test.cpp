#include "outlets/find_outlets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "core/errors.h"
#include "core/shapes.h"
#include "core/topology.h"

namespace arbor {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

OutletResult run(const TriMesh& m, const OutletParams& p = {}) {
  return find_outlets(m, build_topology(m), p);
}

// Checks a tip of a z-aligned capsule tube x²+y² = r², 0 ≤ z ≤ L whose end is at z_end
// (0 or L): plane normal along the axis pointing out, point on the axis, between the
// tube's middle and the start of the end cap.
void expect_axial_tip(const Tip& t, double r, double L, bool top) {
  const Vec3 axis = top ? Vec3(0, 0, 1) : Vec3(0, 0, -1);
  EXPECT_LT(angle_deg(t.normal, axis), 5.0);
  EXPECT_LT(std::hypot(t.center.x(), t.center.y()), 0.2 * r);
  if (top) {
    EXPECT_GT(t.center.z(), 0.5 * L);
    EXPECT_LE(t.center.z(), L);
  } else {
    EXPECT_LT(t.center.z(), 0.5 * L);
    EXPECT_GE(t.center.z(), 0.0);
  }
  EXPECT_NEAR(t.radius, r, 0.1 * r);
  EXPECT_GE(t.min_angle_deg, 50.0);
  EXPECT_TRUE(std::is_sorted(t.triangles.begin(), t.triangles.end()));
}

TEST(FindOutlets, CapsuleHasTwoAxialTips) {
  const double r = 1.0, L = 8.0;
  const TriMesh m = make_capsule(r, L, 48);
  const OutletResult res = run(m);
  ASSERT_EQ(res.tips.size(), 2u);
  const Tip& top = res.tips[0].center.z() > res.tips[1].center.z() ? res.tips[0] : res.tips[1];
  const Tip& bottom = &top == &res.tips[0] ? res.tips[1] : res.tips[0];
  expect_axial_tip(top, r, L, true);
  expect_axial_tip(bottom, r, L, false);
  // the tip regions cover the caps: every vertex beyond the hemisphere start is in one
  std::vector<char> in_tip(m.triangles.size(), 0);
  for (const Tip& t : res.tips)
    for (int32_t f : t.triangles) in_tip[f] = 1;
  for (int32_t f = 0; f < m.num_triangles(); ++f) {
    double zmin = 1e300, zmax = -1e300;
    for (int32_t v : m.triangles[f])
      zmin = std::min(zmin, m.points[v].z()), zmax = std::max(zmax, m.points[v].z());
    if (zmin >= L || zmax <= 0) EXPECT_TRUE(in_tip[f]) << f;
    if (zmin > 0.25 * L && zmax < 0.75 * L) EXPECT_FALSE(in_tip[f]) << f;
  }
}

TEST(FindOutlets, FlatEndCapsuleHasTwoTips) {
  const double r = 1.0, L = 8.0;
  const TriMesh m = make_capsule_flat_end(r, L, 48);
  const OutletResult res = run(m);
  ASSERT_EQ(res.tips.size(), 2u);
  const Tip& top = res.tips[0].center.z() > res.tips[1].center.z() ? res.tips[0] : res.tips[1];
  const Tip& bottom = &top == &res.tips[0] ? res.tips[1] : res.tips[0];
  expect_axial_tip(top, r, L, true);
  expect_axial_tip(bottom, r, L, false);
  // the flat end's plane lies just inside the flat face
  EXPECT_GT(bottom.center.z(), 0.0);
  EXPECT_LT(bottom.center.z(), 0.5 * r);
}

TEST(FindOutlets, InwardOrientedInputIsFlippedWithAWarning) {
  const double r = 1.0, L = 8.0;
  TriMesh m = make_capsule(r, L, 40);
  for (Tri& f : m.triangles) std::swap(f[1], f[2]);
  const OutletResult res = run(m);
  ASSERT_EQ(res.tips.size(), 2u);
  ASSERT_EQ(res.warnings.size(), 1u);
  EXPECT_NE(res.warnings[0].find("flipped"), std::string::npos);
  const Tip& top = res.tips[0].center.z() > res.tips[1].center.z() ? res.tips[0] : res.tips[1];
  const Tip& bottom = &top == &res.tips[0] ? res.tips[1] : res.tips[0];
  expect_axial_tip(top, r, L, true);
  expect_axial_tip(bottom, r, L, false);
}

TEST(FindOutlets, SurfacesWithoutTipsThrowStageError) {
  EXPECT_THROW(run(make_icosphere(1.0, 4)), StageError);
  EXPECT_THROW(run(make_torus(3.0, 1.0, 120, 40)), StageError);
}

TEST(FindOutlets, BadInputThrowsInvalidInput) {
  // open tube
  const TriMesh open = make_open_cylinder(1.0, 4.0, 32, 32);
  try {
    run(open);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("open"), std::string::npos) << e.what();
  }
  const TriMesh cap = make_capsule(1.0, 4.0, 24);
  const Topology topo = build_topology(cap);
  // topology of another mesh
  EXPECT_THROW(find_outlets(cap, build_topology(make_icosphere(1.0, 1)), {}), InvalidInput);
  // bad parameters
  OutletParams p;
  p.growth_factor = 1.0;
  EXPECT_THROW(find_outlets(cap, topo, p), InvalidInput);
  p = OutletParams{};
  p.threads = -1;
  EXPECT_THROW(find_outlets(cap, topo, p), InvalidInput);
  // empty mesh / NaN coordinate
  EXPECT_THROW(find_outlets(TriMesh{}, Topology{}, {}), InvalidInput);
  TriMesh nan = cap;
  nan.points[3].x() = std::nan("");
  EXPECT_THROW(find_outlets(nan, topo, {}), InvalidInput);
}

// The same capsule with vertices and triangles shuffled (and triangles rotated).
TriMesh shuffled(const TriMesh& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<int32_t> perm(m.num_vertices());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);  // new index of old vertex
  TriMesh out;
  out.points.resize(m.points.size());
  for (int32_t v = 0; v < m.num_vertices(); ++v) out.points[perm[v]] = m.points[v];
  std::vector<int32_t> tperm(m.num_triangles());
  std::iota(tperm.begin(), tperm.end(), 0);
  std::shuffle(tperm.begin(), tperm.end(), rng);
  out.triangles.resize(m.triangles.size());
  for (int32_t t = 0; t < m.num_triangles(); ++t) {
    Tri f = {perm[m.triangles[t][0]], perm[m.triangles[t][1]], perm[m.triangles[t][2]]};
    for (int k = 0; k < static_cast<int>(rng() % 3); ++k) f = {f[1], f[2], f[0]};
    out.triangles[tperm[t]] = f;
  }
  return out;
}

void expect_same_tips(const OutletResult& a, const OutletResult& b, double tol) {
  ASSERT_EQ(a.tips.size(), b.tips.size());
  for (size_t i = 0; i < a.tips.size(); ++i) {
    EXPECT_LT((a.tips[i].center - b.tips[i].center).norm(), tol) << i;
    EXPECT_LT((a.tips[i].normal - b.tips[i].normal).norm(), tol) << i;
    EXPECT_NEAR(a.tips[i].radius, b.tips[i].radius, tol) << i;
    EXPECT_EQ(a.tips[i].triangles.size(), b.tips[i].triangles.size()) << i;
  }
}

TEST(FindOutlets, ShuffledInputGivesTheSameTips) {
  for (const TriMesh& m : {make_capsule(1.0, 8.0, 40), make_capsule_flat_end(1.0, 8.0, 40)}) {
    const OutletResult a = run(m);
    const TriMesh s = shuffled(m, 7);
    const OutletResult b = run(s);
    expect_same_tips(a, b, 1e-9);
    // with the canonical order the figures are even bit-identical
    for (size_t i = 0; i < a.tips.size() && i < b.tips.size(); ++i) {
      EXPECT_EQ(a.tips[i].center, b.tips[i].center);
      EXPECT_EQ(a.tips[i].normal, b.tips[i].normal);
    }
    // the same triangles, in the shuffled numbering
    for (size_t i = 0; i < a.tips.size() && i < b.tips.size(); ++i) {
      std::vector<Vec3> ca, cb;
      for (int32_t t : a.tips[i].triangles)
        ca.push_back(m.points[m.triangles[t][0]] + m.points[m.triangles[t][1]] +
                     m.points[m.triangles[t][2]]);
      for (int32_t t : b.tips[i].triangles)
        cb.push_back(s.points[s.triangles[t][0]] + s.points[s.triangles[t][1]] +
                     s.points[s.triangles[t][2]]);
      auto lex = [](const Vec3& p, const Vec3& q) {  // on a 1e-9 grid: sums carry round-off
        for (int k = 0; k < 3; ++k) {
          const long long a = std::llround(p[k] * 1e9), b = std::llround(q[k] * 1e9);
          if (a != b) return a < b;
        }
        return false;
      };
      std::sort(ca.begin(), ca.end(), lex);
      std::sort(cb.begin(), cb.end(), lex);
      ASSERT_EQ(ca.size(), cb.size());
      for (size_t k = 0; k < ca.size(); ++k)
        ASSERT_LT((ca[k] - cb[k]).norm(), 1e-12)
            << i << " " << k << " " << ca[k].transpose() << " / " << cb[k].transpose();
    }
  }
}

TEST(FindOutlets, OneOrTwoThreadsGiveIdenticalOutput) {
  const TriMesh m = shuffled(make_capsule(1.0, 8.0, 40), 3);
  OutletParams p1, p2;
  p1.threads = 1;
  p2.threads = 2;
  const OutletResult a = find_outlets(m, build_topology(m), p1);
  const OutletResult b = find_outlets(m, build_topology(m), p2);
  ASSERT_EQ(a.tips.size(), b.tips.size());
  for (size_t i = 0; i < a.tips.size(); ++i) {
    EXPECT_EQ(a.tips[i].center, b.tips[i].center);
    EXPECT_EQ(a.tips[i].normal, b.tips[i].normal);
    EXPECT_EQ(a.tips[i].radius, b.tips[i].radius);
    EXPECT_EQ(a.tips[i].min_angle_deg, b.tips[i].min_angle_deg);
    EXPECT_EQ(a.tips[i].triangles, b.tips[i].triangles);
    EXPECT_EQ(a.tips[i].seed_vertex, b.tips[i].seed_vertex);
  }
}

TEST(FindOutlets, WithoutCanonicalOrderStillTwoTips) {
  OutletParams p;
  p.canonical_order = false;
  const OutletResult res = run(make_capsule(1.0, 8.0, 40), p);
  ASSERT_EQ(res.tips.size(), 2u);
  for (const Tip& t : res.tips) EXPECT_LT(std::abs(std::abs(t.normal.z()) - 1.0), 1e-3);
}

// A coarse capsule (r = 1, 0 ≤ z ≤ 10, 12 vertices around) whose top end carries a bump like
// a voxel of label noise: the vertices within 30° of a direction 40° off its apex pushed out
// by 0.4 (a step, as a flipped voxel makes one). The bump is not taken for the tip: the top
// plane lies on the tube, orthogonal to it (measured z 9.61, radius 0.973, 3.6° off the
// axis). thin_ridged's bumps that were (OutletParams::wider_end_ratio) stand on ends
// narrower than their triangles and bent; AnatomyFamilies tests those.
TEST(FindOutlets, BumpOnACoarseEndLeavesItsPlaneOnTheTube) {
  TriMesh m = make_capsule(1.0, 10.0, 12);
  const Vec3 c(0, 0, 10), bump(std::sin(40 * M_PI / 180), 0, std::cos(40 * M_PI / 180));
  for (Vec3& p : m.points)
    if (p.z() > 10.0 && angle_deg(p - c, bump) < 30.0) p += 0.4 * (p - c).normalized();
  const OutletResult res = run(m);
  ASSERT_EQ(res.tips.size(), 2u);
  const Tip& top = res.tips[0].center.z() > res.tips[1].center.z() ? res.tips[0] : res.tips[1];
  EXPECT_NEAR(top.radius, 1.0, 0.1);
  EXPECT_LT(angle_deg(top.normal, Vec3::UnitZ()), 5.0);
  EXPECT_LT(std::hypot(top.center.x(), top.center.y()), 0.2);
  EXPECT_GT(top.center.z(), 5.0);
  EXPECT_LE(top.center.z(), 10.0);
}

// A capsule (r = 1, 0 ≤ z ≤ 10, 48 around) tapering over its last 1.5 to 0.4 of its radius,
// its end cap narrowed with it: a vessel narrowing to its end, as the CT's do. The narrow
// end's plane has no tube below it (its radius grows by 40 % one radius down) and its
// sections below widen, but they widen in line with it: the plane stays at the narrow end
// (OutletParams::wider_end_turn_deg; measured z 9.99, radius 0.404); with any turn
// accepted it moves down to the wide part (z 8.41, radius 0.998).
TEST(FindOutlets, TaperingEndKeepsItsNarrowPlane) {
  TriMesh m = make_capsule(1.0, 10.0, 48);
  const double z0 = 8.5, narrow = 0.4;
  for (Vec3& p : m.points) {
    const double t = std::clamp((p.z() - z0) / 1.5, 0.0, 1.0);
    const double f = 1.0 - (1.0 - narrow) * t;
    p.x() *= f, p.y() *= f;
    if (p.z() > 10.0) p.z() = 10.0 + narrow * (p.z() - 10.0);
  }
  auto top_radius = [](const OutletResult& res) {
    double z = -1e300, r = 0;
    for (const Tip& t : res.tips)
      if (t.center.z() > z) z = t.center.z(), r = t.radius;
    std::printf("[taper] top tip at z %.3f, radius %.3f\n", z, r);
    return r;
  };
  const OutletResult res = run(m);
  ASSERT_EQ(res.tips.size(), 2u);
  EXPECT_LT(top_radius(res), 0.7);
  OutletParams any_turn;
  any_turn.wider_end_turn_deg = 0;
  const OutletResult moved = run(m, any_turn);
  ASSERT_EQ(moved.tips.size(), 2u);
  EXPECT_GT(top_radius(moved), 0.8);
}

TEST(FindOutlets, ReorderCanonicalIsAPermutation) {
  const TriMesh m = shuffled(make_capsule(1.0, 3.0, 16), 11);
  std::vector<int32_t> vmap, tmap;
  const TriMesh r = reorder_canonical(m, &vmap, &tmap);
  ASSERT_EQ(r.points.size(), m.points.size());
  ASSERT_EQ(r.triangles.size(), m.triangles.size());
  for (int32_t v = 0; v < r.num_vertices(); ++v) EXPECT_EQ(r.points[v], m.points[vmap[v]]);
  for (int32_t t = 0; t < r.num_triangles(); ++t) {
    const Tri& f = m.triangles[tmap[t]];
    const Tri& g = r.triangles[t];
    // same vertices in the same cyclic order
    bool same = false;
    for (int k = 0; k < 3; ++k)
      same |= vmap[g[0]] == f[k] && vmap[g[1]] == f[(k + 1) % 3] && vmap[g[2]] == f[(k + 2) % 3];
    EXPECT_TRUE(same) << t;
  }
  // the same result for another shuffle of the same surface: bit-identical
  const TriMesh r2 = reorder_canonical(shuffled(make_capsule(1.0, 3.0, 16), 12), nullptr, nullptr);
  EXPECT_EQ(r.triangles, r2.triangles);
  EXPECT_EQ(r.points, r2.points);
}

}  // namespace
}  // namespace arbor
