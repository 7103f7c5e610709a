// A phantom seen through a field of view that ends across the tree (phantoms/phantom_fov.h).
#include "phantoms/phantom_fov.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "core/topology.h"
#include "surface/extract.h"

using namespace arbor;
using Vec = Eigen::Vector3d;

namespace {

// The edge-connected pieces of the surface whose triangles lie in the border plane: the
// flat faces the border leaves.
int border_faces(const TriMesh& m, int axis, double border) {
  const Topology topo = build_topology(m);
  const int32_t nt = static_cast<int32_t>(m.triangles.size());
  std::vector<int32_t> piece(nt, -1);
  auto on_border = [&](int32_t t) {
    for (int c = 0; c < 3; ++c)
      if (std::abs(m.points[m.triangles[t][c]][axis] - border) > 1e-6) return false;
    return true;
  };
  int count = 0;
  for (int32_t t0 = 0; t0 < nt; ++t0) {
    if (piece[t0] >= 0 || !on_border(t0)) continue;
    std::vector<int32_t> stack{t0};
    piece[t0] = count;
    while (!stack.empty()) {
      const int32_t t = stack.back();
      stack.pop_back();
      for (int e = 0; e < 3; ++e) {
        const int32_t h = topo.opposite[3 * t + e];
        const int32_t u = h < 0 ? -1 : he_face(h);
        if (u >= 0 && piece[u] < 0 && on_border(u)) piece[u] = count, stack.push_back(u);
      }
    }
    ++count;
  }
  return count;
}

// The area of the surface's triangles in the border plane.
double border_area(const TriMesh& m, int axis, double border) {
  double a = 0;
  for (const Tri& t : m.triangles) {
    bool on = true;
    for (int c = 0; c < 3; ++c) on = on && std::abs(m.points[t[c]][axis] - border) <= 1e-6;
    if (on)
      a += 0.5 * (m.points[t[1]] - m.points[t[0]]).cross(m.points[t[2]] - m.points[t[0]]).norm();
  }
  return a;
}

// The border halfway between two layers of voxel centres of the cropped grid, at its end.
void expect_border_between_layers(const FieldOfView& fov) {
  const ImageGeometry& g = fov.geometry;
  const double layer = (fov.border - g.origin[fov.axis]) / g.spacing[fov.axis];
  EXPECT_NEAR(layer, fov.keeps_low ? static_cast<double>(g.size[fov.axis]) - 0.5 : -0.5, 1e-9);
}

}  // namespace

