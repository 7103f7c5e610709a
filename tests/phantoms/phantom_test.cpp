#include "phantoms/phantom.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/errors.h"
#include "segmentation/image_io.h"
#include "segmentation/segment.h"

using namespace arbor;
using Vec = Eigen::Vector3d;

namespace {

constexpr double kPi = 3.14159265358979323846;

double capsule_distance(const Vec& p, const Vec& a, const Vec& b, double r) {
  const Vec ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm() - r;
}

int64_t count(const MaskImage& m) {
  int64_t c = 0;
  for (uint8_t v : m.voxels) c += v;
  return c;
}

double segment_gap(const PhantomSegment& a, const PhantomSegment& b) {
  // Sampled axis-to-axis distance (fine steps) between two polylines.
  double best = 1e300;
  auto sample = [](const PhantomSegment& s, std::vector<Vec>& out) {
    for (size_t i = 0; i + 1 < s.axis.size(); ++i)
      for (int k = 0; k < 40; ++k)
        out.push_back(s.axis[i] + (s.axis[i + 1] - s.axis[i]) * (k / 40.0));
    out.push_back(s.axis.back());
  };
  std::vector<Vec> pa, pb;
  sample(a, pa), sample(b, pb);
  for (const Vec& p : pa)
    for (const Vec& q : pb) best = std::min(best, (p - q).norm());
  return best;
}

}  // namespace

TEST(Phantom, SameSeedSameTreeDifferentSeedDifferentTree) {
  PhantomParams p;
  p.curvature = 0.3;
  p.asymmetry = 0.2;
  const nlohmann::json a = phantom_truth_json(make_phantom_tree(p));
  const nlohmann::json b = phantom_truth_json(make_phantom_tree(p));
  EXPECT_EQ(a.dump(), b.dump());
  p.seed = 2;
  const nlohmann::json c = phantom_truth_json(make_phantom_tree(p));
  EXPECT_NE(a["tips"].dump(), c["tips"].dump());
  EXPECT_EQ(a["format"], "arbormesh.phantom/1");
  EXPECT_EQ(a["tips"][0]["role"], "root");
  EXPECT_EQ(a["tips"][1]["role"], "leaf");
  EXPECT_GT(a["volume_mm3"].get<double>(), 0.0);
}

TEST(Phantom, SymmetricTreeHasTwoToTheGenerationsPlusOneTips) {
  for (int g = 0; g <= 6; ++g) {
    PhantomParams p;
    p.generations = g;
    const PhantomTree t = make_phantom_tree(p);
    EXPECT_EQ(t.tips.size(), (size_t{1} << g) + 1) << "generations " << g;
    EXPECT_EQ(t.segments.size(), (size_t{2} << g) - 1) << "generations " << g;
    EXPECT_TRUE(t.tips[0].is_root);
  }
}

TEST(Phantom, MurraysLawAtEveryJunction) {
  for (double asym : {0.0, 0.45}) {
    PhantomParams p;
    p.generations = 6;
    p.asymmetry = asym;
    p.murray_exponent = 2.7;
    const PhantomTree t = make_phantom_tree(p);
    std::vector<double> sum(t.segments.size(), 0.0);
    std::vector<int> children(t.segments.size(), 0);
    for (const auto& s : t.segments)
      if (s.parent >= 0) {
        sum[s.parent] += std::pow(s.radius_start, 2.7);
        ++children[s.parent];
        EXPECT_EQ((s.axis.front() - t.segments[s.parent].axis.back()).norm(), 0.0);
      }
    int junctions = 0;
    double min_ratio = 1.0;
    for (size_t i = 0; i < t.segments.size(); ++i) {
      if (children[i] == 0) continue;
      ++junctions;
      EXPECT_EQ(children[i], 2);
      const double r0k = std::pow(t.segments[i].radius_end, 2.7);
      EXPECT_NEAR(sum[i] / r0k, 1.0, 1e-12) << "junction at the end of segment " << i;
      for (const auto& s : t.segments)
        if (s.parent == static_cast<int32_t>(i))
          min_ratio = std::min(min_ratio, s.radius_start / t.segments[i].radius_end);
    }
    EXPECT_GE(junctions, 31);
    if (asym > 0) EXPECT_LT(min_ratio, 0.7);  // unequal children exist
  }
}

