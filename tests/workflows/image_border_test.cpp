// Faces where a mask meets its image's border (workflows/image_border.h): found, held flat
// through smoothing, opened, and made outlets by the outlet step. Tubes of known radius and
// direction rasterised on grids they leave, so every face's plane, size and lean is known.
#include "workflows/image_border.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/boundary_loops.h"
#include "core/topology.h"
#include "outlets/outlet_stage.h"
#include "phantoms/phantom.h"
#include "phantoms/phantom_fov.h"
#include "phantoms/phantom_score.h"
#include "surface/extract.h"
#include "surface/smooth.h"
#include "workflows/phantom_families.h"

namespace arbor {
namespace {

double deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * 180.0 /
         M_PI;
}

// A tube of radius `r` round the line through `c` along `d` (capped as a capsule at
// `half` from c when half > 0), on a grid of `spacing` from `lo` to `hi`.
MaskImage tube_mask(const Vec3& c, const Vec3& d, double r, double half, const Vec3& lo,
                    const Vec3& hi, double spacing) {
  MaskImage m;
  ImageGeometry& g = m.geometry;
  g.origin = lo;
  g.spacing = Vec3::Constant(spacing);
  for (int k = 0; k < 3; ++k) g.size[k] = std::llround((hi[k] - lo[k]) / spacing) + 1;
  m.voxels.assign(g.num_voxels(), 0);
  const Vec3 u = d.normalized();
  for (int64_t k = 0; k < g.size[2]; ++k)
    for (int64_t j = 0; j < g.size[1]; ++j)
      for (int64_t i = 0; i < g.size[0]; ++i) {
        const Vec3 p = g.to_world(Vec3(i, j, k)) - c;
        double t = p.dot(u);
        if (half > 0) t = std::clamp(t, -half, half);
        m.at(i, j, k) = (p - t * u).norm() <= r;
      }
  return m;
}

// The largest move of the vertices `on` (those of the faces on the z sides) from the
// border's planes, half a voxel beyond the first and the last layer.
double largest_move_off_border(const TriMesh& m, const ImageGeometry& g,
                               const std::vector<char>& on) {
  const double zlo = g.origin.z() - 0.5 * g.spacing.z();
  const double zhi = g.origin.z() + (static_cast<double>(g.size[2]) - 0.5) * g.spacing.z();
  double worst = 0;
  for (size_t v = 0; v < on.size(); ++v)
    if (on[v])
      worst = std::max(worst,
                       std::min(std::abs(m.points[v].z() - zlo), std::abs(m.points[v].z() - zhi)));
  return worst;
}

// A tube of radius 2 along z through the whole image (0.5 mm voxels): two faces, each its
// section in the border's plane; held in smoothing, opened into two planar holes.
TEST(ImageBorder, TubeThroughTheImageLeavesTwoPlanarHoles) {
  const MaskImage mask =
      tube_mask(Vec3::Zero(), Vec3::UnitZ(), 2.0, 0, Vec3(-4, -4, 0), Vec3(4, 4, 10), 0.5);
  const TriMesh raw = extract_surface(mask);
  const BorderFaces faces = find_image_border_faces(raw, mask);
  ASSERT_EQ(faces.centre.size(), 2u);
  for (size_t f = 0; f < 2; ++f) {
    EXPECT_LT(faces.lean_deg[f], 5.0);
    EXPECT_TRUE(faces.why[f].empty()) << faces.why[f];
    EXPECT_NEAR(faces.centre[f].x(), 0.0, 1e-9);
    EXPECT_NEAR(faces.centre[f].y(), 0.0, 1e-9);
  }
  EXPECT_EQ(largest_move_off_border(raw, mask.geometry, faces.pinned), 0.0);
  const int64_t pinned = std::count(faces.pinned.begin(), faces.pinned.end(), 1);
  EXPECT_GT(pinned, 2 * 40);  // two discs of radius 4 voxels

  // Smoothed as the wall is, the faces dome and their rims round off the border's plane.
  TriMesh plain = raw;
  smooth_surface(plain, SmoothParams{});
  EXPECT_GT(largest_move_off_border(plain, mask.geometry, faces.pinned), 0.05);
  TriMesh held = raw;
  smooth_surface(held, SmoothParams{}, &faces.pinned);
  EXPECT_EQ(largest_move_off_border(held, mask.geometry, faces.pinned), 0.0);

  const BorderOpening open = open_image_border(held, faces);
  EXPECT_EQ(open.faces, 2);
  EXPECT_EQ(open.opened, 2);
  EXPECT_TRUE(open.kept.empty());
  const Topology topo = build_topology(open.mesh);
  const std::vector<std::vector<int32_t>> loops = boundary_loops(open.mesh, topo);
  ASSERT_EQ(loops.size(), 2u);
  for (const std::vector<int32_t>& loop : loops) {
    const double z0 = open.mesh.points[loop[0]].z();
    EXPECT_TRUE(std::abs(z0 + 0.25) < 1e-9 || std::abs(z0 - 10.25) < 1e-9) << z0;
    double radius = 0;
    for (int32_t v : loop) {
      EXPECT_EQ(open.mesh.points[v].z(), z0);
      radius += open.mesh.points[v].head<2>().norm();
    }
    radius /= static_cast<double>(loop.size());
    std::printf("  hole at z = %.2f: %zu border edges, mean radius %.3f (tube 2)\n", z0,
                loop.size(), radius);
    EXPECT_NEAR(radius, 2.0, 0.25);  // the last layer's outline, a voxel staircase
    EXPECT_EQ(open_end_problem(open.mesh, topo, loop), "");
  }
}

// A vessel leaving the image aslant: the face's axes give its lean (to within 7°, the tube
// 6 voxels in radius: the last layer's outline is a staircase). At 40° it is opened; at
// 70° (its wall would meet a cap in the border's plane at 20°) it stays closed, for the
// outlet step's orthogonal cut.
TEST(ImageBorder, AVesselLeavingAslantIsOpenedUpTo60Degrees) {
  for (const double lean : {0.0, 40.0, 70.0}) {
    const double a = lean * M_PI / 180.0;
    const double reach = 5.0 * std::tan(a) + 4.0;  // half the tube's run across x, and more
    const MaskImage mask = tube_mask(Vec3(0, 0, 5), Vec3(std::sin(a), 0, std::cos(a)), 1.5, 0,
                                     Vec3(-reach, -3, 0), Vec3(reach, 3, 10), 0.25);
    const BorderFaces faces = find_image_border_faces(extract_surface(mask), mask);
    ASSERT_EQ(faces.centre.size(), 2u) << lean;
    for (size_t f = 0; f < 2; ++f) {
      std::printf("  tube %.0f deg off the border's normal: face lean %.1f deg\n", lean,
                  faces.lean_deg[f]);
      EXPECT_NEAR(faces.lean_deg[f], lean, 7.0);  // a voxel on a minor semi-axis of 6
      EXPECT_EQ(faces.why[f].empty(), lean < 60.0) << faces.why[f];
    }
  }
}

// A vessel lying along the border, touching its last layer: a strip of wall on the border,
// not an end. It stays closed (and its round ends, inside the image, have no face).
TEST(ImageBorder, AVesselGrazingTheBorderStaysClosed) {
  const MaskImage mask =
      tube_mask(Vec3(0, 0, 1.3), Vec3::UnitX(), 1.5, 6.0, Vec3(-10, -3, 0), Vec3(10, 3, 6), 0.25);
  const TriMesh raw = extract_surface(mask);
  const BorderFaces faces = find_image_border_faces(raw, mask);
  ASSERT_EQ(faces.centre.size(), 1u);
  std::printf("  grazing strip: lean %.1f deg\n", faces.lean_deg[0]);
  EXPECT_GT(faces.lean_deg[0], 80.0);
  EXPECT_FALSE(faces.why[0].empty());
  const BorderOpening open = open_image_border(raw, faces);
  EXPECT_EQ(open.opened, 0);
  ASSERT_EQ(open.kept.size(), 1u);
  EXPECT_NE(open.kept[0].find("leans"), std::string::npos) << open.kept[0];
  EXPECT_TRUE(is_closed(build_topology(open.mesh)));
  EXPECT_EQ(open.mesh.num_triangles(), raw.num_triangles());
}

// A ball of radius 3 cut through its middle by the border (a bulge of the label out of the
// image, or a junction cut along its vessels): its face is round, but one equivalent
// radius inside the mask has ended. It stays closed.
TEST(ImageBorder, ABallCutThroughItsMiddleStaysClosed) {
  const MaskImage mask =
      tube_mask(Vec3(0, 0, -0.25), Vec3::UnitX(), 3.0, 1e-9, Vec3(-5, -5, 0), Vec3(5, 5, 5), 0.25);
  const TriMesh raw = extract_surface(mask);
  const BorderFaces faces = find_image_border_faces(raw, mask);
  ASSERT_EQ(faces.centre.size(), 1u);
  std::printf("  half ball: lean %.1f deg; %s\n", faces.lean_deg[0], faces.why[0].c_str());
  EXPECT_LT(faces.lean_deg[0], 10.0);
  EXPECT_NE(faces.why[0].find("covers only"), std::string::npos) << faces.why[0];
  EXPECT_EQ(open_image_border(raw, faces).opened, 0);
}

// A tube leaving the image through an edge of its box, cut by two sides there (as on the
// real CT cropped to slices 6–27 and rows 60–329, where it made two open ends whose cuts
// met and the outlet step refused the surface): those two faces stay closed, and the
// outlet step cuts the surface.
TEST(ImageBorder, AVesselLeavingThroughAnEdgeOfTheImageStaysClosedThere) {
  const MaskImage mask =
      tube_mask(Vec3(8.5, 0, 8.5), Vec3(1, 0, 1), 1.5, 6.0, Vec3(0, -4, 0), Vec3(9, 4, 9), 0.25);
  const TriMesh raw = extract_surface(mask);
  const BorderFaces faces = find_image_border_faces(raw, mask);
  ASSERT_EQ(faces.centre.size(), 2u);  // on the high x and the high z side
  const BorderOpening open = open_image_border(raw, faces);
  EXPECT_EQ(open.opened, 0);
  ASSERT_EQ(open.kept.size(), 2u);
  for (const std::string& k : open.kept) {
    std::printf("  %s\n", k.c_str());
    EXPECT_NE(k.find("on another side"), std::string::npos) << k;
  }
  EXPECT_TRUE(is_closed(build_topology(open.mesh)));
  OutletStageParams p;
  EXPECT_NO_THROW(find_and_cap_outlets(open.mesh, p, "the tube through an edge"));
}

// A Y whose branches leave the image 40° aslant, 4 mm under their junction (0.15 mm
// voxels, radius 1), through the surface stage's steps and the outlet step: the two faces
// are open ends, cut in the border's plane within the branches' openings, the root's round
// end a tip; the capped surface is closed and labelled wall + 3 caps.
TEST(ImageBorder, BranchesLeavingTheImageBecomeOutletsInItsPlane) {
  const PhantomTree y = make_y_bifurcation(1.0, 40.0);
  const ImageGeometry g = phantom_geometry(y, 0.15);
  const double top = g.origin.z() + g.spacing.z() * static_cast<double>(g.size[2] - 1);
  const FieldOfView fov = crop_field_of_view(
      y, g, 2, (top + 7.0 + 4.0) / (g.spacing.z() * static_cast<double>(g.size[2])));
  const MaskImage mask = rasterize_mask(y, fov.geometry);
  TriMesh s = extract_surface(mask);
  const BorderFaces faces = find_image_border_faces(s, mask);
  smooth_surface(s, SmoothParams{}, &faces.pinned);
  const BorderOpening open = open_image_border(s, faces);
  ASSERT_EQ(open.opened, 2);

  OutletStageParams p;
  const OutletStageResult r = find_and_cap_outlets(open.mesh, p, "the cropped Y");
  ASSERT_EQ(r.open_ends.size(), 2u);
  ASSERT_EQ(fov.tips.size(), 3u);
  for (int k = 1; k <= 2; ++k) {
    const PhantomTip& e = fov.tips[k];
    ASSERT_GT(e.opening_radius, 0.0);
    const OpenEnd* best = nullptr;
    for (const OpenEnd& o : r.open_ends)
      if (!best || (o.center - e.opening).norm() < (best->center - e.opening).norm()) best = &o;
    const double off = (best->center - e.opening).norm();
    std::printf(
        "  border end %d: open end %.3f mm from the opening (radius %.3f), %.2f deg off "
        "the border's normal\n",
        k, off, e.opening_radius, deg(best->normal, e.opening_normal));
    EXPECT_LT(off, 0.1 * e.opening_radius);
    EXPECT_LT(deg(best->normal, e.opening_normal), 1.0);
    EXPECT_NEAR(best->radius, e.opening_radius, 0.15 * e.opening_radius);
  }
  ASSERT_EQ(r.capped.outlets.size(), 3u);
  EXPECT_TRUE(r.capped.rejected.empty());
  const Topology topo = build_topology(r.capped.mesh);
  EXPECT_TRUE(is_closed(topo));
  std::vector<int32_t> labels(r.capped.mesh.face_labels);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  EXPECT_EQ(labels, (std::vector<int32_t>{1, 2, 3, 4}));
}

struct CropScore {
  int border = 0, border_matched = 0, other = 0, other_matched = 0, found = 0, matched = 0;
};

// A family's tree seen through a field of view cut across it (0.6 of the grid along z),
// its faces on the border opened (the surface stage's way) or smoothed round (a surface
// from elsewhere), searched by the outlet step (tips only) and scored against its truth.
CropScore score_crop(PhantomFamily f, uint32_t seed, bool open) {
  const PhantomParams p = family_params(f, seed);
  const PhantomTree tree = make_phantom_tree(p);
  FamilyView view;
  view.axis = 2;
  view.keep = 0.6;
  FamilySmoothing smoothing;
  smoothing.open_image_border = open;
  std::vector<PhantomTip> openings;
  const TriMesh s = family_surface(f, tree, p, &openings, smoothing, view);
  OutletStageParams sp;
  sp.tips_only = true;
  const OutletStageResult r = find_and_cap_outlets(s, sp, "the crop");
  std::vector<FoundPlane> found;
  for (const CutPlane& c : r.plan.cuts) found.push_back({c.point, c.normal});
  const std::vector<PhantomTip> truth = family_truth(f, tree, openings);
  const PhantomScore score = score_against_truth(truth, found);
  CropScore out;
  out.found = score.found, out.matched = score.matched;
  for (size_t t = 0; t < truth.size(); ++t) {
    const bool hit = score.found_of_truth[t] >= 0;
    if (truth[t].kind == "border")
      ++out.border, out.border_matched += hit;
    else
      ++out.other, out.other_matched += hit;
  }
  return out;
}

// thin_ridged's one- to three-voxel vessels (its label noise, 5 sweeps) leaving a z crop:
// their faces, a few voxels across, round off into caps the finder takes for tips that
// lean; opened, each is an outlet in the border's plane, within its opening. More border
// ends are found so (seeds 1–5: 16 → 24 of 27 when this was written), and the ends inside
// the image stay found as they were (±2).
TEST(ImageBorder, ThinVesselsLeavingACropAreFoundInTheirFaces) {
  CropScore open, round;
  for (uint32_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const CropScore o = score_crop(PhantomFamily::thin_ridged, seed, true);
    const CropScore r = score_crop(PhantomFamily::thin_ridged, seed, false);
    for (auto [sum, add] : {std::pair<CropScore*, const CropScore*>{&open, &o}, {&round, &r}}) {
      sum->border += add->border, sum->border_matched += add->border_matched;
      sum->other += add->other, sum->other_matched += add->other_matched;
      sum->found += add->found, sum->matched += add->matched;
    }
  }
  std::printf(
      "  thin_ridged z crop, seeds 1-5: border ends %d of %d matched opened, %d round; "
      "other ends %d / %d of %d; precision %.3f / %.3f\n",
      open.border_matched, open.border, round.border_matched, open.other_matched,
      round.other_matched, open.other, static_cast<double>(open.matched) / open.found,
      static_cast<double>(round.matched) / round.found);
  ASSERT_EQ(open.border, round.border);
  ASSERT_GE(open.border, 20);
  EXPECT_GE(open.border_matched, round.border_matched + 4);
  EXPECT_GE(open.other_matched, round.other_matched - 2);
  EXPECT_GE(static_cast<double>(open.matched) / open.found,
            static_cast<double>(round.matched) / round.found - 0.01);
}

}  // namespace
}  // namespace arbor
