// Label noise on binary phantom masks (phantoms/phantom_label_noise.h).
#include "phantoms/phantom_label_noise.h"

#include <gtest/gtest.h>
#include <omp.h>

#include "core/errors.h"
#include "core/mesh_check.h"
#include "phantoms/phantom.h"
#include "surface/extract.h"
#include "workflows/phantom_families.h"

using namespace arbor;
using Vec = Eigen::Vector3d;

namespace {

// 6-connected components of the foreground: label per voxel (0 = background), count.
int components6(const MaskImage& m, std::vector<int32_t>& label) {
  const int64_t nx = m.geometry.size[0], ny = m.geometry.size[1], nz = m.geometry.size[2];
  label.assign(m.voxels.size(), 0);
  int n = 0;
  std::vector<int64_t> stack;
  for (int64_t s = 0; s < static_cast<int64_t>(m.voxels.size()); ++s) {
    if (!m.voxels[s] || label[s]) continue;
    label[s] = ++n;
    stack.push_back(s);
    while (!stack.empty()) {
      const int64_t v = stack.back();
      stack.pop_back();
      const int64_t i = v % nx, j = (v / nx) % ny, k = v / (nx * ny);
      const int64_t nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                                {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= nx || q[1] >= ny || q[2] >= nz) continue;
        const int64_t w = q[0] + nx * (q[1] + ny * q[2]);
        if (m.voxels[w] && !label[w]) label[w] = n, stack.push_back(w);
      }
    }
  }
  return n;
}

bool on_boundary(const MaskImage& m, int64_t v) {
  const int64_t nx = m.geometry.size[0], ny = m.geometry.size[1];
  const int64_t off[6] = {1, -1, nx, -nx, nx * ny, -nx * ny};
  for (int64_t o : off)
    if (m.voxels[v + o] != m.voxels[v]) return true;
  return false;
}

}  // namespace

TEST(PhantomLabelNoise, FlipsBoundaryVoxelsAndKeepsTheTreeWhole) {
  const PhantomParams p = thin_ridged_family(1);
  const PhantomTree tree = make_phantom_tree(p);
  const ImageGeometry g = phantom_geometry(tree, phantom_spacing(p));
  EXPECT_EQ(g.spacing, Vec(0.47, 0.47, 0.7));
  const MaskImage clean = rasterize_mask(tree, g);
  std::vector<int32_t> label;
  ASSERT_EQ(components6(clean, label), 1);
  MaskImage noisy = clean;
  const LabelNoiseSummary s = add_label_noise(noisy, p.label_noise, p.seed);
  std::printf(
      "  thin_ridged_family(1): %zu tips, %lld boundary voxels, %lld drawn, %lld removed, %lld "
      "added, %lld refused\n",
      tree.tips.size(), (long long)s.boundary, (long long)s.drawn, (long long)s.removed,
      (long long)s.added, (long long)s.refused);
  EXPECT_GT(s.removed, 0);
  EXPECT_GT(s.added, 0);
  EXPECT_EQ(s.drawn, s.removed + s.added + s.refused);
  EXPECT_NEAR(static_cast<double>(s.drawn) / s.boundary, p.label_noise, 0.02);
  // Only boundary voxels changed, and as many as the summary says.
  int64_t changed = 0;
  for (int64_t v = 0; v < g.num_voxels(); ++v) {
    if (noisy.voxels[v] == clean.voxels[v]) continue;
    ++changed;
    ASSERT_TRUE(on_boundary(clean, v)) << "voxel " << v;
  }
  EXPECT_EQ(changed, s.removed + s.added);
  // One 6-connected tree, every tip still attached: a foreground voxel within one radius
  // plus one voxel of each tip end, all in that one component.
  ASSERT_EQ(components6(noisy, label), 1);
  const double h = g.spacing.maxCoeff();
  for (size_t k = 0; k < tree.tips.size(); ++k) {
    const PhantomTip& tip = tree.tips[k];
    const Vec c = g.to_index(tip.end);
    int found = 0;
    const int64_t R = static_cast<int64_t>(std::ceil((tip.radius + h) / g.spacing.minCoeff()));
    for (int64_t dk = -R; dk <= R; ++dk)
      for (int64_t dj = -R; dj <= R; ++dj)
        for (int64_t di = -R; di <= R; ++di) {
          const int64_t i = std::llround(c.x()) + di, j = std::llround(c.y()) + dj,
                        kk = std::llround(c.z()) + dk;
          if (i < 0 || j < 0 || kk < 0 || i >= g.size[0] || j >= g.size[1] || kk >= g.size[2])
            continue;
          if (!noisy.at(i, j, kk)) continue;
          if ((g.to_world(Vec(double(i), double(j), double(kk))) - tip.end).norm() > tip.radius + h)
            continue;
          ++found;
        }
    EXPECT_GT(found, 0) << "tip " << k;
  }
  // The marching-cubes surface keeps the tree's topology: one closed sphere-like component.
  const MeshReport before = check_mesh(extract_surface(clean), "clean");
  const MeshReport after = check_mesh(extract_surface(noisy, ExtractParams{false}), "noisy");
  EXPECT_EQ(before.euler, 2);
  EXPECT_EQ(after.euler, 2);
  EXPECT_EQ(after.components, 1);
  EXPECT_TRUE(after.closed);
}