TEST(Phantom, SignedDistanceOfCapsulesMatchesTheAnalyticFormula) {
  PhantomParams p;
  p.generations = 0;
  p.root_radius = 1.5;
  const PhantomTree tube = make_phantom_tree(p);
  ASSERT_EQ(tube.segments.size(), 1u);
  ASSERT_EQ(tube.tips.size(), 2u);
  const Vec a = tube.segments[0].axis.front(), b = tube.segments[0].axis.back();
  EXPECT_NEAR((a - b).norm(), 7.0 * 1.5, 1e-12);
  double max_err = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec q(std::sin(i * 1.3) * 4, std::cos(i * 0.7) * 4,
                -13.0 + 16.0 * ((i * 37) % 101) / 100.0);
    max_err = std::max(max_err, std::abs(tube.signed_distance(q) - capsule_distance(q, a, b, 1.5)));
  }
  EXPECT_LT(max_err, 1e-12);
  // The Y: away from the junction (farther than its blend from the other tubes) the union
  // is the exact minimum of three capsules.
  const PhantomTree y = make_y_bifurcation(1.0, 40.0);
  ASSERT_EQ(y.tips.size(), 3u);
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec q(std::sin(i * 1.7) * 6, std::cos(i * 0.3) * 3,
                -14.0 + 16.0 * ((i * 53) % 97) / 96.0);
    double d[3];
    for (int s = 0; s < 3; ++s)
      d[s] = capsule_distance(q, y.segments[s].axis[0], y.segments[s].axis[1], 1.0);
    std::sort(d, d + 3);
    if (d[1] - d[0] < y.blend_radius) continue;
    ++checked;
    ASSERT_NEAR(y.signed_distance(q), d[0], 1e-12) << q.transpose();
  }
  EXPECT_GT(checked, 2000);
  // At the junction the smooth union adds a fillet (the distance is smaller than the min).
  const Vec inner = y.segments[0].axis[1] + Vec(0, 1.0, -0.2);
  EXPECT_LT(y.signed_distance(inner), 0.0);
}

TEST(Phantom, VolumeOfAStraightTubeWithRoundEnds) {
  PhantomParams p;
  p.generations = 0;
  p.root_radius = 1.0;
  const PhantomTree tube = make_phantom_tree(p);
  const double r = 1.0, L = 7.0;
  const double exact = kPi * r * r * L + 4.0 / 3.0 * kPi * r * r * r;
  const double v = phantom_volume(tube, r / 10.0);
  EXPECT_NEAR(v / exact, 1.0, 0.005);
  std::printf("  tube volume: %.5f vs %.5f exact (rel. error %.2e, h = r/10)\n", v, exact,
              v / exact - 1.0);
  const double v_fine = phantom_volume(tube, r / 20.0);
  std::printf("  tube volume at h = r/20: rel. error %.2e\n", v_fine / exact - 1.0);
  EXPECT_LT(std::abs(v_fine / exact - 1.0), std::abs(v / exact - 1.0) + 1e-5);
}

