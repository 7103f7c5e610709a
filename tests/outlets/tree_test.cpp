// Outlets of synthetic trees with known tips (phantoms/phantom.h) on surfaces from the
// surface module: the signed-distance isosurface, the raw (staircase) mask surface and
// the smoothed mask surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/log.h"
#include "outlets/find_outlets.h"
#include "phantoms/phantom.h"
#include "surface/extract.h"
#include "surface/smooth.h"

namespace arbor {
namespace {

struct Match {
  int found = 0, true_positive = 0;
  double worst_angle = 0, worst_axis = 0;
};

// A tip counts as found when a plane point lies within `axis_tol`·r of its axis, strictly
// between its base and its end, with the normal within `angle_tol` degrees.
Match match_tips(const PhantomTree& tree, const OutletResult& res, double axis_tol,
                 double angle_tol) {
  Match m;
  std::vector<char> used(res.tips.size(), 0);
  for (const PhantomTip& tt : tree.tips) {
    const Vec3 ax = (tt.end - tt.base).normalized();
    const double len = (tt.end - tt.base).norm();
    bool ok = false;
    for (size_t i = 0; i < res.tips.size(); ++i) {
      const Tip& t = res.tips[i];
      const double s = (t.center - tt.base).dot(ax);
      const double d = ((t.center - tt.base) - s * ax).norm() / tt.radius;
      const double ang = std::acos(std::clamp(t.normal.dot(tt.axis), -1.0, 1.0)) * 180.0 / M_PI;
      if (d < axis_tol && s > 0 && s < len && ang < angle_tol) {
        if (!ok)
          m.worst_angle = std::max(m.worst_angle, ang), m.worst_axis = std::max(m.worst_axis, d);
        ok = true;
        used[i] = 1;
      }
    }
    m.found += ok;
  }
  for (char u : used) m.true_positive += u;
  return m;
}

OutletResult outlets_of(const TriMesh& m) { return find_outlets(m, build_topology(m)); }

struct Surfaces {
  TriMesh iso, raw, smoothed;
};

Surfaces surfaces_of(const PhantomTree& tree, double spacing) {
  Surfaces s;
  const ImageGeometry g = phantom_geometry(tree, spacing);
  s.iso = extract_isosurface(signed_distance_field(tree, g), 0.0);
  s.raw = extract_surface(rasterize_mask(tree, g));
  s.smoothed = s.raw;
  smooth_surface(s.smoothed, SmoothParams{});
  return s;
}

void expect_exact_tips(const PhantomTree& tree, const TriMesh& m, const char* what) {
  const OutletResult res = outlets_of(m);
  EXPECT_EQ(res.tips.size(), tree.tips.size()) << what;
  const Match mt = match_tips(tree, res, 0.2, 5.0);
  EXPECT_EQ(mt.found, static_cast<int>(tree.tips.size())) << what;
  EXPECT_EQ(mt.true_positive, static_cast<int>(res.tips.size())) << what;
  std::printf("[ outlets ] %s: %zu tips, worst axis distance %.3f r, worst angle %.2f deg\n", what,
              res.tips.size(), mt.worst_axis, mt.worst_angle);
}

TEST(TreeOutlets, YBifurcationHasThreeTips) {
  set_verbosity(Verbosity::quiet);
  const PhantomTree tree = make_y_bifurcation(1.0, 35.0);
  ASSERT_EQ(tree.tips.size(), 3u);
  const Surfaces s = surfaces_of(tree, 0.1);
  expect_exact_tips(tree, s.iso, "Y isosurface");
  expect_exact_tips(tree, s.smoothed, "Y smoothed");
  // the raw staircase: same tips, looser angle (facets at 45°/90°)
  const OutletResult raw = outlets_of(s.raw);
  EXPECT_EQ(raw.tips.size(), 3u);
  EXPECT_EQ(match_tips(tree, raw, 0.2, 10.0).found, 3);
}

TEST(TreeOutlets, TrifurcationHasFourTips) {
  set_verbosity(Verbosity::quiet);
  const PhantomTree tree = make_trifurcation(1.0);
  ASSERT_EQ(tree.tips.size(), 4u);
  const Surfaces s = surfaces_of(tree, 0.1);
  expect_exact_tips(tree, s.iso, "trifurcation isosurface");
  expect_exact_tips(tree, s.smoothed, "trifurcation smoothed");
  const OutletResult raw = outlets_of(s.raw);
  EXPECT_EQ(raw.tips.size(), 4u);
  EXPECT_EQ(match_tips(tree, raw, 0.2, 10.0).found, 4);
}

TEST(TreeOutlets, RootCutByTheImageBorderIsAFlatEndTip) {
  set_verbosity(Verbosity::quiet);
  PhantomParams p;
  p.generations = 2;
  p.cut_root_at_border = true;
  const PhantomTree tree = make_phantom_tree(p);
  ASSERT_TRUE(tree.border_cut);
  ASSERT_EQ(tree.tips.size(), 5u);
  const Surfaces s = surfaces_of(tree, 0.2);
  expect_exact_tips(tree, s.iso, "border-cut tree isosurface");
  expect_exact_tips(tree, s.smoothed, "border-cut tree smoothed");
  // the flat end of the isosurface: the plane lies just inside the border face
  const OutletResult res = outlets_of(s.iso);
  const PhantomTip& root = tree.tips[0];
  ASSERT_TRUE(root.is_root);
  double best = 1e300;
  for (const Tip& t : res.tips) best = std::min(best, (t.center - root.end).norm());
  EXPECT_LT(best, 0.5 * root.radius);
}

TEST(TreeOutlets, PhantomTreeSensitivityAndPrecision) {
  set_verbosity(Verbosity::quiet);
  PhantomParams p;
  p.generations = 8;
  p.length_factor = 5.0;
  const PhantomTree tree = make_phantom_tree(p);
  ASSERT_GE(tree.tips.size(), 200u);
  const ImageGeometry g = phantom_geometry(tree, 0.1);
  TriMesh raw = extract_surface(rasterize_mask(tree, g));
  for (int pass = 0; pass < 2; ++pass) {
    const char* what = pass == 0 ? "raw staircase" : "smoothed";
    if (pass == 1) smooth_surface(raw, SmoothParams{});
    Stopwatch w;
    const OutletResult res = outlets_of(raw);
    const double secs = w.seconds();
    const Match mt = match_tips(tree, res, 0.6, 30.0);
    const double sensitivity = double(mt.found) / tree.tips.size();
    const double precision = res.tips.empty() ? 0.0 : double(mt.true_positive) / res.tips.size();
    std::printf(
        "[ outlets ] tree %s: %d triangles, %zu tips (truth %zu), sensitivity %.4f, "
        "precision %.4f, %.2f s (curvature %.2f s, growth %.2f s)\n",
        what, raw.num_triangles(), res.tips.size(), tree.tips.size(), sensitivity, precision, secs,
        res.timings.curvature, res.timings.growth);
    EXPECT_GE(sensitivity, 0.98) << what;
    EXPECT_GE(precision, 0.98) << what;
  }
}

}  // namespace
}  // namespace arbor
