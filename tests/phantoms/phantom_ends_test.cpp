// Ends like real anatomy (issue 11): stubs, flat / flared / bulbous cut ends, the root end,
// and anisotropic voxels.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/errors.h"
#include "phantoms/phantom.h"
#include "workflows/phantom_families.h"

using namespace arbor;
using Vec = Eigen::Vector3d;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::map<std::string, int> kinds(const PhantomTree& t) {
  std::map<std::string, int> k;
  for (const PhantomTip& tip : t.tips) ++k[tip.kind];
  return k;
}

Vec perpendicular(const Vec& v) {
  const Vec t = std::abs(v.x()) < 0.9 ? Vec::UnitX() : Vec::UnitY();
  return (t - v * v.dot(t)).normalized();
}

// The leaf segment whose outer end is tip k (tips after the root are the leaves in
// segment order).
std::vector<int32_t> leaf_segments(const PhantomTree& t) {
  std::vector<int> children(t.segments.size(), 0);
  for (const auto& s : t.segments)
    if (s.parent >= 0) ++children[s.parent];
  std::vector<int32_t> leaves;
  for (size_t i = 1; i < t.segments.size(); ++i)
    if (children[i] == 0) leaves.push_back(static_cast<int32_t>(i));
  return leaves;
}

int64_t count(const MaskImage& m) {
  int64_t c = 0;
  for (uint8_t v : m.voxels) c += v;
  return c;
}

}  // namespace

TEST(PhantomEnds, StubsLieOneToThreeRadiiBeyondTheirBase) {
  int64_t total = 0, tapered = 0;
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const PhantomParams p = stub_family(seed);
    const PhantomTree t = make_phantom_tree(p);
    const std::vector<int32_t> leaves = leaf_segments(t);
    ASSERT_EQ(leaves.size() + 1, t.tips.size());
    int stubs = 0;
    double lo = 1e9, hi = 0;
    for (size_t k = 1; k < t.tips.size(); ++k) {
      const PhantomTip& tip = t.tips[k];
      const PhantomSegment& s = t.segments[leaves[k - 1]];
      // Every tip, stub or not: on the surface, just outside beyond it, base inside.
      EXPECT_NEAR(t.signed_distance(tip.end), 0.0, 1e-9) << "seed " << seed << " tip " << k;
      EXPECT_GT(t.signed_distance(tip.end + 0.05 * tip.radius * tip.axis), 0.0);
      EXPECT_LT(t.signed_distance(tip.base), -0.5 * tip.radius);
      if (tip.kind != "stub" && tip.kind != "tapered_stub") continue;
      ++stubs;
      EXPECT_FALSE(tip.flat);
      const double ratio = (tip.end - tip.base).norm() / tip.radius;
      lo = std::min(lo, ratio), hi = std::max(hi, ratio);
      EXPECT_GE(ratio, p.stub_min_radii - 1e-9) << "seed " << seed << " tip " << k;
      EXPECT_LE(ratio, p.stub_max_radii + 1e-9) << "seed " << seed << " tip " << k;
      EXPECT_NEAR(tip.radius, s.radius_end, 1e-12);
      if (tip.kind == "tapered_stub") {
        ++tapered;
        EXPECT_LT(s.radius_end, s.radius_start);
        EXPECT_GE(s.radius_end, p.stub_taper * s.radius_start - 1e-12);
      } else {
        EXPECT_EQ(s.radius_end, s.radius_start);
      }
    }
    std::printf("  stub_family(%u): %zu tips, %d stubs, |apex - base| / r in [%.3f, %.3f]\n", seed,
                t.tips.size(), stubs, lo, hi);
    EXPECT_GE(stubs, 50) << "seed " << seed;
    total += stubs;
  }
  // About half of them tapered (stub_taper_share 0.5).
  EXPECT_GT(tapered, total / 3);
  EXPECT_LT(tapered, 2 * total / 3);
}

