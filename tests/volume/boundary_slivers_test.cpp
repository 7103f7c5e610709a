#include "volume/boundary_slivers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "fixtures.h"
#include "volume/quality.h"

namespace arbor {
namespace {

struct Quiet {
  Quiet() { set_verbosity(Verbosity::quiet); }
};
const Quiet quiet_logs;

std::map<int32_t, double> area_per_label(const TriMesh& s) {
  std::map<int32_t, double> a;
  for (int32_t t = 0; t < s.num_triangles(); ++t) a[s.face_labels[t]] += triangle_area(s, t);
  return a;
}

std::map<int32_t, double> area_per_label(const TetMesh& m) {
  std::map<int32_t, double> a;
  for (int64_t f = 0; f < m.num_boundary_faces(); ++f) {
    const Tri& t = m.boundary_faces[f];
    a[m.boundary_labels[f]] +=
        0.5 * (m.points[t[1]] - m.points[t[0]]).cross(m.points[t[2]] - m.points[t[0]]).norm();
  }
  return a;
}

void expect_same_areas(const std::map<int32_t, double>& got,
                       const std::map<int32_t, double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [id, area] : want) {
    ASSERT_TRUE(got.count(id)) << "label " << id;
    EXPECT_NEAR(got.at(id), area, 1e-12 * area) << "label " << id;
  }
}

// A capped cylinder (n around, 2 rings of wall triangles) meshed by TetGen and the sliver
// pass as mesh_volume does, with what remove_boundary_slivers takes; s0 and m0 are the
// surface and mesh before it.
struct MeshedCylinder {
  double r = 0, length = 0;
  int n = 0;
  TriMesh s, s0;
  TetMesh m, m0;
  SliverResult sr;
  std::vector<int32_t> nb;
  std::vector<double> sizes;
  BoundarySliverResult remove(const VolumeParams& p, const SliverParams& sp) {
    return remove_boundary_slivers(m, nb, s, sizes, sr, p, sp);
  }
};

MeshedCylinder mesh_cylinder(double r, double length, int n, const VolumeParams& p,
                             const SliverParams& sp) {
  MeshedCylinder c;
  c.r = r, c.length = length, c.n = n;
  c.s = c.s0 = test::make_capped_cylinder(r, length, n, 2);
  c.m = tetrahedralize_surface(c.s, p);
  c.sr = improve_slivers(c.m, sp);
  c.m0 = c.m;
  c.nb = tet_face_neighbours(c.m);
  return c;
}

// Largest distance of a vertex of a face with `label` from the plane z = z0.
double off_plane(const TetMesh& m, int32_t label, double z0) {
  double off = 0;
  for (int64_t f = 0; f < m.num_boundary_faces(); ++f)
    if (m.boundary_labels[f] == label)
      for (int32_t v : m.boundary_faces[f]) off = std::max(off, std::abs(m.points[v].z() - z0));
  return off;
}

double min_dihedral(const TetMesh& m) { return mesh_quality(m, TriMesh{}).min_dihedral_deg; }

TEST(BoundarySlivers, SplitAroundKeepsTheSurfaceItsLabelsAndItsPlanes) {
  const int n = 16, along = 8;
  const double L = 4.0;
  const TriMesh s0 = test::make_capped_cylinder(1.0, L, n, along);
  // An interior wall vertex (valence 6): its 6 spokes and the 6 edges of its link.
  {
    TriMesh s = s0;
    std::vector<double> sizes(s.points.size());
    for (size_t v = 0; v < sizes.size(); ++v) sizes[v] = 0.1 + 0.01 * static_cast<double>(v);
    const int32_t v = 4 * n + 3;
    EXPECT_EQ(split_surface_around(s, sizes, {v}, 1), 12);
    ASSERT_EQ(s.num_vertices(), s0.num_vertices() + 12);
    EXPECT_EQ(s.num_triangles(), s0.num_triangles() + 24);  // 6 triangles → 24, 6 more → 12
    ASSERT_EQ(sizes.size(), s.points.size());
    for (int32_t w = 0; w < s0.num_vertices(); ++w) ASSERT_EQ(s.points[w], s0.points[w]);
    // Every new vertex is the midpoint of two old ones with the mean of their sizes.
    for (int32_t w = s0.num_vertices(); w < s.num_vertices(); ++w) {
      bool found = false;
      for (int32_t a = 0; a < s0.num_vertices() && !found; ++a)
        for (int32_t b = a + 1; b < s0.num_vertices() && !found; ++b)
          found = s.points[w] == 0.5 * (s0.points[a] + s0.points[b]) &&
                  sizes[w] == 0.5 * (sizes[a] + sizes[b]);
      EXPECT_TRUE(found) << "vertex " << w;
    }
    EXPECT_NO_THROW(require_closed_manifold(s, "split"));
    EXPECT_NEAR(signed_volume(s), signed_volume(s0), 1e-12 * signed_volume(s0));
    expect_same_areas(area_per_label(s), area_per_label(s0));
  }
  // Rim vertices of both caps, two rings: cap triangles split in their planes.
  {
    TriMesh s = s0;
    std::vector<double> sizes;  // no sizes: none appended
    const int64_t split = split_surface_around(s, sizes, {0, along * n + 5}, 2);
    EXPECT_GT(split, 40);
    EXPECT_TRUE(sizes.empty());
    EXPECT_NO_THROW(require_closed_manifold(s, "split"));
    EXPECT_NEAR(signed_volume(s), signed_volume(s0), 1e-12 * signed_volume(s0));
    expect_same_areas(area_per_label(s), area_per_label(s0));
    int64_t cap_faces = 0;
    for (int32_t t = 0; t < s.num_triangles(); ++t) {
      if (s.face_labels[t] == 1) continue;
      ++cap_faces;
      const double z0 = s.face_labels[t] == 2 ? 0.0 : L;
      for (int32_t w : s.triangles[t]) ASSERT_EQ(s.points[w].z(), z0) << "cap " << s.face_labels[t];
    }
    int64_t cap_faces0 = 0;
    for (int32_t l : s0.face_labels) cap_faces0 += l != 1;
    EXPECT_GT(cap_faces, cap_faces0);
  }
  TriMesh s = s0;
  std::vector<double> sizes;
  EXPECT_EQ(split_surface_around(s, sizes, {}, 1), 0);
  EXPECT_EQ(s.triangles, s0.triangles);
  EXPECT_THROW(split_surface_around(s, sizes, {s.num_vertices()}, 1), InvalidInput);
}

// A capped cylinder of 12 × 2 long wall triangles: TetGen (-Y) leaves a tet whose four
// corners are surface vertices (measured 7.66°), which no interior vertex move can reach.
// Refinement alone (no roof flips) removes it.
TEST(BoundarySlivers, RetryOnTheLocallyRefinedSurfaceRemovesTheSliver) {
  const double r = 1.0, L = 2.0;
  const int n = 12;
  TriMesh s = test::make_capped_cylinder(r, L, n, 2);
  const TriMesh s0 = s;
  VolumeParams p;
  p.boundary_sliver_flip_deg = 0;
  SliverParams sp;
  sp.target_deg = p.min_dihedral_deg;
  TetMesh m = tetrahedralize_surface(s, p);
  SliverResult sr = improve_slivers(m, sp);
  const std::vector<BoundarySliver> found = find_boundary_slivers(m, sp.target_deg);
  ASSERT_GE(found.size(), 1u);
  for (const BoundarySliver& b : found) {
    EXPECT_LT(b.min_dihedral_deg, 10.0);
    for (int32_t v : m.tets[b.tet]) EXPECT_LT(v, s.num_vertices()) << "a corner off the surface";
  }
  EXPECT_LT(min_dihedral(m), 10.0);

  std::vector<double> sizes;
  std::vector<int32_t> nb = tet_face_neighbours(m);
  const BoundarySliverResult res = remove_boundary_slivers(m, nb, s, sizes, sr, p, sp);
  EXPECT_EQ(res.before, static_cast<int64_t>(found.size()));
  EXPECT_EQ(res.after, 0);
  EXPECT_TRUE(res.remaining.empty());
  EXPECT_GE(res.retries, 1);
  EXPECT_GE(res.kept_retry, 1);
  EXPECT_GT(res.edges_split, 0);
  EXPECT_GE(min_dihedral(m), 10.0);
  EXPECT_EQ(nb, tet_face_neighbours(m));  // the kept retry's own neighbours
  EXPECT_EQ(sr.bad_after, 0);
  EXPECT_GT(s.num_triangles(), s0.num_triangles());  // the surface returned is the refined one
  ASSERT_NO_THROW(validate_tet_mesh(m, "retry"));
  // Same boundary: labels, the areas of the wall and of both caps, caps in their planes.
  const std::set<int32_t> ids{1, 2, 3};
  const std::vector<int32_t> got = boundary_ids(m);
  EXPECT_EQ(std::set<int32_t>(got.begin(), got.end()), ids);
  expect_same_areas(area_per_label(m), area_per_label(s0));
  EXPECT_NEAR(area_per_label(m)[2], test::polygon_area(r, n), 1e-12);
  EXPECT_EQ(off_plane(m, 2, 0.0), 0.0);
  EXPECT_EQ(off_plane(m, 3, L), 0.0);
  double vol = 0;
  for (int64_t t = 0; t < m.num_tets(); ++t) vol += tet_volume(m, t);
  EXPECT_NEAR(vol, test::capped_cylinder_volume(r, L, n), 1e-9);
}

// 10 × 2 wall triangles 1.5 radii long: a refinement retry does not get above the smallest
// angle TetGen gave (measured 7.28°, and 7.28° on the retry), so the retries stop there;
// the mesh given is kept and its slivers are named.
TEST(BoundarySlivers, WhenNoRetryHelpsTheFirstMeshIsKept) {
  VolumeParams p;
  p.boundary_sliver_retries = 2;
  p.boundary_sliver_flip_deg = 0;  // refinement only (the flips remove them: below)
  const SliverParams sp;
  MeshedCylinder c = mesh_cylinder(1.0, 3.0, 10, p, sp);
  TetMesh& m = c.m;
  const BoundarySliverResult res = c.remove(p, sp);
  EXPECT_GE(res.before, 1);
  EXPECT_EQ(res.retries, 1);  // of at most p.boundary_sliver_retries = 2
  EXPECT_EQ(res.kept_retry, 0);
  EXPECT_EQ(res.after, res.before);
  ASSERT_EQ(res.remaining.size(), static_cast<size_t>(res.after));
  EXPECT_EQ(m.points, c.m0.points);
  EXPECT_EQ(m.tets, c.m0.tets);
  EXPECT_EQ(c.s.triangles, c.s0.triangles);
  const std::vector<BoundarySliver> left = find_boundary_slivers(m, sp.target_deg);
  ASSERT_EQ(left.size(), res.remaining.size());
  for (size_t i = 0; i < left.size(); ++i) EXPECT_EQ(left[i].centroid, res.remaining[i]);
}

// The same two cylinders with the defaults: each boundary sliver rests on two wall
// triangles of a shallow convex roof; flipping their common edge leaves the sliver
// outside, where refining did not help the 10-around one (7.28° on both retries). The
// surface stays closed, outward and free of crossings, keeps its vertices, labels, caps
// and their areas; the wall loses the slivers' volume (0.18 % and 0.32 % of these coarse
// cylinders, whose roofs are a wall triangle wide).
TEST(BoundarySlivers, RoofSliversAreFlippedOutOfTheDomain) {
  const VolumeParams p;
  SliverParams sp;
  sp.target_deg = p.min_dihedral_deg;
  for (int n : {12, 10}) {
    MeshedCylinder c = mesh_cylinder(1.0, n == 12 ? 2.0 : 3.0, n, p, sp);
    ASSERT_GE(find_boundary_slivers(c.m, sp.target_deg).size(), 1u) << n;
    const BoundarySliverResult res = c.remove(p, sp);
    EXPECT_GE(res.roofs_flipped, 1) << n;
    EXPECT_EQ(res.edges_split, 0) << n;
    EXPECT_EQ(res.retries, 1) << n;
    EXPECT_EQ(res.after, 0) << n;
    EXPECT_GE(min_dihedral(c.m), 10.0) << n;
    EXPECT_EQ(c.s.points, c.s0.points) << n;
    EXPECT_EQ(c.s.num_triangles(), c.s0.num_triangles()) << n;
    const MeshReport rep = check_mesh(c.s, "flipped");
    EXPECT_TRUE(rep.closed && rep.outward && rep.components == 1) << n;
    EXPECT_FALSE(find_self_intersection(c.s).found) << n;
    std::map<int32_t, double> got = area_per_label(c.m), want = area_per_label(c.s0);
    EXPECT_NEAR(got[2], want[2], 1e-12) << n;
    EXPECT_NEAR(got[3], want[3], 1e-12) << n;
    EXPECT_NE(got[1], want[1]) << n;  // the wall's triangles changed
    double vol = 0;
    for (int64_t t = 0; t < c.m.num_tets(); ++t) vol += tet_volume(c.m, t);
    const double v0 = test::capped_cylinder_volume(c.r, c.length, n);
    EXPECT_LT(vol, v0) << n;
    EXPECT_GT(vol, (1 - 5e-3) * v0) << n;
    EXPECT_NEAR(vol, signed_volume(c.s), 1e-9 * v0) << n;
  }
}

// More boundary slivers than boundary_sliver_max: no retry (a whole TetGen run each), the
// mesh left as it is and every one of them reported.
TEST(BoundarySlivers, MoreThanTheMaximumAreNotRetried) {
  VolumeParams p;
  SliverParams sp;
  sp.target_deg = p.min_dihedral_deg;
  MeshedCylinder c = mesh_cylinder(1.0, 2.0, 12, p, sp);
  const size_t found = find_boundary_slivers(c.m, sp.target_deg).size();
  ASSERT_GE(found, 1u);
  p.boundary_sliver_max = static_cast<int>(found) - 1;
  const BoundarySliverResult res = c.remove(p, sp);
  EXPECT_EQ(res.retries, 0);
  EXPECT_EQ(res.before, static_cast<int64_t>(found));
  EXPECT_EQ(res.after, res.before);
  EXPECT_EQ(res.remaining.size(), found);
  EXPECT_EQ(c.m.points, c.m0.points);
  EXPECT_EQ(c.m.tets, c.m0.tets);
  EXPECT_EQ(c.s.triangles, c.s0.triangles);
}

// Other tets below the target left by the sliver pass: a retry (a whole TetGen run, 22
// minutes of a 28-minute run on a 12 M-tet tree of 927 outlets) could not make the mesh
// clean, so none is made and the mesh is kept as it is.
TEST(BoundarySlivers, NoRetryWhenOtherSliversStayAnyway) {
  const VolumeParams p;
  const SliverParams sp;
  MeshedCylinder c = mesh_cylinder(1.0, 2.0, 12, p, sp);
  const int64_t found = static_cast<int64_t>(find_boundary_slivers(c.m, sp.target_deg).size());
  ASSERT_GE(found, 1);
  ASSERT_EQ(c.sr.bad_after, found);  // here the boundary slivers are all that is left ...
  c.sr.bad_after += 5;               // ... as if the pass had left five others
  const BoundarySliverResult res = c.remove(p, sp);
  EXPECT_EQ(res.retries, 0);
  EXPECT_EQ(res.others_left, 5);
  EXPECT_EQ(res.after, found);
  EXPECT_EQ(c.m.tets, c.m0.tets);
  EXPECT_EQ(c.s.triangles, c.s0.triangles);
}

TEST(BoundarySlivers, NothingToDoChangesNothing) {
  TriMesh s = test::make_capped_cylinder(1.0, 4.0, 16, 8);
  const TriMesh s0 = s;
  const VolumeParams p;
  SliverParams sp;
  TetMesh m = tetrahedralize_surface(s, p);
  SliverResult sr = improve_slivers(m, sp);
  ASSERT_TRUE(find_boundary_slivers(m, sp.target_deg).empty());
  const TetMesh m0 = m;
  std::vector<double> sizes(s.points.size(), 0.3);
  std::vector<int32_t> nb = tet_face_neighbours(m);
  const BoundarySliverResult res = remove_boundary_slivers(m, nb, s, sizes, sr, p, sp);
  EXPECT_EQ(res.before, 0);
  EXPECT_EQ(res.retries, 0);
  EXPECT_EQ(m.points, m0.points);
  EXPECT_EQ(m.tets, m0.tets);
  EXPECT_EQ(m.boundary_faces, m0.boundary_faces);
  EXPECT_EQ(s.points, s0.points);
  EXPECT_EQ(s.triangles, s0.triangles);
  EXPECT_EQ(sizes.size(), s.points.size());
}

}  // namespace
}  // namespace arbor
