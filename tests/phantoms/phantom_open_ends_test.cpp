// Open-ended phantom surfaces (phantoms/phantom_open_ends.h).
#include "phantoms/phantom_open_ends.h"

#include <gtest/gtest.h>

#include "core/boundary_loops.h"
#include "core/errors.h"
#include "core/mesh_check.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "surface/extract.h"

using namespace arbor;
using Vec = Eigen::Vector3d;

namespace {

// Each border loop matched to the opening whose centre is nearest its centroid: planar,
// centred, of the opening's radius.
void check_loops(const TriMesh& open, const std::vector<PhantomTip>& openings,
                 double rim_tolerance = 0.015) {
  const Topology topo = build_topology(open);  // throws on a non-manifold edge or bow-tie
  const std::vector<std::vector<int32_t>> loops = boundary_loops(open, topo);
  ASSERT_EQ(loops.size(), openings.size());
  std::vector<int> used(openings.size(), 0);
  for (const auto& loop : loops) {
    // Centroid of the rim curve (weighted by edge length).
    Vec c = Vec::Zero();
    double len = 0;
    for (size_t i = 0; i < loop.size(); ++i) {
      const Vec& a = open.points[loop[i]];
      const Vec& b = open.points[loop[(i + 1) % loop.size()]];
      c += 0.5 * (a + b) * (b - a).norm(), len += (b - a).norm();
    }
    c /= len;
    size_t best = 0;
    for (size_t k = 1; k < openings.size(); ++k)
      if ((openings[k].end - c).norm() < (openings[best].end - c).norm()) best = k;
    const PhantomTip& o = openings[best];
    ++used[best];
    double off_plane = 0, rmin = 1e300, rmax = 0, rmean = 0;
    for (int32_t v : loop) {
      const Vec d = open.points[v] - o.end;
      off_plane = std::max(off_plane, std::abs(d.dot(o.axis)));
      const double r = (d - d.dot(o.axis) * o.axis).norm();
      rmin = std::min(rmin, r), rmax = std::max(rmax, r), rmean += r;
    }
    rmean /= static_cast<double>(loop.size());
    std::printf("  opening %zu (%s, R %.3f): %zu rim vertices at %.3f..%.3f R, centre %.3f R off\n",
                best, o.kind.c_str(), o.radius, loop.size(), rmin / o.radius, rmax / o.radius,
                (c - o.end).norm() / o.radius);
    EXPECT_LT(off_plane, 1e-9) << "opening " << best;  // the rim lies in the cut plane
    EXPECT_LT((c - o.end).norm(), rim_tolerance * o.radius) << "opening " << best;
    EXPECT_GT(rmin, (1 - rim_tolerance) * o.radius) << "opening " << best;
    EXPECT_LT(rmax, (1 + rim_tolerance) * o.radius) << "opening " << best;
  }
  for (size_t k = 0; k < openings.size(); ++k) EXPECT_EQ(used[k], 1) << "opening " << k;
}

}  // namespace