TEST(Phantom, MaskVoxelsMatchTheVolume) {
  PhantomParams p;  // generations 3, root radius 2, tips of radius 1 mm = 4 voxels
  p.curvature = 0.4;
  const PhantomTree t = make_phantom_tree(p);
  ASSERT_EQ(t.tips.size(), 9u);
  for (const auto& tip : t.tips) EXPECT_GE(tip.radius / p.spacing, 2.5);
  const double vol = phantom_volume(t, 0.1);
  for (const Eigen::Matrix3d& dir : {Eigen::Matrix3d(Eigen::Matrix3d::Identity()),
                                     Eigen::Matrix3d(Eigen::Vector3d(-1, -1, 1).asDiagonal())}) {
    const ImageGeometry g = phantom_geometry(t, p.spacing, 4, dir);
    EXPECT_EQ(g.direction, dir);
    const MaskImage m = rasterize_mask(t, g);
    const double mv = static_cast<double>(count(m)) * g.voxel_volume();
    EXPECT_NEAR(mv / vol, 1.0, 0.03) << "mask " << mv << " mm³, integrated " << vol << " mm³";
    std::printf("  mask %.2f mm3 vs integrated %.2f mm3 (%.3f %%), grid %lldx%lldx%lld\n", mv, vol,
                100.0 * (mv / vol - 1.0), (long long)g.size[0], (long long)g.size[1],
                (long long)g.size[2]);
    // Padding: nothing on the border faces.
    int64_t border = 0;
    for (int64_t k = 0; k < g.size[2]; ++k)
      for (int64_t j = 0; j < g.size[1]; ++j)
        for (int64_t i = 0; i < g.size[0]; ++i)
          if (i == 0 || j == 0 || k == 0 || i == g.size[0] - 1 || j == g.size[1] - 1 ||
              k == g.size[2] - 1)
            border += m.at(i, j, k);
    EXPECT_EQ(border, 0);
    // Spot check against the exact signed distance.
    for (int64_t idx = 0; idx < g.num_voxels(); idx += 997) {
      const int64_t i = idx % g.size[0], j = (idx / g.size[0]) % g.size[1],
                    k = idx / (g.size[0] * g.size[1]);
      const double d = t.signed_distance(g.to_world(Vec(double(i), double(j), double(k))));
      if (std::abs(d) > 1e-9) ASSERT_EQ(m.voxels[idx], d < 0 ? 1 : 0) << "voxel " << idx;
    }
  }
}

TEST(Phantom, TipTruthIsOnTheSurfaceAndBaseInside) {
  PhantomParams p;
  p.generations = 4;
  p.asymmetry = 0.3;
  p.curvature = 0.5;
  for (const PhantomTree& t :
       {make_phantom_tree(p), make_y_bifurcation(1.0, 35.0), make_trifurcation(1.0)}) {
    for (const PhantomTip& tip : t.tips) {
      EXPECT_NEAR(t.signed_distance(tip.end), 0.0, 1e-9);
      EXPECT_NEAR(tip.axis.norm(), 1.0, 1e-12);
      EXPECT_LT(t.signed_distance(tip.base), -0.5 * tip.radius);
      const double along = (tip.end - tip.base).dot(tip.axis);
      EXPECT_GT(along, tip.radius);  // room for a cut beyond the junction
      // Just outside the apex is outside.
      EXPECT_GT(t.signed_distance(tip.end + 0.1 * tip.axis), 0.0);
    }
  }
  EXPECT_EQ(make_trifurcation(1.0).tips.size(), 4u);
}

TEST(Phantom, LargeTreeHasManyTipsAndNoCrossingSegments) {
  PhantomParams p;
  p.generations = 8;
  p.asymmetry = 0.25;
  p.curvature = 0.3;
  p.seed = 11;
  const auto t0 = std::chrono::steady_clock::now();
  const PhantomTree t = make_phantom_tree(p);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(t.tips.size(), 200u);
  std::printf("  %zu tips, %zu segments, built in %.2f s\n", t.tips.size(), t.segments.size(),
              build_s);
  int64_t pairs = 0;
  const size_t n = t.segments.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const auto& a = t.segments[i];
      const auto& b = t.segments[j];
      const bool adjacent = a.parent == static_cast<int32_t>(j) ||
                            b.parent == static_cast<int32_t>(i) || (a.parent == b.parent);
      if (adjacent) continue;
      const double ra = std::max(a.radius_start, a.radius_end),
                   rb = std::max(b.radius_start, b.radius_end);
      // Cheap reject on axis boxes.
      Vec alo = a.axis[0], ahi = a.axis[0], blo = b.axis[0], bhi = b.axis[0];
      for (const Vec& q : a.axis) alo = alo.cwiseMin(q), ahi = ahi.cwiseMax(q);
      for (const Vec& q : b.axis) blo = blo.cwiseMin(q), bhi = bhi.cwiseMax(q);
      if (((alo.array() - (ra + rb)) > bhi.array()).any() ||
          ((ahi.array() + (ra + rb)) < blo.array()).any())
        continue;
      ++pairs;
      ASSERT_GT(segment_gap(a, b), ra + rb) << "segments " << i << " and " << j;
    }
  EXPECT_GT(pairs, 0);

  // Rasterisation speed on a ~400³ grid.
  const BoundingBox b = t.bounds();
  const double h = b.size().maxCoeff() / 392.0;
  const ImageGeometry g = phantom_geometry(t, h);
  const auto t1 = std::chrono::steady_clock::now();
  const MaskImage m = rasterize_mask(t, g);
  const double rast_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::printf("  rasterize_mask %lldx%lldx%lld (%.1f M voxels) in %.2f s, %lld inside\n",
              (long long)g.size[0], (long long)g.size[1], (long long)g.size[2],
              g.num_voxels() / 1e6, rast_s, (long long)count(m));
  EXPECT_LT(rast_s, 30.0);
  EXPECT_GT(count(m), 0);
}