TEST(PhantomLabelNoise, DeterministicForAnyThreadCountAndSeeded) {
  const PhantomParams p = thin_ridged_family(2);
  const PhantomTree tree = make_phantom_tree(p);
  const MaskImage clean = rasterize_mask(tree, phantom_geometry(tree, phantom_spacing(p)));
  const int saved = omp_get_max_threads();
  MaskImage a = clean, b = clean, c = clean;
  omp_set_num_threads(1);
  const LabelNoiseSummary sa = add_label_noise(a, 0.2, 9);
  omp_set_num_threads(std::max(2, saved));
  const LabelNoiseSummary sb = add_label_noise(b, 0.2, 9);
  omp_set_num_threads(saved);
  EXPECT_EQ(a.voxels, b.voxels);
  EXPECT_EQ(sa.removed, sb.removed);
  EXPECT_EQ(sa.added, sb.added);
  add_label_noise(c, 0.2, 10);
  EXPECT_NE(a.voxels, c.voxels);
  // Probability 0 changes nothing; a bad probability or geometry is refused.
  MaskImage d = clean;
  EXPECT_EQ(add_label_noise(d, 0.0, 1).removed, 0);
  EXPECT_EQ(d.voxels, clean.voxels);
  try {
    add_label_noise(d, 1.5, 1);
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "add_label_noise: probability 1.5 must be in [0, 1]");
  }
  d.voxels.pop_back();
  EXPECT_THROW(add_label_noise(d, 0.1, 1), InvalidInput);
}

TEST(PhantomLabelNoise, NeverSplitsAThinTube) {
  // A tube one voxel in radius: most of its voxels are on the boundary, and flipping the
  // wrong ones would cut it. With every boundary voxel drawn, it stays one piece.
  PhantomTree t;
  PhantomSegment s;
  s.axis = {Vec(0, 0, 0), Vec(6, 2.5, 1.5)};
  s.radius_start = s.radius_end = 0.55;
  t.segments.push_back(s);
  t.blend_radius = 0.1;
  MaskImage m = rasterize_mask(t, phantom_geometry(t, 0.5));
  std::vector<int32_t> label;
  ASSERT_EQ(components6(m, label), 1);
  const LabelNoiseSummary sum = add_label_noise(m, 1.0, 3);
  EXPECT_GT(sum.removed + sum.added, 0);
  EXPECT_GT(sum.refused, 0);
  EXPECT_EQ(components6(m, label), 1);
  EXPECT_EQ(check_mesh(extract_surface(m, ExtractParams{false}), "tube").euler, 2);
}

// Islands on thin_ridged seed 1's label: all 30 set, 1–20 voxels each, the tree's voxels
// untouched, every island voxel at least 4 voxels (in each axis) from the tree, so every
// island is a component of its own or shared with another island, never with the tree; the
// same seed gives the same islands, another seed others.
TEST(PhantomLabelNoise, IslandsStandApartFromTheTree) {
  const PhantomParams p = thin_ridged_family(1);
  const PhantomTree tree = make_phantom_tree(p);
  const MaskImage clean = rasterize_mask(tree, phantom_geometry(tree, phantom_spacing(p)));
  MaskImage m = clean;
  const LabelIslandsSummary s = add_label_islands(m, 30, 7);
  EXPECT_EQ(s.placed, 30);
  EXPECT_GE(s.voxels, 30);
  EXPECT_LE(s.voxels, 30 * 20);
  const int64_t nx = m.geometry.size[0], ny = m.geometry.size[1], nz = m.geometry.size[2];
  int64_t added = 0, near = 0;
  for (int64_t v = 0; v < static_cast<int64_t>(m.voxels.size()); ++v) {
    ASSERT_TRUE(!clean.voxels[v] || m.voxels[v]) << "a tree voxel cleared";
    if (!m.voxels[v] || clean.voxels[v]) continue;
    ++added;
    const int64_t i = v % nx, j = (v / nx) % ny, k = v / (nx * ny);
    for (int64_t dk = -3; dk <= 3; ++dk)
      for (int64_t dj = -3; dj <= 3; ++dj)
        for (int64_t di = -3; di <= 3; ++di) {
          const int64_t a = i + di, b = j + dj, c = k + dk;
          if (a >= 0 && b >= 0 && c >= 0 && a < nx && b < ny && c < nz)
            near += clean.voxels[a + nx * (b + ny * c)] != 0;
        }
  }
  EXPECT_EQ(added, s.voxels);
  EXPECT_EQ(near, 0);
  std::vector<int32_t> label;
  const int n = components6(m, label);
  EXPECT_GE(n, 2);
  EXPECT_LE(n, 31);
  MaskImage again = clean, other = clean;
  add_label_islands(again, 30, 7);
  add_label_islands(other, 30, 8);
  EXPECT_EQ(again.voxels, m.voxels);
  EXPECT_NE(other.voxels, m.voxels);
  EXPECT_THROW(add_label_islands(again, -1, 7), InvalidInput);
}
