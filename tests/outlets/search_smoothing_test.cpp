// The roughness that decides whether the outlet search smooths a copy, and that copy
// (outlets/search_smoothing.h), on shapes whose counts are known.
#include "outlets/search_smoothing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/geometry.h"
#include "core/shapes.h"
#include "outlets/open_ends.h"
#include "surface/extract.h"

namespace arbor {
namespace {

// An icosphere has no folded edge and no long one.
TEST(SearchSmoothing, SmoothSphereIsNotRough) {
  const TriMesh m = make_icosphere(1.0, 2);
  const Topology t = build_topology(m);
  const SurfaceRoughness s = measure_roughness(m, t, false);
  EXPECT_EQ(s.fold_share, 0.0);
  EXPECT_EQ(s.long_edge_share, 0.0);
  EXPECT_FALSE(search_needs_smoothing(s, OutletParams{}));
}

// Marching cubes of a voxel ball whose boundary voxels are flipped at random (a fixed
// sequence): voxel steps, some of whose edges fold, and no edge longer than 3 median
// edges; five sweeps of the copy take most folds out and keep the volume.
TEST(SearchSmoothing, NoisyVoxelBallIsRoughAndItsCopyIsNot) {
  MaskImage mask;
  mask.geometry.size = {24, 24, 24};
  mask.geometry.spacing = Eigen::Vector3d(0.47, 0.47, 0.7);
  mask.voxels.assign(mask.geometry.num_voxels(), 0);
  uint32_t state = 12345;
  auto coin = [&]() {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) % 100 < 15;
  };
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) {
        const double d = Eigen::Vector3d(i - 11.5, j - 11.5, (k - 11.5) * 0.7 / 0.47).norm();
        mask.at(i, j, k) = d <= 8.0 || (d <= 9.0 && coin()) ? 1 : 0;
      }
  const TriMesh m = extract_surface(mask);
  const Topology t = build_topology(m);
  const SurfaceRoughness s = measure_roughness(m, t, false);
  std::printf("  noisy voxel ball: %d triangles, %.2f %% of edges folded\n", m.num_triangles(),
              100 * s.fold_share);
  EXPECT_GT(s.fold_share, 0.005);
  EXPECT_EQ(s.long_edge_share, 0.0);
  EXPECT_TRUE(search_needs_smoothing(s, OutletParams{}));
  OutletParams never;
  never.search_smoothing_sweeps = 0;
  EXPECT_FALSE(search_needs_smoothing(s, never));
  OutletParams higher;
  higher.search_smoothing_fold_share = 2 * s.fold_share;
  EXPECT_FALSE(search_needs_smoothing(s, higher));
  const TriMesh c = smoothed_for_search(m, t, 5, false);
  EXPECT_LT(measure_roughness(c, t, false).fold_share, 0.25 * s.fold_share);
  EXPECT_NEAR(signed_volume(c), signed_volume(m), 1e-9 * signed_volume(m));
}

// A fine sphere (1280 triangles) and, apart from it, a tetrahedron 50 times its size: the
// tetrahedron's 12 triangle edges of 3852 are longer than 3 median edges. However folded,
// such a surface is not smoothed.
TEST(SearchSmoothing, LongEdgesMeanNotUniformlySampled) {
  TriMesh m = make_icosphere(1.0, 3);
  const TriMesh tet = make_tetrahedron();
  const int32_t base = m.num_vertices();
  for (const Vec3& x : tet.points) m.points.push_back(50.0 * x + Vec3(200, 0, 0));
  for (const Tri& f : tet.triangles) m.triangles.push_back({f[0] + base, f[1] + base, f[2] + base});
  const Topology t = build_topology(m);
  SurfaceRoughness s = measure_roughness(m, t, false);
  EXPECT_DOUBLE_EQ(s.long_edge_share, 12.0 / 3852.0);
  s.fold_share = 0.5;
  EXPECT_FALSE(search_needs_smoothing(s, OutletParams{}));
  OutletParams lenient;
  lenient.search_smoothing_long_edge_share = 0.01;
  EXPECT_TRUE(search_needs_smoothing(s, lenient));
}

// The vertices of a closed hole's fan (kHoleFanLabel) stay where they are in the copy
// (without fans they move too), and the fan's triangles do not count.
TEST(SearchSmoothing, CopyKeepsTheHoleFans) {
  TriMesh m = make_icosphere(1.0, 3);
  const Topology t = build_topology(m);
  for (Vec3& x : m.points) x *= 1.0 + 0.05 * std::sin(7 * x.x()) * std::cos(5 * x.y());  // bumps
  m.face_labels.assign(m.num_triangles(), 1);
  m.face_labels[0] = kHoleFanLabel;
  const TriMesh c = smoothed_for_search(m, t, 5, true);
  for (int32_t v : m.triangles[0]) EXPECT_EQ(c.points[v], m.points[v]);
  double moved = 0;
  for (int32_t i = 0; i < m.num_vertices(); ++i)
    moved = std::max(moved, (c.points[i] - m.points[i]).norm());
  EXPECT_GT(moved, 1e-3);
  const TriMesh free = smoothed_for_search(m, t, 5, false);
  EXPECT_NE(free.points[m.triangles[0][0]], m.points[m.triangles[0][0]]);
  // A vertex pulled out to 3 radii makes its edges long; when its triangles are a fan,
  // they are not counted.
  TriMesh spike = make_icosphere(1.0, 3);
  const int32_t v0 = spike.triangles[0][0];
  spike.points[v0] *= 3.0;
  spike.face_labels.assign(spike.num_triangles(), 1);
  for (int32_t f = 0; f < spike.num_triangles(); ++f)
    for (int32_t v : spike.triangles[f])
      if (v == v0) spike.face_labels[f] = kHoleFanLabel;
  EXPECT_GT(measure_roughness(spike, t, false).long_edge_share, 0.0);
  EXPECT_EQ(measure_roughness(spike, t, true).long_edge_share, 0.0);
}

// The tip radius bound of a surface: a third of its median edge where it is uniformly sampled
// and smooth; where it has long edges (decimated) or is rough (searched on a smoothed copy,
// or a VTK-smoothed surface whose thin vessels shrank), only min_tip_radius.
TEST(SearchSmoothing, TipRadiusBoundOnlyOnUniformSmoothSurfaces) {
  OutletParams p;
  SurfaceRoughness s;
  s.median_edge = 0.4;
  s.fold_share = 0.001;
  s.long_edge_share = 0.0;
  EXPECT_DOUBLE_EQ(tip_radius_bound(s, p), 0.3 * 0.4);
  p.min_tip_radius = 0.5;
  EXPECT_DOUBLE_EQ(tip_radius_bound(s, p), 0.5);
  p.min_tip_radius = 0;
  s.long_edge_share = 0.01;
  EXPECT_DOUBLE_EQ(tip_radius_bound(s, p), 0.0);
  s.long_edge_share = 0.0;
  s.fold_share = 0.01;
  EXPECT_DOUBLE_EQ(tip_radius_bound(s, p), 0.0);
  s.fold_share = 0.001;
  p.min_tip_radius_median_edges = 0;
  EXPECT_DOUBLE_EQ(tip_radius_bound(s, p), 0.0);
}

}  // namespace
}  // namespace arbor