TEST(Phantom, GrayLevelsMatchForegroundAndBackground) {
  PhantomParams p;
  p.generations = 2;
  const PhantomTree t = make_phantom_tree(p);
  const ImageGeometry g = phantom_geometry(t, p.spacing);
  const GrayImage img = rasterize_gray(t, g, p);
  const GrayImage sdf = signed_distance_field(t, g);
  double in_sum = 0, out_sum = 0, out_sq = 0;
  int64_t in_n = 0, out_n = 0;
  const double margin = p.spacing + 3.0 * p.blur_sigma_mm;
  for (size_t i = 0; i < img.voxels.size(); ++i) {
    if (sdf.voxels[i] < -margin) in_sum += img.voxels[i], ++in_n;
    if (sdf.voxels[i] > margin)
      out_sum += img.voxels[i], out_sq += double(img.voxels[i]) * img.voxels[i], ++out_n;
  }
  ASSERT_GT(in_n, 1000);
  ASSERT_GT(out_n, 1000);
  const double in_mean = in_sum / in_n, out_mean = out_sum / out_n;
  const double out_sd = std::sqrt(out_sq / out_n - out_mean * out_mean);
  std::printf("  inside mean %.2f (n=%lld), outside mean %.2f sd %.2f (n=%lld)\n", in_mean,
              (long long)in_n, out_mean, out_sd, (long long)out_n);
  EXPECT_NEAR(in_mean, p.foreground, 2 * p.noise_sigma);
  EXPECT_NEAR(out_mean, p.background, 2 * p.noise_sigma);
  // Much tighter in fact: within 4 standard errors σ/√n.
  EXPECT_NEAR(in_mean, p.foreground, 4.0 * p.noise_sigma / std::sqrt(double(in_n)));
  EXPECT_NEAR(out_mean, p.background, 4.0 * p.noise_sigma / std::sqrt(double(out_n)));
  EXPECT_NEAR(out_sd, p.noise_sigma, 0.05 * p.noise_sigma);
  // Same seed → same image; another seed → other noise.
  EXPECT_EQ(rasterize_gray(t, g, p).voxels, img.voxels);
  PhantomParams q = p;
  q.seed = 5;
  EXPECT_NE(rasterize_gray(t, g, q).voxels, img.voxels);
}

TEST(Phantom, SignedDistanceFieldIsExactNearTheSurface) {
  const PhantomTree t = make_y_bifurcation(1.0, 35.0);
  const ImageGeometry g = phantom_geometry(t, 0.2);
  const GrayImage f = signed_distance_field(t, g);
  const double band = 4 * 0.2 + t.blend_radius;
  double max_err = 0;
  int64_t n = 0;
  for (int64_t idx = 0; idx < g.num_voxels(); idx += 7) {
    const int64_t i = idx % g.size[0], j = (idx / g.size[0]) % g.size[1],
                  k = idx / (g.size[0] * g.size[1]);
    const double d = t.signed_distance(g.to_world(Vec(double(i), double(j), double(k))));
    if (d < band - t.blend_radius) {
      max_err = std::max(max_err, std::abs(d - f.voxels[idx]));
      ++n;
    } else {
      EXPECT_GE(f.voxels[idx], band - t.blend_radius - 1e-5);
    }
  }
  EXPECT_GT(n, 1000);
  EXPECT_LT(max_err, 1e-5);  // float storage
}