// A Y (radius 1, children ±30° off the root, which runs down −z from the origin to the
// junction at z = −7): a border at about z = −11 crosses both children 4/cos 30° along
// them, where they leave the image; the root's end stays.
TEST(PhantomFieldOfView, ABorderAcrossBothBranchesOfAY) {
  const PhantomTree y = make_y_bifurcation(1.0, 30.0);
  const ImageGeometry g = phantom_geometry(y, 0.25);
  // The grid runs from below the children's ends up to above the root's: keep down to z ≈ −11.
  const double top = g.origin.z() + g.spacing.z() * static_cast<double>(g.size[2] - 1);
  auto keep_to = [&](double z) {
    return (top - z) / (g.spacing.z() * static_cast<double>(g.size[2]));
  };
  const double keep = keep_to(-11.0);
  const FieldOfView fov = crop_field_of_view(y, g, 2, keep);
  EXPECT_FALSE(fov.keeps_low);  // the root starts at the top
  expect_border_between_layers(fov);
  EXPECT_NEAR(fov.border, -11.0, 0.4);  // within 1.5 layers
  ASSERT_EQ(fov.tips.size(), 3u);
  EXPECT_EQ(fov.left_out_tips, 2);
  EXPECT_TRUE(fov.tips[0].is_root);
  EXPECT_EQ(fov.tips[0].end, y.tips[0].end);
  const double s30 = std::sin(M_PI / 6), c30 = std::cos(M_PI / 6);
  for (int c = 1; c <= 2; ++c) {
    const PhantomTip& o = fov.tips[c];
    const double sign = c == 1 ? 1.0 : -1.0;
    const Vec dir(sign * s30, 0, -c30);
    const double along = (-7.0 - fov.border) / c30;  // from the junction to the border
    EXPECT_EQ(o.kind, "border");
    EXPECT_TRUE(o.flat);
    EXPECT_NEAR((o.end - (Vec(0, 0, -7) + along * dir)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(o.axis.dot(dir), 1.0, 1e-12);  // the tube's direction, not the border's
    EXPECT_NEAR(o.radius, 1.0, 1e-12);
    EXPECT_EQ(o.base, y.tips[c].base);  // the base it has as a leaf
    EXPECT_EQ(o.path.back(), o.end);
    // Its opening: the branch's section by the border, an ellipse of semi-axes 1 and
    // 1/cos 30° round the end (to within the voxels' steps), facing out of the image.
    EXPECT_NEAR(o.opening_radius, 1.0 / std::sqrt(c30), 0.05);
    EXPECT_NEAR((o.opening - o.end).norm(), 0.0, 0.1);
    EXPECT_EQ(o.opening.z(), fov.border);
    EXPECT_EQ(o.opening_normal, Vec(0, 0, -1));
  }
  EXPECT_EQ(fov.tips[0].opening_radius, 0.0);  // a round end has none
  // Rasterised on the cropped grid: one flat face per branch on the border, each the
  // opening's voxels less the corners marching cubes cuts off their rim, about half a voxel
  // all round (within 5 %).
  const MaskImage mask = rasterize_mask(y, fov.geometry);
  const TriMesh surface = extract_surface(mask);
  EXPECT_EQ(border_faces(surface, 2, fov.border), 2);
  const double rim = 0.5 * fov.geometry.spacing.x();
  const double faces = M_PI * (std::pow(fov.tips[1].opening_radius - rim, 2) +
                               std::pow(fov.tips[2].opening_radius - rim, 2));
  std::printf("  border faces %.3f mm², openings less half a voxel all round %.3f mm²\n",
              border_area(surface, 2, fov.border), faces);
  EXPECT_NEAR(border_area(surface, 2, fov.border), faces, 0.05 * faces);
  // At z ≈ −9.8 (3.2 along them) the children leave the image less than their radius past
  // their bases (2.56 along them): too little tube for an orthogonal cut there, so their
  // ends' bases are the junction.
  const ImageGeometry fine = phantom_geometry(y, 0.05);
  const double fine_top =
      fine.origin.z() + fine.spacing.z() * static_cast<double>(fine.size[2] - 1);
  const FieldOfView near = crop_field_of_view(
      y, fine, 2, (fine_top + 9.8) / (fine.spacing.z() * static_cast<double>(fine.size[2])));
  EXPECT_NEAR(near.border, -9.8, 0.08);
  ASSERT_EQ(near.tips.size(), 3u);
  for (int c = 1; c <= 2; ++c) EXPECT_EQ(near.tips[c].base, Vec(0, 0, -7));
}

// The border through the junction (z = −7.2, before either child's base): the image holds
// one face there, and that is the root's end.
TEST(PhantomFieldOfView, ABorderThroughAJunctionIsOneEnd) {
  const PhantomTree y = make_y_bifurcation(1.0, 30.0);
  const ImageGeometry g = phantom_geometry(y, 0.1);
  const double top = g.origin.z() + g.spacing.z() * static_cast<double>(g.size[2] - 1);
  const double keep = (top + 7.2) / (g.spacing.z() * static_cast<double>(g.size[2]));
  const FieldOfView fov = crop_field_of_view(y, g, 2, keep);
  EXPECT_NEAR(fov.border, -7.2, 0.1);
  ASSERT_EQ(fov.tips.size(), 2u);
  EXPECT_EQ(fov.left_out_tips, 2);
  const PhantomTip& o = fov.tips[1];
  EXPECT_EQ(o.kind, "border");
  EXPECT_NEAR((o.end - Vec(0, 0, fov.border)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(o.axis.z(), -1.0, 1e-12);
  EXPECT_EQ(o.base, Vec::Zero());  // the root's tube runs from its start
  const MaskImage mask = rasterize_mask(y, fov.geometry);
  const TriMesh surface = extract_surface(mask);
  EXPECT_EQ(border_faces(surface, 2, fov.border), 1);
  // Its opening is the junction's whole section there, wider than the root's tube, and
  // centred on it (the Y is symmetric).
  EXPECT_GT(o.opening_radius, 1.05);
  EXPECT_NEAR((o.opening - o.end).norm(), 0.0, 0.05);
  const double face = M_PI * std::pow(o.opening_radius - 0.5 * fov.geometry.spacing.x(), 2);
  std::printf("  border face %.3f mm², opening less half a voxel all round %.3f mm²\n",
              border_area(surface, 2, fov.border), face);
  EXPECT_NEAR(border_area(surface, 2, fov.border), face, 0.05 * face);
}

// A border across the root's own tube, along x: the root's start is on the side kept.
TEST(PhantomFieldOfView, KeepsTheRootsSide) {
  const PhantomTree y = make_y_bifurcation(1.0, 30.0);
  const ImageGeometry g = phantom_geometry(y, 0.25);
  const FieldOfView low = crop_field_of_view(y, g, 0, 0.75);
  EXPECT_TRUE(low.keeps_low);
  expect_border_between_layers(low);
  // The +x child leaves; the −x child and the root stay whole.
  ASSERT_EQ(low.tips.size(), 3u);
  EXPECT_EQ(low.tips[1].kind, "border");
  EXPECT_GT(low.tips[1].axis.x(), 0.0);
  EXPECT_EQ(low.tips[2].end, y.tips[2].end);
  EXPECT_EQ(low.left_out_tips, 1);
  // The whole grid: the tree's own tips.
  const FieldOfView all = crop_field_of_view(y, g, 1, 1.0);
  ASSERT_EQ(all.tips.size(), y.tips.size());
  for (size_t i = 0; i < y.tips.size(); ++i) EXPECT_EQ(all.tips[i].end, y.tips[i].end);
  EXPECT_EQ(all.left_out_tips, 0);
}

// A border the +x branch's axis passes by less than its section's extent across it (its
// end 0.3 mm beyond, the section 0.87 mm across the border): the image still holds that
// vessel in one piece, a flat strip on its side, so its round end stays and there is no
// border end.
TEST(PhantomFieldOfView, AVesselGrazingTheBorderStaysWhole) {
  const PhantomTree y = make_y_bifurcation(1.0, 30.0);  // the +x branch ends at x = 3.5
  const ImageGeometry g = phantom_geometry(y, 0.05);
  const double keep = (3.2 - g.origin.x()) / (g.spacing.x() * static_cast<double>(g.size[0]));
  const FieldOfView fov = crop_field_of_view(y, g, 0, keep);
  EXPECT_TRUE(fov.keeps_low);
  EXPECT_NEAR(fov.border, 3.2, 0.08);
  ASSERT_EQ(fov.tips.size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(fov.tips[i].end, y.tips[i].end);
  EXPECT_EQ(fov.left_out_tips, 0);
  // Past the section's extent (less a voxel), the branch leaves: at x = 2.4 its end is
  // 1.1 mm beyond.
  const FieldOfView past = crop_field_of_view(
      y, g, 0, (2.4 - g.origin.x()) / (g.spacing.x() * static_cast<double>(g.size[0])));
  ASSERT_EQ(past.tips.size(), 3u);
  EXPECT_EQ(past.tips[1].kind, "border");
  EXPECT_EQ(past.left_out_tips, 1);
}

TEST(PhantomFieldOfView, BadInput) {
  const PhantomTree y = make_y_bifurcation(1.0, 30.0);
  const ImageGeometry g = phantom_geometry(y, 0.25);
  EXPECT_THROW(crop_field_of_view(y, g, 3, 0.5), InvalidInput);
  EXPECT_THROW(crop_field_of_view(y, g, 0, 0.0), InvalidInput);
  EXPECT_THROW(crop_field_of_view(y, g, 0, 1.5), InvalidInput);
  EXPECT_THROW(crop_field_of_view(y, g, 0, std::nan("")), InvalidInput);
  // A third of the grid from either end along x leaves the root (at x = 0) out.
  try {
    crop_field_of_view(y, g, 0, 0.3);
    FAIL() << "no error for a root outside the field of view";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("root's start"), std::string::npos) << e.what();
  }
}