TEST(PhantomOpenEnds, EveryFlatEndBecomesOneBorderLoop) {
  PhantomParams p;
  p.seed = 3;
  p.generations = 3;
  p.curvature = 0.3;
  p.flat_end_share = 1.0;
  p.root_end = PhantomEnd::flared;
  const PhantomTree tree = make_phantom_tree(p);
  ASSERT_EQ(tree.tips.size(), 9u);
  const TriMesh closed =
      extract_isosurface(signed_distance_field(tree, phantom_geometry(tree, 0.2)), 0.0);
  std::vector<PhantomTip> openings;
  const TriMesh open = open_flat_ends(closed, tree, {}, &openings);
  ASSERT_EQ(openings.size(), 9u);
  for (size_t k = 0; k < 9; ++k) {
    // Just behind the face, on the axis, of the tube's radius there.
    const double depth = (tree.tips[k].end - openings[k].end).dot(tree.tips[k].axis);
    EXPECT_GT(depth, 0.0);
    EXPECT_LE(depth, 0.5 * tree.tips[k].radius + 1e-12);
    EXPECT_LT((tree.tips[k].end - openings[k].end).cross(tree.tips[k].axis).norm(), 1e-12);
    // Behind a plain face the tube, behind a flared one the narrower trumpet, behind a
    // bulbous one the swelling.
    const double ratio = openings[k].radius / tree.tips[k].radius;
    if (tree.tips[k].kind == "flat") EXPECT_NEAR(ratio, 1.0, 1e-9);
    if (tree.tips[k].kind == "flared") EXPECT_LT(ratio, 1.0);
    if (tree.tips[k].kind == "bulbous") EXPECT_GT(ratio, 1.0);
  }
  check_loops(open, openings);
  const MeshReport r = check_mesh(open, "open");
  EXPECT_EQ(r.components, 1);
  EXPECT_FALSE(r.closed);
  // A disc was taken per face, and a band of wall as deep as the cut.
  double faces = 0;
  for (size_t k = 0; k < 9; ++k) {
    const double r = openings[k].radius, R = tree.tips[k].radius;
    const double depth = (tree.tips[k].end - openings[k].end).norm();
    faces += 3.14159265358979 * (R * R + (R + r) * std::sqrt(depth * depth + (R - r) * (R - r)));
  }
  const double removed = check_mesh(closed, "closed").area - r.area;
  std::printf("  %d -> %d triangles, removed area %.2f mm2 vs faces %.2f mm2\n",
              closed.num_triangles(), open.num_triangles(), removed, faces);
  EXPECT_NEAR(removed / faces, 1.0, 0.08);
}

TEST(PhantomOpenEnds, RoundTipsStayClosed) {
  PhantomParams p;
  p.seed = 5;
  p.generations = 3;
  p.flat_end_share = 0.5;
  p.stub_share = 0.3;
  const PhantomTree tree = make_phantom_tree(p);
  int flat = 0;
  for (const PhantomTip& t : tree.tips) flat += t.flat;
  ASSERT_GT(flat, 0);
  ASSERT_LT(flat, static_cast<int>(tree.tips.size()));
  const TriMesh closed =
      extract_isosurface(signed_distance_field(tree, phantom_geometry(tree, 0.2)), 0.0);
  std::vector<PhantomTip> openings;
  const TriMesh open = open_flat_ends(closed, tree, {}, &openings);
  ASSERT_EQ(static_cast<int>(openings.size()), flat);
  check_loops(open, openings);
}

TEST(PhantomOpenEnds, BorderCutRootOfAMask) {
  // The border cut is a flat end whose face lies on a grid plane: on the mask's surface.
  PhantomParams p;
  p.generations = 2;
  p.cut_root_at_border = true;
  const PhantomTree tree = make_phantom_tree(p);
  ASSERT_TRUE(tree.tips[0].flat);
  const TriMesh closed = extract_surface(rasterize_mask(tree, phantom_geometry(tree, p.spacing)));
  std::vector<PhantomTip> openings;
  const TriMesh open = open_flat_ends(closed, tree, {}, &openings);
  ASSERT_EQ(openings.size(), 1u);
  check_loops(open, openings, 0.07);  // the staircase of the mask: ±0.3 voxel
}

TEST(PhantomOpenEnds, BadInput) {
  PhantomParams p;
  p.generations = 1;
  p.root_end = PhantomEnd::flat;
  const PhantomTree tree = make_phantom_tree(p);
  // Not closed.
  EXPECT_THROW(open_flat_ends(make_open_cylinder(1.0, 3.0, 16, 4), tree), InvalidInput);
  // A closed surface without the face: the capsule of a round root.
  try {
    open_flat_ends(make_capsule(2.0, 5.0, 32), tree);
    ADD_FAILURE();
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "open_flat_ends: flat tip 0 at (0, 0, 0): no triangle within one radius"),
              std::string::npos)
        << e.what();
  }
  OpenEndsParams bad;
  bad.max_normal_angle_deg = 95;
  EXPECT_THROW(open_flat_ends(make_capsule(2.0, 5.0, 32), tree, bad), InvalidInput);
}