TEST(Phantom, RootCutAtTheBorder) {
  PhantomParams p;
  p.generations = 2;
  p.cut_root_at_border = true;
  const PhantomTree t = make_phantom_tree(p);
  ASSERT_TRUE(t.border_cut);
  EXPECT_EQ(t.tips[0].end, Vec(0, 0, 0));
  EXPECT_EQ(t.tips[0].axis, Vec(0, 0, 1));
  for (const Eigen::Matrix3d& dir : {Eigen::Matrix3d(Eigen::Matrix3d::Identity()),
                                     Eigen::Matrix3d(Eigen::Vector3d(-1, -1, 1).asDiagonal())}) {
    const ImageGeometry g = phantom_geometry(t, p.spacing, 4, dir);
    // The last slice centre sits half a voxel below the border plane z = 0.
    const Vec top = g.to_world(Vec(0, 0, double(g.size[2] - 1)));
    EXPECT_NEAR(top.z(), -0.5 * p.spacing, 1e-9);
    const MaskImage m = rasterize_mask(t, g);
    int64_t on_top = 0;
    for (int64_t j = 0; j < g.size[1]; ++j)
      for (int64_t i = 0; i < g.size[0]; ++i) on_top += m.at(i, j, g.size[2] - 1);
    const double disc = kPi * 4.0 / (p.spacing * p.spacing);  // r = 2 mm
    EXPECT_NEAR(on_top / disc, 1.0, 0.05);
  }
  EXPECT_LE(t.bounds().max.z(), 0.0);
}