TEST(PhantomEnds, StubsOnlyShortenTheLeaves) {
  PhantomParams p = stub_family(2);
  const PhantomTree with = make_phantom_tree(p);
  p.stub_share = 0;
  const PhantomTree without = make_phantom_tree(p);
  ASSERT_EQ(with.segments.size(), without.segments.size());
  EXPECT_EQ(with.blend_radius, without.blend_radius);
  for (size_t i = 0; i < with.segments.size(); ++i) {
    const PhantomSegment& a = with.segments[i];
    const PhantomSegment& b = without.segments[i];
    ASSERT_LE(a.axis.size(), b.axis.size());
    EXPECT_EQ(a.axis.front(), b.axis.front());
    EXPECT_LE(a.radius_end, b.radius_end);
    // The stub's axis runs along the leaf's: every point of it lies on the full polyline.
    for (const Vec& q : a.axis) {
      double d = 1e300;
      for (size_t j = 0; j + 1 < b.axis.size(); ++j) {
        const Vec ab = b.axis[j + 1] - b.axis[j];
        const double f = std::clamp((q - b.axis[j]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        d = std::min(d, (q - b.axis[j] - f * ab).norm());
      }
      EXPECT_LT(d, 1e-9) << "segment " << i;
    }
  }
}

TEST(PhantomEnds, FlatTubeHasExactDistanceVolumeAndBounds) {
  // A straight tube r = 1 from z = 0 to z = 6, both ends cut.
  PhantomTree t;
  PhantomSegment s;
  s.axis = {Vec(0, 0, 0), Vec(0, 0, 6)};
  s.radius_start = s.radius_end = 1.0;
  s.flat_start = s.flat_end = true;
  t.segments.push_back(s);
  t.blend_radius = 0.2;
  EXPECT_EQ(t.signed_distance(Vec(0, 0, 6)), 0.0);             // centre of the face
  EXPECT_NEAR(t.signed_distance(Vec(0, 0, 6.3)), 0.3, 1e-12);  // beyond it, the plane's distance
  EXPECT_NEAR(t.signed_distance(Vec(0, 0, -0.2)), 0.2, 1e-12);
  EXPECT_NEAR(t.signed_distance(Vec(0, 0, 5.9)), -0.1,
              1e-12);  // inside, the nearer of face and wall
  EXPECT_NEAR(t.signed_distance(Vec(0.5, 0, 3)), -0.5, 1e-12);
  EXPECT_GT(t.signed_distance(Vec(0.99, 0, 6.01)), 0.0);  // just past the rim
  const BoundingBox b = t.bounds();
  EXPECT_NEAR(b.min.z(), 0.0, 1e-9);
  EXPECT_NEAR(b.max.z(), 6.0, 1e-9);
  EXPECT_NEAR(b.max.x(), 1.0, 1e-6);
  EXPECT_NEAR(b.min.y(), -1.0, 1e-6);
  const double exact = kPi * 1.0 * 6.0;
  const double v = phantom_volume(t, 1.0 / 20.0);
  std::printf("  flat tube volume %.5f vs pi r^2 L = %.5f (rel. error %.2e)\n", v, exact,
              v / exact - 1.0);
  EXPECT_NEAR(v / exact, 1.0, 0.002);
  // The mask and the SDF honour the cut too: no voxel beyond the faces (the grid shifted
  // off the tube's axis, where a radius of 10 voxels would put voxel centres on the wall).
  ImageGeometry g = phantom_geometry(t, 0.1, 2);
  g.origin += Vec(0.037, 0.021, 0.0);
  // The box ends at the faces plus the padding, the faces halfway between voxel centres.
  EXPECT_NEAR(g.origin.z(), -0.25, 1e-9);
  EXPECT_NEAR(g.origin.x(), -1.2 + 0.037, 1e-9);
  EXPECT_NEAR(g.origin.z() + (g.size[2] - 1) * 0.1, 6.15, 1e-9);
  const MaskImage m = rasterize_mask(t, g);
  const GrayImage f = signed_distance_field(t, g);
  for (int64_t k = 0; k < g.size[2]; ++k)
    for (int64_t j = 0; j < g.size[1]; ++j)
      for (int64_t i = 0; i < g.size[0]; ++i) {
        const Vec q = g.to_world(Vec(double(i), double(j), double(k)));
        if (q.z() < -1e-9 || q.z() > 6 + 1e-9) {
          ASSERT_EQ(m.at(i, j, k), 0) << q.transpose();
          ASSERT_GT(f.at(i, j, k), 0.0f);
        }
      }
  const double mv = count(m) * g.voxel_volume();
  std::printf("  flat tube mask %.4f mm3 (%.3f %%)\n", mv, 100 * (mv / exact - 1));
  EXPECT_NEAR(mv / exact, 1.0, 0.01);
}

TEST(PhantomEnds, FlatFlaredAndBulbousFacesAsStated) {
  std::map<std::string, int> total;
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const PhantomParams p = flared_family(seed);
    const PhantomTree t = make_phantom_tree(p);
    const std::vector<int32_t> leaves = leaf_segments(t);
    int flat = 0;
    for (size_t k = 0; k < t.tips.size(); ++k) {
      const PhantomTip& tip = t.tips[k];
      ++total[tip.kind];
      if (!tip.flat) continue;
      ++flat;
      const PhantomSegment& s = k == 0 ? t.segments[0] : t.segments[leaves[k - 1]];
      const double r = k == 0 ? s.radius_end : s.radii.front();  // the tube's radius before the end
      // The face: SDF 0 at its centre, positive just beyond, negative just behind.
      EXPECT_NEAR(t.signed_distance(tip.end), 0.0, 1e-12) << "seed " << seed << " tip " << k;
      EXPECT_GT(t.signed_distance(tip.end + 1e-3 * r * tip.axis), 0.0);
      EXPECT_LT(t.signed_distance(tip.end - 1e-3 * r * tip.axis), 0.0);
      // Its radius: inside just within it, outside just beyond, in the face plane.
      const Vec e = perpendicular(tip.axis);
      const Vec in = tip.end + (tip.radius - 1e-3 * r) * e - 1e-6 * tip.axis;
      const Vec out = tip.end + (tip.radius + 1e-3 * r) * e - 1e-6 * tip.axis;
      EXPECT_LT(t.signed_distance(in), 0.0) << "seed " << seed << " tip " << k;
      EXPECT_GT(t.signed_distance(out), 0.0) << "seed " << seed << " tip " << k;
      double rmax = 0;
      for (double q : s.radii) rmax = std::max(rmax, q);
      if (tip.kind == "flat") EXPECT_NEAR(tip.radius, r, 1e-9 * r);
      if (tip.kind == "flared") {
        EXPECT_NEAR(tip.radius, p.flare_ratio * r, 1e-9 * r);
        EXPECT_NEAR(rmax, p.flare_ratio * r, 1e-12);
      }
      if (tip.kind == "bulbous") {
        EXPECT_NEAR(rmax, p.bulb_ratio * r, 1e-9 * r);  // the sinus
        EXPECT_GT(tip.radius, 1.25 * r - 1e-9);         // back to about 1.25 r at the face
        EXPECT_LT(tip.radius, 1.3 * r);
      }
      // The base is where the tube leaves its junction, a correct cut lies between.
      EXPECT_LT(t.signed_distance(tip.base), -0.5 * r);
      EXPECT_GT((tip.end - tip.base).dot(tip.axis), r);
    }
    EXPECT_EQ(t.tips[0].kind, "bulbous") << "seed " << seed;
    EXPECT_GE(flat, 50) << "seed " << seed;
    std::printf("  flared_family(%u): %zu tips, %d flat ends\n", seed, t.tips.size(), flat);
  }
  // The shapes come a third each by the seed (a flared or bulbous end without room is plain).
  EXPECT_GT(total["flared"], 40);
  EXPECT_GT(total["bulbous"], 40);
  EXPECT_GT(total["flat"], 40);
}

TEST(PhantomEnds, LoneTubeAndRootEnds) {
  PhantomParams p;
  p.generations = 0;
  p.root_radius = 1.0;
  p.flat_end_share = 1.0;
  p.root_end = PhantomEnd::flat;
  const PhantomTree t = make_phantom_tree(p);
  ASSERT_EQ(t.tips.size(), 2u);
  EXPECT_EQ(t.tips[0].kind, "flat");
  EXPECT_TRUE(t.tips[0].flat);
  EXPECT_TRUE(t.tips[1].flat);
  EXPECT_EQ(t.tips[0].end, Vec(0, 0, 0));
  EXPECT_EQ(t.tips[0].axis, Vec(0, 0, 1));
  EXPECT_NEAR(t.tips[0].radius, 1.0, 1e-12);
  // Both cuts flat: the tube is 7 long (the hemispheres are gone), a cylinder.
  EXPECT_NEAR((t.tips[1].end - t.tips[0].end).norm(), 7.0, 1e-9);
  EXPECT_NEAR(phantom_volume(t, 0.05) / (kPi * 7.0), 1.0, 0.003);
  for (PhantomEnd e : {PhantomEnd::flared, PhantomEnd::bulbous}) {
    PhantomParams q;
    q.generations = 3;
    q.root_end = e;
    const PhantomTree u = make_phantom_tree(q);
    EXPECT_EQ(u.tips[0].kind, phantom_end_name(e));
    EXPECT_TRUE(u.tips[0].flat);
    EXPECT_EQ(u.tips[0].end, Vec(0, 0, 0));
    EXPECT_NEAR(u.tips[0].radius, e == PhantomEnd::flared ? 1.6 * 2.0 : 2.5619,
                e == PhantomEnd::flared ? 1e-9 : 1e-3);
    // The leaves are the same as with a round root (the root end changes nothing else).
    const PhantomTree round = make_phantom_tree(PhantomParams{q.seed, q.generations});
    ASSERT_EQ(u.tips.size(), round.tips.size());
    for (size_t k = 1; k < u.tips.size(); ++k) EXPECT_EQ(u.tips[k].end, round.tips[k].end);
  }
  EXPECT_EQ(parse_phantom_end("bulbous"), PhantomEnd::bulbous);
  try {
    parse_phantom_end("square", "--root-end");
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "--root-end: 'square' is not an end shape (round, flat, flared or bulbous)");
  }
}

