// truncate_and_cap on lung-like phantom trees with more than a hundred tips, found by
// find_outlets on the marching-cubes surface of the rasterised tree, both smoothed and raw
// (staircase): the capped surface must be closed, manifold, outward, free of
// self-intersections, labelled 1 and 2…N+1, with every cap one planar disc, cap triangles
// ≥ 20° and wall triangles next to the rims ≥ 10°.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#ifdef ARBOR_CAPPING_PHANTOM_TESTS
#include "checks/self_intersection.h"
#include "core/boundary_loops.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/orientation.h"
#include "core/select.h"
#include "core/topology.h"
#include "outlets/find_outlets.h"
#include "outlets/truncate_and_cap.h"
#include "phantoms/phantom.h"
#include "rerun_check.h"
#include "surface/extract.h"
#include "surface/smooth.h"

namespace arbor {
namespace {

// 126 tips (the root end and 125 leaves), asymmetric split, smallest tip radius 2.5
// voxels, short segments (5 radii) to keep the image small: 406,500 triangles.
PhantomParams tree_params() {
  PhantomParams p;
  p.seed = 2;
  p.generations = 8;
  p.root_radius = 1.5;
  p.min_radius = 0.25;
  p.asymmetry = 0.3;
  p.length_factor = 5.0;
  p.spacing = 0.1;
  return p;
}

// More than a thousand tips of 2 voxels radius (the benchmark trees' make: segments 5
// radii long, asymmetric split).
PhantomParams thousand_tip_params() {
  PhantomParams p;
  p.seed = 2;
  p.generations = 12;
  p.root_radius = 5.15;
  p.min_radius = 0.4;
  p.asymmetry = 0.3;
  p.length_factor = 5.0;
  p.spacing = 0.2;
  return p;
}

// `min_cut_share` of the true tips must be cut (a cut plane point on the terminal tube's
// axis between its junction and its end); with `none_rejected` no cut may be left out.
void check_tree(const PhantomParams& pp, bool smooth, const char* name, size_t min_tips,
                double tip_radius_voxels, double min_cut_share, bool none_rejected) {
  const PhantomTree tree = make_phantom_tree(pp);
  ASSERT_GE(tree.tips.size(), min_tips);
  double rmin = 1e300;
  for (const PhantomTip& t : tree.tips) rmin = std::min(rmin, t.radius);
  EXPECT_NEAR(rmin / pp.spacing, tip_radius_voxels, 0.1);
  const ImageGeometry g = phantom_geometry(tree, pp.spacing);
  TriMesh surf = extract_surface(rasterize_mask(tree, g));
  if (smooth) smooth_surface(surf, SmoothParams{});
  const Topology topo = build_topology(surf);

  Stopwatch clock;
  const OutletResult found = find_outlets(surf, topo);
  const double t_find = clock.seconds();
  std::vector<CutPlane> cuts;
  for (const Tip& t : found.tips) cuts.push_back(CutPlane{t.center, t.normal, t.radius});
  clock.restart();
  const CappedSurface s = truncate_and_cap(surf, topo, cuts);
  const double t_cap = clock.seconds();

  // Every tip found is cut (or, for the largest trees, all but a few left out with their
  // reason), and they are (nearly) all the tree's tips.
  if (none_rejected)
    EXPECT_TRUE(s.rejected.empty()) << name << ": " << s.rejected.front().message();
  for (const RejectedCut& r : s.rejected)
    std::printf("[capping tree %s] %s\n", name, r.message().c_str());
  EXPECT_EQ(s.outlets.size() + s.rejected.size(), cuts.size()) << name;
  std::vector<char> used(cuts.size(), 0);
  for (const RejectedCut& r : s.rejected) used[r.cut] = 1;  // only cuts made count
  size_t matched = 0;
  for (const PhantomTip& tip : tree.tips) {
    const Vec3 ax = tip.end - tip.base;
    for (size_t k = 0; k < cuts.size(); ++k) {
      if (used[k]) continue;
      const Vec3 d = cuts[k].point - tip.base;
      const double u = d.dot(ax) / ax.squaredNorm();
      if (u < 0.0 || u > 1.0 || (d - u * ax).norm() > tip.radius) continue;
      used[k] = 1;
      ++matched;
      break;
    }
  }
  EXPECT_GE(matched, static_cast<size_t>(std::ceil(min_cut_share * tree.tips.size())))
      << name << ": " << matched << " of " << tree.tips.size() << " true tips cut";

  // Closed, manifold, outward, no self-intersection anywhere.
  const TriMesh& m = s.mesh;
  Topology t2;
  ASSERT_NO_THROW(t2 = build_topology(m)) << name;
  EXPECT_TRUE(is_closed(t2)) << name;
  EXPECT_TRUE(is_outward(m, t2)) << name;
  const SelfIntersection si = find_self_intersection(m);
  EXPECT_FALSE(si.found) << name << ": " << describe_self_intersection(si, name);

  // Labels: wall 1, outlets exactly 2…N+1, each present.
  const int32_t n = static_cast<int32_t>(s.outlets.size());
  ASSERT_EQ(m.face_labels.size(), m.triangles.size());
  std::vector<int32_t> count(n + 2, 0);
  for (int32_t l : m.face_labels) {
    ASSERT_GE(l, 1) << name;
    ASSERT_LE(l, n + 1) << name;
    ++count[l];
  }
  EXPECT_GT(count[1], 0) << name;
  for (int32_t id = 2; id <= n + 1; ++id) EXPECT_GT(count[id], 0) << name << " id " << id;
  for (int32_t i = 0; i < n; ++i) EXPECT_EQ(s.outlets[i].id, i + 2) << name;

  // Every cap: one disc (χ = 1, one border loop) in the plane of its cut.
  const double bbox = bounding_box(m).diagonal();
  std::vector<char> cap_vertex(m.points.size(), 0);
  for (int32_t t = 0; t < m.num_triangles(); ++t)
    if (m.face_labels[t] >= 2)
      for (int32_t v : m.triangles[t]) cap_vertex[v] = 1;
  double max_off = 0.0;
  for (const OutletInfo& o : s.outlets) {
    std::vector<char> keep(m.triangles.size(), 0);
    for (int32_t t = 0; t < m.num_triangles(); ++t) keep[t] = m.face_labels[t] == o.id;
    const TriMesh cap = select_triangles(m, keep);
    const Topology ct = build_topology(cap);
    EXPECT_EQ(euler_characteristic(cap, ct), 1) << name << " cap " << o.id;
    EXPECT_EQ(boundary_loops(cap, ct).size(), 1u) << name << " cap " << o.id;
    // In the plane of its cut (moved along its normal if it was made on a later try).
    const int32_t k = s.outlet_cut[o.id - 2];
    ASSERT_GE(k, 0) << name;
    const Vec3 nrm = cuts[k].normal.normalized();
    const Vec3 pt = cuts[k].point + s.outlet_shift[o.id - 2] * nrm;
    EXPECT_GT(o.normal.dot(nrm), 1.0 - 1e-9) << name << " cap " << o.id;
    for (const Vec3& p : cap.points) max_off = std::max(max_off, std::abs(nrm.dot(p - pt)));
  }
  EXPECT_LE(max_off, 1e-9 * bbox) << name;

  // Angles, measured here from the mesh and as reported.
  double cap_angle = 180.0, wall_angle = 180.0;
  for (int32_t t = 0; t < m.num_triangles(); ++t) {
    const Tri& f = m.triangles[t];
    if (m.face_labels[t] >= 2)
      cap_angle = std::min(cap_angle, min_triangle_angle_deg(m, t));
    else if (cap_vertex[f[0]] || cap_vertex[f[1]] || cap_vertex[f[2]])
      wall_angle = std::min(wall_angle, min_triangle_angle_deg(m, t));
  }
  EXPECT_NEAR(cap_angle, s.min_rim_angle_deg, 1e-9) << name;
  EXPECT_NEAR(wall_angle, s.min_triangle_angle_near_rims_deg, 1e-9) << name;
  EXPECT_GE(cap_angle, 20.0) << name;
  EXPECT_GE(wall_angle, 10.0) << name;
  std::printf(
      "[capping tree %s] %d triangles, %zu true tips, %zu found, %zu outlets (%zu matched), "
      "min cap angle %.2f deg, min wall angle next to rims %.2f deg, max off-plane %.2e "
      "bbox; %zu left out, %d made on a later try, %d passes; find_outlets %.2f s, "
      "truncate_and_cap %.2f s (truncation %.3f, capping %.3f, checks %.3f)\n",
      name, surf.num_triangles(), tree.tips.size(), found.tips.size(), s.outlets.size(), matched,
      cap_angle, wall_angle, max_off / bbox, s.rejected.size(), s.retried, s.passes, t_find, t_cap,
      s.seconds_truncation, s.seconds_capping, s.seconds_checks);
  OutletStageParams rerun;
  rerun.find.refine_coarse_deg = 0;  // as find_outlets above, which does not refine
  test::expect_rerun_unchanged(s, std::string("capping tree ") + name, rerun);
}

// The band improvement alone, on the Y's marching-cubes isosurface of the exact distance
// (slivers of 0.24° next to the cuts), against the same cut without it.
TEST(CappingTree, BandImprovementOnTheY) {
  const PhantomTree tree = make_y_bifurcation(1.0, 35.0);
  const ImageGeometry g = phantom_geometry(tree, 1.0 / 8.0);
  const TriMesh surf = extract_isosurface(signed_distance_field(tree, g), 0.0);
  const Topology topo = build_topology(surf);
  std::vector<CutPlane> cuts;
  for (const PhantomTip& tip : tree.tips)
    cuts.push_back(CutPlane{tip.end - 2.0 * tip.radius * tip.axis, tip.axis, tip.radius});
  TruncateParams off;
  off.band.passes = 0;
  const CutResult plain = truncate_surface(surf, topo, cuts, off);
  const CutResult band = truncate_surface(surf, topo, cuts);
  const CutResult again = truncate_surface(surf, topo, cuts);
  // Deterministic: bit-identical.
  ASSERT_EQ(band.mesh.points.size(), again.mesh.points.size());
  for (size_t v = 0; v < band.mesh.points.size(); ++v)
    ASSERT_TRUE(band.mesh.points[v] == again.mesh.points[v]) << "vertex " << v;
  EXPECT_EQ(band.mesh.triangles, again.mesh.triangles);
  EXPECT_EQ(band.rims, again.rims);
  const double bbox = bounding_box(surf).diagonal();
  double angle[2], cap_angle[2], volume[2], rim_ratio[2];
  int k = 0;
  for (const CutResult* r : {&plain, &band}) {
    ASSERT_EQ(r->rims.size(), 3u);
    const Topology rt = build_topology(r->mesh);
    // The border is exactly the rims, each a planar polygon of the tube's area.
    const auto loops = boundary_loops(r->mesh, rt);
    ASSERT_EQ(loops.size(), 3u);
    std::vector<int32_t> border, rim_vertices;
    for (const auto& l : loops) border.insert(border.end(), l.begin(), l.end());
    std::vector<char> on(r->mesh.points.size(), 0);
    double min_edge = 1e300, sum_edge = 0.0;
    size_t n_edge = 0;
    for (size_t i = 0; i < r->rims.size(); ++i) {
      const auto& rim = r->rims[i];
      const CutPlane& cp = cuts[r->accepted[i]];
      Vec3 s2 = Vec3::Zero();
      for (size_t j = 0; j < rim.size(); ++j) {
        const Vec3 &p = r->mesh.points[rim[j]], &q = r->mesh.points[rim[(j + 1) % rim.size()]];
        EXPECT_LE(std::abs(cp.normal.dot(p - cp.point)), 1e-12 * bbox);
        s2 += p.cross(q);
        min_edge = std::min(min_edge, (q - p).norm());
        sum_edge += (q - p).norm();
        ++n_edge;
        rim_vertices.push_back(rim[j]);
        on[rim[j]] = 1;
      }
      EXPECT_NEAR(0.5 * s2.dot(cp.normal), M_PI * cp.radius * cp.radius,
                  0.03 * M_PI * cp.radius * cp.radius);
    }
    std::sort(border.begin(), border.end());
    std::sort(rim_vertices.begin(), rim_vertices.end());
    EXPECT_EQ(border, rim_vertices);
    rim_ratio[k] = min_edge / (sum_edge / n_edge);
    angle[k] = 180.0;
    for (int32_t t = 0; t < r->mesh.num_triangles(); ++t) {
      const Tri& f = r->mesh.triangles[t];
      if (on[f[0]] || on[f[1]] || on[f[2]])
        angle[k] = std::min(angle[k], min_triangle_angle_deg(r->mesh, t));
    }
    std::vector<CutPlane> planes;
    for (int32_t a : r->accepted) planes.push_back(cuts[a]);
    const TriMesh capped = cap_rims(r->mesh, r->rims, planes, {2, 3, 4});
    cap_angle[k] = 180.0;
    for (int32_t t = r->mesh.num_triangles(); t < capped.num_triangles(); ++t)
      cap_angle[k] = std::min(cap_angle[k], min_triangle_angle_deg(capped, t));
    const Topology ct = build_topology(capped);
    EXPECT_TRUE(is_closed(ct));
    volume[k] = signed_volume(capped);
    ++k;
  }
  // Without the band the marching-cubes slivers and a rim edge 1/18 of the mean survive.
  EXPECT_LT(angle[0], 1.0);
  EXPECT_GE(angle[1], 10.0);
  EXPECT_GE(cap_angle[1], 20.0);
  EXPECT_GE(rim_ratio[1], 0.3);
  EXPECT_NEAR(volume[1], volume[0], 2e-3 * volume[0]);  // the band moves the wall tangentially
  std::printf(
      "[band on the Y] min wall angle next to rims %.2f -> %.2f deg, min cap angle %.2f -> "
      "%.2f deg, shortest rim edge / mean %.3f -> %.3f, volume %.5f -> %.5f\n",
      angle[0], angle[1], cap_angle[0], cap_angle[1], rim_ratio[0], rim_ratio[1], volume[0],
      volume[1]);
}

TEST(CappingTree, SmoothedHundredTips) {
  check_tree(tree_params(), true, "smoothed", 100, 2.5, 0.95, true);
}

TEST(CappingTree, RawStaircaseHundredTips) {
  check_tree(tree_params(), false, "raw", 100, 2.5, 0.95, true);
}

TEST(CappingTree, SmoothedThousandTips) {
  check_tree(thousand_tip_params(), true, "smoothed-1000", 1000, 2.0, 0.99, false);
}

TEST(CappingTree, RawStaircaseThousandTips) {
  check_tree(thousand_tip_params(), false, "raw-1000", 1000, 2.0, 0.99, false);
}

}  // namespace
}  // namespace arbor
#endif