TEST(Phantom, BadParameters) {
  auto expect_invalid = [](PhantomParams p, const std::string& needle) {
    try {
      make_phantom_tree(p);
      ADD_FAILURE() << "expected InvalidInput with " << needle;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  PhantomParams p;
  p.generations = -1;
  expect_invalid(p, "phantom: generations = -1 must be in [0, 12]");
  p = {};
  p.root_radius = 0;
  expect_invalid(p, "phantom: root_radius = 0 must be positive");
  p = {};
  p.asymmetry = 0.95;
  expect_invalid(p, "phantom: asymmetry = 0.95");
  p = {};
  p.branch_angle_deg = 95;
  expect_invalid(p, "phantom: branch_angle_deg = 95");
  p = {};
  p.spacing = -1;
  expect_invalid(p, "phantom: spacing = -1");
  p = {};
  p.length_factor = 1.5;
  expect_invalid(p, "phantom: length_factor = 1.5 must be ≥ 2");
  p = {};
  p.murray_exponent = 0.5;
  expect_invalid(p, "phantom: murray_exponent = 0.5");
  p = {};
  p.curvature = 2;
  expect_invalid(p, "phantom: curvature = 2");
  p = {};
  p.min_radius = -1;
  expect_invalid(p, "phantom: min_radius = -1");
  p = {};
  p.generations = 13;
  expect_invalid(p, "phantom: generations = 13");
  p = {};
  p.blur_sigma_mm = -0.1;
  expect_invalid(p, "phantom: blur_sigma_mm = -0.1");
  const PhantomTree t = make_y_bifurcation(1.0, 30.0);
  EXPECT_THROW(phantom_geometry(t, 0.2, -1), InvalidInput);
  {
    PhantomParams c;
    c.generations = 1;
    c.cut_root_at_border = true;
    const double s = std::sqrt(0.5);
    Eigen::Matrix3d rot;
    rot << 1, 0, 0, 0, s, -s, 0, s, s;  // 45° about x: the root is not along a grid axis
    try {
      phantom_geometry(make_phantom_tree(c), 0.25, 4, rot);
      ADD_FAILURE() << "expected InvalidInput";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("not perpendicular to a grid axis"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(phantom_geometry(t, 0.0), InvalidInput);
  EXPECT_THROW(phantom_geometry(t, 1e-4), InvalidInput);  // far more than 2^31 voxels
  EXPECT_THROW(phantom_geometry(t, 0.2, 4, Eigen::Matrix3d::Constant(1.0)), InvalidInput);
  EXPECT_THROW(phantom_volume(t, 0.0), InvalidInput);
  EXPECT_THROW(make_y_bifurcation(0.0, 30.0), InvalidInput);
  EXPECT_THROW(make_y_bifurcation(1.0, 0.0), InvalidInput);
  EXPECT_THROW(make_trifurcation(-1.0), InvalidInput);
  PhantomParams q;
  q.noise_sigma = -1;
  EXPECT_THROW(rasterize_gray(t, phantom_geometry(t, 0.5), q), InvalidInput);
}

TEST(Phantom, GrayPhantomThroughDicomSegmentsLikeTheTruth) {
  PhantomParams p;
  p.generations = 2;
  const PhantomTree t = make_phantom_tree(p);
  const ImageGeometry g =
      phantom_geometry(t, p.spacing, 4, Eigen::Vector3d(-1, -1, 1).asDiagonal());
  GrayImage img = rasterize_gray(t, g, p);
  for (float& v : img.voxels) v = std::round(v);  // int16 CT values: DICOM keeps them exactly
  const std::string dir = std::string(ARBOR_TEST_TMP) + "/phantom_dicom";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_dicom_series(img, dir);
  const GrayImage back = read_image(dir);
  for (int a = 0; a < 3; ++a) ASSERT_EQ(back.geometry.size[a], g.size[a]);
  EXPECT_LT((back.geometry.origin - g.origin).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((back.geometry.spacing - g.spacing).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((back.geometry.direction - g.direction).cwiseAbs().maxCoeff(), 1e-6);
  const SegmentResult a = segment(img);
  const SegmentResult b = segment(back);
  EXPECT_TRUE(a.otsu);
  EXPECT_EQ(a.mask.voxels, b.mask.voxels);
  // Against the rasterised truth: Dice overlap.
  const MaskImage truth = rasterize_mask(t, g);
  int64_t both = 0, na = 0, nt = 0;
  for (size_t i = 0; i < truth.voxels.size(); ++i) {
    both += truth.voxels[i] & b.mask.voxels[i];
    na += b.mask.voxels[i];
    nt += truth.voxels[i];
  }
  const double dice = 2.0 * both / double(na + nt);
  std::printf("  Otsu threshold %.1f, %lld voxels vs %lld truth, Dice %.4f\n", b.lower,
              (long long)na, (long long)nt, dice);
  EXPECT_GT(dice, 0.95);
}

TEST(Phantom, MinRadiusStopsBranching) {
  PhantomParams p;
  p.generations = 10;
  p.min_radius = 0.6;
  const PhantomTree t = make_phantom_tree(p);
  double rmin = 1e9;
  for (const auto& s : t.segments) rmin = std::min(rmin, s.radius_start);
  EXPECT_GE(rmin, 0.6);
  // Symmetric Murray halving of r³: 2·2^(−g/3) ≥ 0.6 up to g = 5 → 2^5 + 1 tips.
  EXPECT_EQ(t.tips.size(), 33u);
}

namespace {

uint64_t fnv(const void* data, size_t n, uint64_t h = 1469598103934665603ULL) {
  const unsigned char* c = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ULL;
  return h;
}

}  // namespace

// The figures below were recorded on main before the end shapes, anisotropic voxels and
// label noise were added (issue 11): the default parameters must still give the same
// trees, truth and images, bit for bit (the hashes are FNV-1a of the raw arrays).
TEST(Phantom, DefaultParametersGiveTheTreesOfBefore) {
  const PhantomTree t = make_phantom_tree(PhantomParams{});
  ASSERT_EQ(t.segments.size(), 15u);
  ASSERT_EQ(t.tips.size(), 9u);
  const double ends[9][3] = {{0, 0, 2},
                             {11.646947722372994, -9.8335872983643124, -35.548657340938632},
                             {17.970749016821692, -6.1066879370255185, -31.186802248194461},
                             {9.9602600129410011, 9.4981341848789658, -36.169011438421492},
                             {17.400152782723737, 9.4834878980395825, -31.002230270460867},
                             {-15.945069062821521, -9.2106798518679298, -31.38800068209445},
                             {-8.230378382704874, -6.1242550089979773, -36.015329915064079},
                             {-19.10466536219749, 3.330077115061306, -30.579143572237914},
                             {-13.538734998025765, 9.662675092570419, -33.215772587482078}};
  for (int i = 0; i < 9; ++i) {
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(t.tips[i].end[a], ends[i][a], 1e-12) << "tip " << i;
    EXPECT_NEAR(t.tips[i].radius, i == 0 ? 2.0 : 1.0, 1e-12);
    EXPECT_EQ(t.tips[i].kind, "round");
    EXPECT_FALSE(t.tips[i].flat);
  }
  const ImageGeometry g = phantom_geometry(t, 0.25);
  EXPECT_EQ(g.size, (std::array<int64_t, 3>{157, 89, 162}));
  const MaskImage m = rasterize_mask(t, g);
  EXPECT_EQ(count(m), 44849);
  EXPECT_EQ(fnv(m.voxels.data(), m.voxels.size()), 18445211324470060886ULL);
  const GrayImage gray = rasterize_gray(t, g, PhantomParams{});
  EXPECT_EQ(fnv(gray.voxels.data(), gray.voxels.size() * 4), 3062855716182285988ULL);
  const GrayImage sdf = signed_distance_field(t, g);
  EXPECT_EQ(fnv(sdf.voxels.data(), sdf.voxels.size() * 4), 9120299327766712282ULL);
  // The truth keeps every field it had (the new "kind" and "flat" aside).
  nlohmann::json j = phantom_truth_json(t);
  for (auto& tip : j["tips"]) {
    EXPECT_EQ(tip["kind"], "round");
    tip.erase("kind"), tip.erase("flat");
  }
  const std::string dump = j.dump();
  EXPECT_EQ(fnv(dump.data(), dump.size()), 8077310615104444390ULL);

  // Larger and bent trees, and the border cut: same segments, tips and images.
  struct Case {
    uint32_t seed;
    int gen;
    double asym, curv;
    bool cut;
    size_t segs, tips;
    uint64_t tip_hash, mask_hash;
  };
  for (const Case& c :
       {Case{11, 8, 0.25, 0.3, false, 511, 257, 2115834528985152533ULL, 0},
        Case{7, 5, 0.3, 0.5, false, 61, 32, 11810958556005402965ULL, 13257457385471136819ULL},
        Case{3, 2, 0, 0, true, 7, 5, 2307380021818621163ULL, 9572762823277539763ULL}}) {
    PhantomParams p;
    p.seed = c.seed, p.generations = c.gen, p.asymmetry = c.asym, p.curvature = c.curv,
    p.cut_root_at_border = c.cut;
    const PhantomTree u = make_phantom_tree(p);
    EXPECT_EQ(u.segments.size(), c.segs) << "seed " << c.seed;
    EXPECT_EQ(u.tips.size(), c.tips) << "seed " << c.seed;
    uint64_t h = 1469598103934665603ULL;
    for (const auto& tip : u.tips) {
      h = fnv(tip.end.data(), 24, h), h = fnv(tip.base.data(), 24, h),
      h = fnv(tip.axis.data(), 24, h);
      h = fnv(&tip.radius, 8, h);
    }
    EXPECT_EQ(h, c.tip_hash) << "seed " << c.seed;
    if (c.mask_hash != 0) {
      const MaskImage mu = rasterize_mask(u, phantom_geometry(u, p.spacing));
      EXPECT_EQ(fnv(mu.voxels.data(), mu.voxels.size()), c.mask_hash) << "seed " << c.seed;
    }
  }
}