TEST(PhantomEnds, TruthJsonNamesTheKinds) {
  PhantomParams p = stub_family(1);
  p.generations = 3;
  p.stub_share = 0.5;
  p.flat_end_share = 0.5;
  const PhantomTree t = make_phantom_tree(p);
  const nlohmann::json j = phantom_truth_json(t);
  ASSERT_EQ(j["tips"].size(), t.tips.size());
  for (size_t k = 0; k < t.tips.size(); ++k) {
    EXPECT_EQ(j["tips"][k]["kind"], t.tips[k].kind);
    EXPECT_EQ(j["tips"][k]["flat"], t.tips[k].flat);
  }
  const auto kk = kinds(t);
  EXPECT_GT(kk.count("stub") + kk.count("tapered_stub"), 0u);
  EXPECT_GT(kk.count("flat") + kk.count("flared") + kk.count("bulbous"), 0u);
}

TEST(PhantomEnds, AnisotropicVoxels) {
  PhantomParams p;
  p.generations = 3;
  p.curvature = 0.4;
  const PhantomTree t = make_phantom_tree(p);
  const Vec spacing(0.2, 0.25, 0.35);
  const ImageGeometry g = phantom_geometry(t, spacing, 3);
  EXPECT_EQ(g.spacing, spacing);
  const BoundingBox b = t.bounds();
  for (int a = 0; a < 3; ++a) {
    // Padding of 3 voxels of that axis on each side, the grid covering the box.
    EXPECT_NEAR(g.origin[a], b.min[a] - 3 * spacing[a], 1e-9);
    const double last = g.origin[a] + (g.size[a] - 1) * spacing[a];
    EXPECT_GE(last, b.max[a] + 3 * spacing[a] - spacing[a] - 1e-9);
    EXPECT_LE(last, b.max[a] + 3 * spacing[a] + 1e-9);
  }
  const MaskImage m = rasterize_mask(t, g);
  const double vol = phantom_volume(t, 0.1);
  const double mv = count(m) * g.voxel_volume();
  std::printf("  anisotropic mask %.2f mm3 vs %.2f mm3 (%.3f %%)\n", mv, vol, 100 * (mv / vol - 1));
  EXPECT_NEAR(mv / vol, 1.0, 0.03);
  // The scalar overload is the vector one with equal spacings.
  const ImageGeometry g1 = phantom_geometry(t, 0.3), g3 = phantom_geometry(t, Vec(0.3, 0.3, 0.3));
  EXPECT_EQ(g1.size, g3.size);
  EXPECT_EQ(g1.origin, g3.origin);
  // phantom_spacing: the per-axis size wins when it is set.
  EXPECT_EQ(phantom_spacing(p), Vec::Constant(0.25));
  p.spacing_xyz = spacing;
  EXPECT_EQ(phantom_spacing(p), spacing);
  try {
    phantom_geometry(t, Vec(0.2, 0.0, 0.2));
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "phantom_geometry: spacing along y = 0 must be positive");
  }
}

