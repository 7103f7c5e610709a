// Sizing from the local radius, wall remeshing, the sliver pass and the tet estimate.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "fixtures.h"
#include "volume/mesh_volume.h"
#include "volume/quality.h"
#include "volume/remesh.h"
#include "volume/sizing.h"
#include "volume/sliver.h"

namespace arbor {
namespace {

struct Quiet {
  Quiet() { set_verbosity(Verbosity::quiet); }
};
const Quiet quiet_logs;

// Vertices of the wall of make_capped_cylinder more than `margin` from both ends.
std::vector<int32_t> mid_wall_vertices(const TriMesh& m, double length, double margin) {
  std::vector<char> wall(m.points.size(), 0), cap(m.points.size(), 0);
  for (int32_t t = 0; t < m.num_triangles(); ++t)
    for (int32_t v : m.triangles[t]) (m.face_labels[t] == 1 ? wall : cap)[v] = 1;
  std::vector<int32_t> out;
  for (int32_t v = 0; v < m.num_vertices(); ++v)
    if (wall[v] && !cap[v] && m.points[v].z() > margin && m.points[v].z() < length - margin)
      out.push_back(v);
  return out;
}

TEST(Sizing, RadiusOfACylinderAndItsCaps) {
  const double r = 1.5, L = 12.0;
  const TriMesh s = test::make_capped_cylinder(r, L, 48, 60);
  SizingParams p;
  p.cells_per_radius = 5;
  const SizingField f = anatomy_sizing(s, p);
  ASSERT_EQ(f.radius.size(), s.points.size());
  const double cap_r = std::sqrt(test::polygon_area(r, 48) / M_PI);
  // Away from the caps the ray across the tube measures the inscribed polygon: r·cos(π/48)
  // at vertices (within 1 %).
  for (int32_t v : mid_wall_vertices(s, L, 2 * r)) {
    EXPECT_NEAR(f.radius[v], r, 0.01 * r) << "vertex " << v;
    EXPECT_NEAR(f.edge[v], f.radius[v] / 5, 1e-12);
  }
  // Cap vertices take the cap radius sqrt(area/π).
  for (int32_t t = 0; t < s.num_triangles(); ++t)
    if (s.face_labels[t] != 1)
      for (int32_t v : s.triangles[t]) EXPECT_NEAR(f.radius[v], cap_r, 1e-12);
}

// A vessel whose own ends are not capped (a CT's aorta that ends in the image, its
// rounded ends left as wall) keeps its radius although the only cap is a small one.
TEST(Sizing, UncappedVesselKeepsItsRadiusBesideASmallCap) {
  const double r = 4.0, L = 24.0;
  TriMesh s = test::make_capped_cylinder(r, L, 64, 96);
  const Vec3 centre(0, 0, L);  // the end cap at z = L: its middle stays a (small) cap
  double small_area = 0;
  for (int32_t t = 0; t < s.num_triangles(); ++t) {
    if (s.face_labels[t] == 1) continue;
    const Tri& f = s.triangles[t];
    const Vec3 c = (s.points[f[0]] + s.points[f[1]] + s.points[f[2]]) / 3.0;
    const bool small = (c - centre).norm() < 1.0;
    s.face_labels[t] = small ? 2 : 1;
    if (small) small_area += triangle_area(s, t);
  }
  ASSERT_GT(small_area, 0);
  ASSERT_LT(std::sqrt(small_area / M_PI), 1.0);
  const SizingField f = anatomy_sizing(s);
  for (int32_t v : mid_wall_vertices(s, L, 2 * r)) EXPECT_NEAR(f.radius[v], r, 0.01 * r) << v;
}

TEST(Sizing, BoundsAndGradation) {
  const TriMesh s = test::make_capped_cylinder(1.0, 6.0, 32, 30);
  SizingParams p;
  p.cells_per_radius = 2;  // h = 0.5
  p.max_edge = 0.3;
  SizingField f = anatomy_sizing(s, p);
  for (double h : f.edge) EXPECT_LE(h, 0.3 + 1e-12);
  p.max_edge = 0;
  p.min_edge = 0.7;
  f = anatomy_sizing(s, p);
  for (double h : f.edge) EXPECT_GE(h, 0.7 - 1e-12);
  // limit_gradation: h_v ≤ h_w + g·|v − w| along every edge, starting from one small value.
  std::vector<double> h(s.points.size(), 1.0);
  h[0] = 0.01;
  limit_gradation(s, h, 0.2);
  for (const Tri& t : s.triangles)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = t[k], b = t[(k + 1) % 3];
      EXPECT_LE(h[a], h[b] + 0.2 * (s.points[a] - s.points[b]).norm() + 1e-12);
    }
  EXPECT_DOUBLE_EQ(h[0], 0.01);
  EXPECT_LT(h[1], 1.0);
}

// The caps are kept as they are, so their own vertices are sized by their own edges (as
// the rims are by theirs): a cap 30× finer than the wall's size keeps that size across,
// instead of growing from its rim by the gradation to the radius-sized h at its centre.
TEST(Sizing, CapVerticesTakeTheLengthOfTheirCapEdges) {
  const double r = 3.0;
  const TriMesh s = test::make_capped_cylinder(r, 6.0, 200, 4);  // caps of edge ≈ 0.094
  std::vector<double> h(s.points.size(), 3.0);
  match_rims(s, h, 0.25);
  double longest_cap_edge = 0;
  std::vector<char> cap(s.points.size(), 0);
  for (int32_t t = 0; t < s.num_triangles(); ++t) {
    if (s.face_labels[t] == 1) continue;
    for (int k = 0; k < 3; ++k) {
      cap[s.triangles[t][k]] = 1;
      const Vec3 e = s.points[s.triangles[t][k]] - s.points[s.triangles[t][(k + 1) % 3]];
      longest_cap_edge = std::max(longest_cap_edge, e.norm());
    }
  }
  ASSERT_LT(longest_cap_edge, 0.2);
  int32_t centre = -1;  // the vertex at the middle of the cap at z = 0
  for (int32_t v = 0; v < s.num_vertices(); ++v)
    if (cap[v] && s.points[v].head<2>().norm() < 1e-12 && std::abs(s.points[v].z()) < 1e-12)
      centre = v;
  ASSERT_GE(centre, 0);
  EXPECT_LE(h[centre], longest_cap_edge);  // was 3.0 ∧ (0.094 + 0.25 · 3) ≈ 0.84
  for (int32_t v = 0; v < s.num_vertices(); ++v)
    if (cap[v]) EXPECT_LE(h[v], longest_cap_edge + 1e-12) << "cap vertex " << v;
}

TEST(Sizing, EstimateMatchesATubeInClosedForm) {
  // Σ area·r/2 over the wall is π r² L, so the estimate is 0.7·πr²L/(h³/(6√2)).
  const double r = 1.0, L = 10.0, h = 0.25;
  const TriMesh s = test::make_capped_cylinder(r, L, 64, 80);
  SizingField f;
  f.radius.assign(s.points.size(), r);
  f.edge.assign(s.points.size(), h);
  const double expect = 0.7 * M_PI * r * r * L / (h * h * h / (6 * std::sqrt(2.0)));
  EXPECT_NEAR(estimate_tets(s, f), expect, 0.01 * expect);
  EXPECT_NEAR(estimate_tets_uniform(M_PI * r * r * L, h), expect, 1e-9 * expect);
}

TEST(SizingBadInput, Parameters) {
  const TriMesh s = test::make_capped_cylinder(1.0, 2.0, 16, 6);
  SizingParams p;
  p.cells_per_radius = 0;
  EXPECT_THROW(anatomy_sizing(s, p), InvalidInput);
  p = {};
  p.min_edge = 2, p.max_edge = 1;
  EXPECT_THROW(anatomy_sizing(s, p), InvalidInput);
  TriMesh u = s;
  u.face_labels.clear();
  EXPECT_THROW(anatomy_sizing(u, {}), InvalidInput);
}

// The caps of `a` and `b`: same triangles (as point triples) with the same labels.
void expect_same_caps(const TriMesh& a, const TriMesh& b) {
  auto caps = [](const TriMesh& m) {
    std::vector<std::array<double, 10>> out;
    for (int32_t t = 0; t < m.num_triangles(); ++t) {
      if (m.face_labels[t] == 1) continue;
      std::array<Vec3, 3> q;
      for (int k = 0; k < 3; ++k) q[k] = m.points[m.triangles[t][k]];
      std::sort(q.begin(), q.end(), [](const Vec3& x, const Vec3& y) {
        return std::lexicographical_compare(x.data(), x.data() + 3, y.data(), y.data() + 3);
      });
      out.push_back({double(m.face_labels[t]), q[0].x(), q[0].y(), q[0].z(), q[1].x(), q[1].y(),
                     q[1].z(), q[2].x(), q[2].y(), q[2].z()});
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_TRUE(caps(a) == caps(b)) << "cap triangles changed";
}

TEST(Remesh, CylinderWallToSizeCapsUntouched) {
  const double r = 1.0, L = 6.0;
  const TriMesh s = test::make_capped_cylinder(r, L, 64, 120);  // fine wall, edges ≈ 0.1
  const double h = 0.3;
  std::vector<double> sizes(s.points.size(), h);
  match_rims(s, sizes, 0.25);  // as mesh_volume does: the rims set the size next to them
  const RemeshResult rm = remesh_wall(s, sizes);
  ASSERT_NO_THROW(require_closed_manifold(rm.mesh, "remeshed"));
  expect_same_caps(s, rm.mesh);
  EXPECT_LT(rm.mesh.num_triangles(), s.num_triangles());
  EXPECT_GE(rm.min_wall_angle_deg, 20.0);
  // Wall edges away from the rims near h: median within 25 %.
  std::vector<double> len;
  for (int32_t t = 0; t < rm.mesh.num_triangles(); ++t) {
    if (rm.mesh.face_labels[t] != 1) continue;
    const Tri& f = rm.mesh.triangles[t];
    bool mid = true;
    for (int32_t v : f) mid = mid && rm.mesh.points[v].z() > 1.0 && rm.mesh.points[v].z() < L - 1.0;
    if (!mid) continue;
    for (int k = 0; k < 3; ++k)
      len.push_back((rm.mesh.points[f[k]] - rm.mesh.points[f[(k + 1) % 3]]).norm());
  }
  ASSERT_FALSE(len.empty());
  std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
  EXPECT_NEAR(len[len.size() / 2], h, 0.25 * h);
  // The wall stays on the cylinder (vertices projected onto the input wall, a 64-gon).
  for (int32_t t = 0; t < rm.mesh.num_triangles(); ++t)
    if (rm.mesh.face_labels[t] == 1)
      for (int32_t v : rm.mesh.triangles[t]) {
        const Vec3& p = rm.mesh.points[v];
        EXPECT_NEAR(std::hypot(p.x(), p.y()), r, 0.002) << "vertex " << v;
      }
  // Coarser chords cut the curved wall: the 21-gon of edge 0.3 inscribed in the unit
  // circle has 1.5 % less area than it (measured here 1.0 % less volume).
  EXPECT_LT(signed_volume(rm.mesh), signed_volume(s));
  EXPECT_GT(signed_volume(rm.mesh), 0.985 * signed_volume(s));
}

// Decimated tubes: 5–12 vertices around, 1–3 rings along 20 mm (triangles up to 20 mm
// long on a 2 mm radius), straight and twisted by half a radian, sized from their radius
// as mesh_volume does. Moving every vertex at once, the relaxation folded 5 of these 24
// walls over themselves (6 to 114 crossing pairs); then the volume stage meshed the input
// as given, with its needles (docs/measurements.md, "Folds in the wall remesh").
TEST(Remesh, DecimatedTubesNeitherFoldNorCross) {
  for (int n : {5, 6, 8, 12})
    for (int along : {1, 2, 3})
      for (double twist : {0.0, 0.5}) {
        TriMesh s = test::make_capped_cylinder(2.0, 20.0, n, along);
        for (Vec3& q : s.points) {
          const double a = twist * q.z() / 20.0;
          q = Vec3(std::cos(a) * q.x() - std::sin(a) * q.y(),
                   std::sin(a) * q.x() + std::cos(a) * q.y(), q.z());
        }
        std::vector<double> sizes = anatomy_sizing(s).edge;
        match_rims(s, sizes, 0.25);
        const RemeshResult rm = remesh_wall(s, sizes);
        const std::string what = std::to_string(n) + " around, " + std::to_string(along) +
                                 " along, twist " + std::to_string(twist);
        ASSERT_NO_THROW(require_closed_manifold(rm.mesh, "remeshed")) << what;
        EXPECT_EQ(find_self_intersections(rm.mesh, "remeshed").size(), 0u) << what;
        EXPECT_GE(rm.min_wall_angle_deg, 12.0) << what;  // measured 13.0 at the least
        EXPECT_GT(rm.mesh.num_triangles(), 10 * s.num_triangles()) << what;
        expect_same_caps(s, rm.mesh);
      }
}

TEST(Remesh, DeterministicAndBadInput) {
  const TriMesh s = test::make_capped_cylinder(1.0, 3.0, 40, 40);
  const std::vector<double> h(s.points.size(), 0.25);
  const RemeshResult a = remesh_wall(s, h), b = remesh_wall(s, h);
  EXPECT_EQ(a.mesh.points, b.mesh.points);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_THROW(remesh_wall(s, std::vector<double>(3, 0.25)), InvalidInput);
  EXPECT_THROW(remesh_wall(s, std::vector<double>(s.points.size(), 0.0)), InvalidInput);
}

TEST(Sliver, InteriorVertexMovedBackToQuality) {
  TetMesh m = tetrahedralize_surface(test::make_labelled_box(2, 2, 2, 6, 6, 6), {});
  std::vector<char> on_surface(m.points.size(), 0);
  for (const Tri& f : m.boundary_faces)
    for (int32_t v : f) on_surface[v] = 1;
  // Push one interior vertex almost onto the plane of a face of one of its tets.
  int32_t v = -1, tet = -1;
  for (int32_t t = 0; t < m.num_tets() && v < 0; ++t)
    for (int32_t w : m.tets[t])
      if (!on_surface[w]) v = w, tet = t;
  ASSERT_GE(v, 0);
  const auto& k = m.tets[tet];
  std::array<Vec3, 3> q;
  int j = 0;
  for (int32_t w : k)
    if (w != v) q[j++] = m.points[w];
  const Vec3 n = (q[1] - q[0]).cross(q[2] - q[0]).normalized();
  const Vec3 before = m.points[v];
  const double dist = (before - q[0]).dot(n);
  // The farthest move towards that plane that keeps every tet positive, then 90 % of it.
  double lo = 0, hi = 1;
  for (int it = 0; it < 40; ++it) {
    const double f = 0.5 * (lo + hi);
    m.points[v] = before - f * dist * n;
    bool positive = true;
    for (int64_t t = 0; t < m.num_tets(); ++t) positive = positive && tet_volume(m, t) > 0;
    (positive ? lo : hi) = f;
  }
  m.points[v] = before - 0.9 * lo * dist * n;
  const std::vector<Vec3> boundary_points = [&] {
    std::vector<Vec3> out;
    for (size_t i = 0; i < m.points.size(); ++i)
      if (on_surface[i]) out.push_back(m.points[i]);
    return out;
  }();
  const MeshQuality bad = mesh_quality(m, TriMesh{});
  ASSERT_LT(bad.min_dihedral_deg, 10.0);
  const SliverResult r = improve_slivers(m);
  EXPECT_GE(r.bad_before, 1);
  EXPECT_EQ(r.bad_after, 0);
  const MeshQuality good = mesh_quality(m, TriMesh{});
  EXPECT_GE(good.min_dihedral_deg, 10.0);
  for (int64_t t = 0; t < m.num_tets(); ++t) EXPECT_GT(tet_volume(m, t), 0);
  std::vector<Vec3> after;
  for (size_t i = 0; i < m.points.size(); ++i)
    if (on_surface[i]) after.push_back(m.points[i]);
  EXPECT_EQ(after, boundary_points) << "a boundary vertex moved";
}

TEST(MeshVolume, CylinderRadiusSizedMeetsTheBars) {
  const double r = 1.0, L = 8.0;
  const TriMesh s = test::make_capped_cylinder(r, L, 64, 150);
  const VolumeResult v = mesh_volume(s);
  const MeshQuality q = mesh_quality(v.mesh, v.surface);
  EXPECT_GE(q.min_dihedral_deg, 10.0);
  EXPECT_EQ(q.faces_non_orthogonal_over_70, 0);
  EXPECT_NEAR(q.volume, signed_volume(v.surface), 1e-9 * q.volume);
  // Caps exactly as the input: same area per id.
  for (const auto& f : q.per_id)
    if (f.id != 1) EXPECT_NEAR(f.area, test::polygon_area(r, 64), 1e-12) << "cap " << f.id;
  // The estimate is calibrated on trees (0.66–0.72 of the count there); on this thin tube
  // (4 edges per radius, fine rims) TetGen makes 2.7 times as many: within a factor 4.
  EXPECT_GT(v.expected_tets, 0.25 * v.mesh.num_tets());
  EXPECT_LT(v.expected_tets, 4.0 * v.mesh.num_tets());
  // Uniform edge_length forces one size: finer size, more tets.
  VolumeParams p;
  p.edge_length = 0.15;
  const VolumeResult u = mesh_volume(s, p);
  EXPECT_DOUBLE_EQ(u.max_edge, 0.15);
  EXPECT_GT(u.mesh.num_tets(), 2 * v.mesh.num_tets());
}

TEST(MeshVolume, SameMeshForAnyThreadCount) {
  const TriMesh s = test::make_capped_cylinder(1.0, 4.0, 48, 60);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const VolumeResult a = mesh_volume(s);
  omp_set_num_threads(2);
  const VolumeResult b = mesh_volume(s);
  omp_set_num_threads(saved);
  EXPECT_EQ(a.surface.points, b.surface.points);
  EXPECT_EQ(a.surface.triangles, b.surface.triangles);
  EXPECT_EQ(a.mesh.points, b.mesh.points);
  EXPECT_EQ(a.mesh.tets, b.mesh.tets);
  EXPECT_EQ(a.mesh.boundary_faces, b.mesh.boundary_faces);
}

TEST(MeshVolume, WarnsWhenMoreTetsThanMaxTets) {
  const TriMesh s = test::make_capped_cylinder(1.0, 2.0, 24, 12);
  VolumeParams p;
  p.max_tets = 10;
  set_verbosity(Verbosity::normal);
  testing::internal::CaptureStderr();
  mesh_volume(s, p);
  const std::string err = testing::internal::GetCapturedStderr();
  set_verbosity(Verbosity::quiet);
  EXPECT_NE(err.find("arbormesh: volume: expecting about "), std::string::npos) << err;
  EXPECT_NE(err.find("more than volume.max_tets = 10; this may take long"), std::string::npos)
      << err;
  EXPECT_NE(err.find("lower volume.cells_per_radius or raise volume.min_edge"), std::string::npos)
      << err;
  // One progress line per TetGen phase, with its time.
  for (const char* phase : {"volume: TetGen Delaunay tetrahedralization: ",
                            "volume: TetGen refinement: ", "volume: TetGen optimisation: "})
    EXPECT_NE(err.find(phase), std::string::npos) << phase << "\n" << err;
}

// Two boxes 1e-9 apart over a corner of 0.2 × 0.2 only: the remeshed walls cross there, and
// the remesh is done again with the given wall kept around the crossing, not everywhere
// (the finder-independent case of Workflow.RemeshThatCrossesKeepsTheGivenWallOnlyThere).
TEST(MeshVolume, RemeshThatCrossesNearACornerKeepsTheGivenWallThere) {
  TriMesh s = test::merge(test::make_labelled_box(1, 1, 1, 5, 5, 5),
                          test::make_labelled_box(1, 1, 1, 5, 5, 5, Vec3(1 + 1e-9, 0.8, 0.8)));
  s.face_labels.assign(s.triangles.size(), 1);  // all wall: every face is remeshed
  VolumeParams p;
  p.min_dihedral_deg = 0;
  const VolumeResult v = mesh_volume(s, p);
  EXPECT_FALSE(v.remesh_fell_back);
  EXPECT_EQ(v.remesh_kept_rounds, 1);  // measured: 98 of the 600 given triangles kept
  EXPECT_GT(v.remesh_kept_triangles, 0);
  EXPECT_LT(v.remesh_kept_triangles, s.num_triangles() / 4);
  EXPECT_GT(v.surface.num_triangles(), s.num_triangles());  // remeshed elsewhere
  EXPECT_GT(v.mesh.num_tets(), 0);
}

TEST(MeshVolume, RemeshThatMakesTheWallCrossFallsBackToTheGivenWall) {
  // Two boxes 1e-9 apart: the given walls do not cross (exactly), the remeshed ones do.
  TriMesh s = test::merge(test::make_labelled_box(1, 1, 1, 2, 2, 2),
                          test::make_labelled_box(1, 1, 1, 2, 2, 2, Vec3(1 + 1e-9, 0, 0)));
  s.face_labels.assign(s.triangles.size(), 1);  // all wall: every face is remeshed
  set_verbosity(Verbosity::normal);
  testing::internal::CaptureStderr();
  VolumeParams p;
  p.min_dihedral_deg = 0;
  const VolumeResult v = mesh_volume(s, p);
  const std::string err = testing::internal::GetCapturedStderr();
  set_verbosity(Verbosity::quiet);
  EXPECT_TRUE(v.remesh_fell_back);
  EXPECT_NE(err.find("the remeshed wall: input surface self-intersects near"), std::string::npos)
      << err;
  EXPECT_NE(err.find("meshing the wall as it was given instead"), std::string::npos) << err;
  EXPECT_EQ(v.surface.num_triangles(), s.num_triangles());
  EXPECT_EQ(v.surface.points, s.points);
  EXPECT_GT(v.mesh.num_tets(), 0);  // (the faces 1e-9 apart are within TetGen's tolerance)
}

}  // namespace
}  // namespace arbor
