// Extraction of a synthetic vessel tree (phantoms/phantom.h) against its known volume.
#include <gtest/gtest.h>

#include "core/geometry.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "phantoms/phantom.h"
#include "surface/extract.h"
#include "surface/smooth.h"

namespace arbor {
namespace {

TEST(PhantomExtract, TreeOfAboutThirtyTipsIsClosedOutwardAndKeepsItsVolume) {
  PhantomParams p;
  p.seed = 7;
  p.generations = 5;
  p.root_radius = 2.0;
  const PhantomTree tree = make_phantom_tree(p);
  ASSERT_GE(tree.tips.size(), 20u);
  const double r_min = [&] {
    double r = 1e300;
    for (const PhantomTip& t : tree.tips) r = std::min(r, t.radius);
    return r;
  }();
  // At least ~2.5 voxels across the thinnest radius.
  const double h = std::min(0.25, r_min / 2.5);
  const ImageGeometry g = phantom_geometry(tree, h, 3);
  const double v_true = phantom_volume(tree, r_min / 8);

  Stopwatch sw;
  const MaskImage mask = rasterize_mask(tree, g);
  const double t_raster = sw.seconds();
  sw.restart();
  TriMesh m = extract_surface(mask);
  const double t_extract = sw.seconds();
  MeshReport r = check_mesh(m, "phantom");
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.components, 1);
  EXPECT_TRUE(r.outward);
  EXPECT_NEAR(r.volume / v_true, 1.0, 0.03);
  const double v_mc = r.volume;

  // Mean and largest distance of the vertices to the true surface.
  auto distance_stats = [&](const TriMesh& t, double& mean, double& max) {
    mean = 0, max = 0;
    for (const Vec3& q : t.points) {
      const double d = std::abs(tree.signed_distance(q));
      mean += d, max = std::max(max, d);
    }
    mean /= t.num_vertices();
  };
  double d_mean0, d_max0, d_mean1, d_max1;
  distance_stats(m, d_mean0, d_max0);
  sw.restart();
  smooth_surface(m, SmoothParams{});
  const double t_smooth = sw.seconds();
  distance_stats(m, d_mean1, d_max1);
  EXPECT_LT(d_mean1, d_mean0);
  r = check_mesh(m, "smoothed phantom");
  EXPECT_TRUE(r.closed && r.outward && r.components == 1);
  EXPECT_LE(std::abs(r.volume - v_mc) / v_mc, 1e-9);

  // The signed distance field gives a surface on the true one up to the chords of linear
  // interpolation, which cost ~1.3 % of volume on tubes only 2.5 voxels in radius.
  const TriMesh iso = extract_isosurface(signed_distance_field(tree, g), 0.0);
  const MeshReport ri = check_mesh(iso, "phantom sdf");
  EXPECT_TRUE(ri.closed && ri.outward && ri.components == 1);
  EXPECT_NEAR(ri.volume / v_true, 1.0, 0.02);

  std::printf(
      "[ figures  ] phantom: %zu tips, grid %lld x %lld x %lld (h = %.3f mm, r_min = "
      "%.3f mm), T=%d; mask volume/truth %.4f, sdf volume/truth %.4f; rasterize "
      "%.2f s, extract %.2f s, smooth x20 %.2f s; vertex distance to the true surface "
      "mean %.3f -> %.3f mm, max %.3f -> %.3f mm\n",
      tree.tips.size(), static_cast<long long>(g.size[0]), static_cast<long long>(g.size[1]),
      static_cast<long long>(g.size[2]), h, r_min, m.num_triangles(), v_mc / v_true,
      ri.volume / v_true, t_raster, t_extract, t_smooth, d_mean0, d_mean1, d_max0, d_max1);
}

}  // namespace
}  // namespace arbor