TEST(PhantomEnds, BadParametersNameTheField) {
  auto expect_invalid = [](PhantomParams p, const std::string& msg) {
    try {
      make_phantom_tree(p);
      ADD_FAILURE() << "expected InvalidInput: " << msg;
    } catch (const InvalidInput& e) {
      EXPECT_EQ(std::string(e.what()), msg);
    }
  };
  PhantomParams p;
  p.stub_share = 1.5;
  expect_invalid(p, "phantom: stub_share = 1.5 must be in [0, 1]");
  p = {};
  p.flat_end_share = -0.1;
  expect_invalid(p, "phantom: flat_end_share = -0.1 must be in [0, 1]");
  p = {};
  p.stub_share = 0.6, p.flat_end_share = 0.6;
  expect_invalid(p, "phantom: stub_share + flat_end_share = 1.2 must be ≤ 1");
  p = {};
  p.stub_min_radii = 0.5;
  expect_invalid(p, "phantom: stub_min_radii = 0.5 must be ≥ 1");
  p = {};
  p.stub_max_radii = 2, p.stub_min_radii = 2.5;
  expect_invalid(p, "phantom: stub_max_radii = 2 must be ≥ stub_min_radii (2.5)");
  p = {};
  p.stub_taper_share = 2;
  expect_invalid(p, "phantom: stub_taper_share = 2 must be in [0, 1]");
  p = {};
  p.stub_taper = 1;
  expect_invalid(p, "phantom: stub_taper = 1 must be in (0, 1)");
  p = {};
  p.flare_ratio = 0.9;
  expect_invalid(p, "phantom: flare_ratio = 0.9 must be in [1, 3]");
  p = {};
  p.bulb_ratio = 1.2;
  expect_invalid(p, "phantom: bulb_ratio = 1.2 must be in [1.3, 3]");
  p = {};
  p.root_end = PhantomEnd::flared, p.cut_root_at_border = true;
  expect_invalid(
      p,
      "phantom: root_end = flared needs cut_root_at_border off (the border cut is the root end)");
  p = {};
  p.spacing_xyz = Vec(0.5, -1, 0.5);
  expect_invalid(p,
                 "phantom: spacing_xyz = 0.5,-1,0.5 must be positive on every axis (or all zero)");
  p = {};
  p.label_noise = 0.7;
  expect_invalid(p, "phantom: label_noise = 0.7 must be in [0, 0.5]");
  // A segment whose radii do not match its axis.
  PhantomTree t;
  PhantomSegment s;
  s.axis = {Vec(0, 0, 0), Vec(0, 0, 1)};
  s.radii = {1.0};
  t.segments.push_back(s);
  try {
    t.signed_distance(Vec::Zero());
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "phantom: a segment has 1 radii for 2 axis points");
  }
}

TEST(PhantomEnds, ScaledTreesForOtherUnits) {
  PhantomParams p = flared_family(2);
  p.generations = 3;
  p.stub_share = 0.3, p.flat_end_share = 0.7;
  const PhantomTree t = make_phantom_tree(p);
  for (double f : {0.001, 0.1, 10.0}) {
    const PhantomTree u = scale_phantom_tree(t, f);
    ASSERT_EQ(u.tips.size(), t.tips.size());
    for (size_t k = 0; k < t.tips.size(); ++k) {
      EXPECT_NEAR((u.tips[k].end - f * t.tips[k].end).norm(), 0.0, 1e-12 * f);
      EXPECT_NEAR(u.tips[k].radius, f * t.tips[k].radius, 1e-12 * f);
      EXPECT_EQ(u.tips[k].kind, t.tips[k].kind);
      EXPECT_EQ(u.tips[k].axis, t.tips[k].axis);
    }
    for (int i = 0; i < 200; ++i) {
      const Vec x(std::sin(i * 1.3) * 8, std::cos(i * 0.7) * 8, -30.0 * ((i * 37) % 101) / 100.0);
      EXPECT_NEAR(u.signed_distance(f * x), f * t.signed_distance(x), 1e-9 * f);
    }
  }
  EXPECT_THROW(scale_phantom_tree(t, 0.0), InvalidInput);
}
