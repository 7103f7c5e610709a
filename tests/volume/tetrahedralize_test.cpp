#include "volume/tetrahedralize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "checks.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "fixtures.h"
#include "volume/quality.h"

namespace arbor {
namespace {

using test::FaceKey;

struct Quiet {
  Quiet() { set_verbosity(Verbosity::quiet); }
};
const Quiet quiet_logs;

double sum_volume(const TetMesh& m) {
  double v = 0;
  for (int64_t t = 0; t < m.num_tets(); ++t) v += tet_volume(m, t);
  return v;
}

// The structural truths every output must satisfy, whatever the input.
void expect_consistent(const TetMesh& m) {
  ASSERT_NO_THROW(validate_tet_mesh(m, "test"));
  int64_t non_positive = 0;
  for (int64_t t = 0; t < m.num_tets(); ++t) non_positive += tet_volume(m, t) <= 0;
  EXPECT_EQ(non_positive, 0) << "tets with volume <= 0";

  // Every face used by one tet is exactly one labelled boundary triangle and vice versa.
  const std::vector<FaceKey> once = test::faces_used_once(m);
  const std::vector<FaceKey> labelled = test::boundary_keys(m);
  EXPECT_EQ(once.size(), labelled.size());
  EXPECT_TRUE(std::adjacent_find(labelled.begin(), labelled.end()) == labelled.end())
      << "a boundary triangle is listed twice";
  EXPECT_TRUE(once == labelled) << "boundary faces differ from the faces used by one tet";

  // Owners contain their face, and the face points away from the owner's fourth vertex.
  int64_t bad_owner = 0, inward = 0;
  double flux = 0;  // divergence theorem: Σ (centroid · n·area) / 3 = volume
  for (int64_t f = 0; f < m.num_boundary_faces(); ++f) {
    const auto& t = m.tets[m.boundary_face_tet[f]];
    const Tri& tri = m.boundary_faces[f];
    if (!test::tet_has_face(t, tri)) {
      ++bad_owner;
      continue;
    }
    int32_t apex = -1;
    for (int32_t v : t)
      if (v != tri[0] && v != tri[1] && v != tri[2]) apex = v;
    const Vec3 &a = m.points[tri[0]], &b = m.points[tri[1]], &c = m.points[tri[2]];
    const Vec3 n2 = (b - a).cross(c - a);
    if (n2.dot(m.points[apex] - a) >= 0) ++inward;
    flux += a.dot(n2) / 6.0;
  }
  EXPECT_EQ(bad_owner, 0);
  EXPECT_EQ(inward, 0) << "boundary faces not oriented outward";
  EXPECT_NEAR(flux, sum_volume(m), 1e-9 * std::abs(sum_volume(m)));
}

// Faces with `id`: all on the plane z = z0 and their total area.
void expect_cap(const TetMesh& m, int32_t id, double z0, double area, double rel) {
  double a = 0, max_dz = 0;
  int64_t n = 0;
  for (int64_t f = 0; f < m.num_boundary_faces(); ++f) {
    if (m.boundary_labels[f] != id) continue;
    const Tri& t = m.boundary_faces[f];
    for (int32_t v : t) max_dz = std::max(max_dz, std::abs(m.points[v].z() - z0));
    a += 0.5 * (m.points[t[1]] - m.points[t[0]]).cross(m.points[t[2]] - m.points[t[0]]).norm();
    ++n;
  }
  EXPECT_GT(n, 0) << "no faces with id " << id;
  EXPECT_LE(max_dz, 1e-12) << "cap " << id << " faces leave the plane z = " << z0;
  EXPECT_NEAR(a, area, rel * area) << "cap " << id;
}

void expect_quality(const TetMesh& m, double fraction = 0.999) {
  int64_t bad = 0;
  for (const auto& t : m.tets) {
    const Vec3 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]], &d = m.points[t[3]];
    double lo, hi;
    tet_dihedral_range_deg(a, b, c, d, lo, hi);
    if (lo < 5.0 || tet_radius_edge(a, b, c, d) > 2.0) ++bad;
  }
  EXPECT_LE(static_cast<double>(bad), (1.0 - fraction) * m.num_tets())
      << bad << " of " << m.num_tets() << " tets have a dihedral < 5 deg or radius-edge > 2";
}

TEST(Tetrahedralize, CappedCylinderPreservingSurface) {
  const double r = 1.0, L = 4.0;
  const int n = 32;
  const TriMesh s = test::make_capped_cylinder(r, L, n, 20);
  const TetMesh m = tetrahedralize_surface(s, {});
  expect_consistent(m);
  const double cap = test::polygon_area(r, n), vol = test::capped_cylinder_volume(r, L, n);
  EXPECT_NEAR(signed_volume(s), vol, 1e-12 * vol);
  EXPECT_NEAR(sum_volume(m), vol, 1e-6 * vol);
  expect_cap(m, 2, 0.0, cap, 1e-6);
  expect_cap(m, 3, L, cap, 1e-6);
  expect_quality(m);
  // -Y: the surface triangulation is kept: same triangles, same labels, same vertices.
  ASSERT_EQ(m.num_boundary_faces(), s.num_triangles());
  std::vector<std::pair<FaceKey, int32_t>> in, out;
  for (int32_t t = 0; t < s.num_triangles(); ++t)
    in.push_back({test::sorted_key(s.triangles[t][0], s.triangles[t][1], s.triangles[t][2]),
                  s.face_labels[t]});
  for (int64_t f = 0; f < m.num_boundary_faces(); ++f) {
    const Tri& t = m.boundary_faces[f];
    out.push_back({test::sorted_key(t[0], t[1], t[2]), m.boundary_labels[f]});
  }
  std::sort(in.begin(), in.end());
  std::sort(out.begin(), out.end());
  EXPECT_TRUE(in == out) << "the boundary differs from the input triangles";
  for (int32_t v = 0; v < s.num_vertices(); ++v)
    ASSERT_EQ(m.points[v], s.points[v]) << "input vertex " << v << " moved";
  // Outward orientation agrees with the (outward) input triangles.
  for (int64_t f = 0; f < m.num_boundary_faces(); ++f) {
    const Tri& t = m.boundary_faces[f];
    const Vec3 n2 = (m.points[t[1]] - m.points[t[0]]).cross(m.points[t[2]] - m.points[t[0]]);
    const Vec3 c = (m.points[t[0]] + m.points[t[1]] + m.points[t[2]]) / 3.0;
    if (m.boundary_labels[f] == 2) EXPECT_LT(n2.z(), 0);
    if (m.boundary_labels[f] == 3) EXPECT_GT(n2.z(), 0);
    if (m.boundary_labels[f] == 1) EXPECT_GT(n2.dot(Vec3(c.x(), c.y(), 0)), 0);
  }
}

TEST(Tetrahedralize, CappedCylinderWithBoundarySplitting) {
  const double r = 1.0, L = 4.0;
  const int n = 24;
  const TriMesh s = test::make_capped_cylinder(r, L, n, 12);
  VolumeParams p;
  p.preserve_surface = false;
  p.edge_length = 0.15;  // finer than the surface, so TetGen splits boundary faces
  const TetMesh m = tetrahedralize_surface(s, p);
  expect_consistent(m);
  EXPECT_GT(m.num_boundary_faces(), s.num_triangles()) << "expected boundary refinement";
  const double cap = test::polygon_area(r, n), vol = test::capped_cylinder_volume(r, L, n);
  EXPECT_NEAR(sum_volume(m), vol, 1e-3 * vol);
  expect_cap(m, 2, 0.0, cap, 1e-3);
  expect_cap(m, 3, L, cap, 1e-3);
  expect_quality(m);
}

TEST(Tetrahedralize, FlatEndedCapsule) {
  const double r = 1.5, L = 3.0;
  const int n = 28;
  const TriMesh s = test::make_labelled_flat_capsule(r, L, n);
  const TetMesh m = tetrahedralize_surface(s, {});
  expect_consistent(m);
  const double v = signed_volume(s);
  EXPECT_NEAR(sum_volume(m), v, 1e-6 * v);
  // The volume is the capsule's up to the polygonal approximation.
  const double truth = M_PI * r * r * L + 2.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(v, truth, 0.03 * truth);
  expect_cap(m, 2, 0.0, test::polygon_area(r, n), 1e-6);
  // make_capsule_flat_end has fans of n triangles with 360°/n ≈ 13° angles at the pole
  // and at the disc centre, which -Y keeps; the tets on them cannot be refined, so the
  // bar is 98 % here (measured 98.5 %) instead of 99.9 %.
  expect_quality(m, 0.98);
}

TEST(Tetrahedralize, BoxWithFourLabels) {
  const double a = 3.0, b = 2.0, c = 1.0;
  const TriMesh s = test::make_labelled_box(a, b, c, 12, 8, 4);
  const TetMesh m = tetrahedralize_surface(s, {});
  expect_consistent(m);
  EXPECT_NEAR(sum_volume(m), a * b * c, 1e-9);
  const MeshQuality q = mesh_quality(m, s);
  ASSERT_EQ(q.per_id.size(), 4u);
  EXPECT_EQ(q.per_id[0].id, 1);
  EXPECT_NEAR(q.per_id[0].area, 2 * a * c + a * b, 1e-9);  // y = 0, y = b, z = 0
  EXPECT_NEAR(q.per_id[1].area, b * c, 1e-12);             // x = 0
  EXPECT_NEAR(q.per_id[2].area, b * c, 1e-12);             // x = a
  EXPECT_NEAR(q.per_id[3].area, a * b, 1e-12);             // z = c
  expect_quality(m);
}

TEST(Tetrahedralize, EdgeLengthBoundsTetVolume) {
  // TetGen's -a bound holds everywhere when it may split the boundary; with -Y it cannot
  // insert points that encroach the kept surface, so only the interior obeys it (measured
  // ~5 % of tets above the bound near the surface; not asserted).
  const TriMesh s = test::make_labelled_box(2.0, 2.0, 2.0, 8, 8, 8);
  // TetGen's optimisation (-O9/7 by default) moves and inserts vertices after the
  // refinement and may then exceed the bound a little (measured 18 % at H = 0.25); with
  // -O0 it holds exactly.
  for (double h : {0.5, 0.25})
    for (int level : {0, 9}) {
      VolumeParams p;
      p.edge_length = h;
      p.preserve_surface = false;
      p.optimize_level = level;
      const TetMesh m = tetrahedralize_surface(s, p);
      const double vmax = h * h * h / (6.0 * std::sqrt(2.0));
      double largest = 0;
      for (int64_t t = 0; t < m.num_tets(); ++t) largest = std::max(largest, tet_volume(m, t));
      EXPECT_LE(largest, vmax * (level == 0 ? 1 + 1e-9 : 1.25)) << "H = " << h << ", -O" << level;
      // At least the count a volume bound allows, and not absurdly more.
      EXPECT_GE(m.num_tets(), 8.0 / vmax) << "H = " << h;
      EXPECT_LE(m.num_tets(), 20 * 8.0 / vmax) << "H = " << h;
    }
}

TEST(Tetrahedralize, DefaultEdgeLengthIsMedianSurfaceEdge) {
  const TriMesh s = test::make_labelled_box(2.0, 2.0, 2.0, 8, 8, 8);
  VolumeParams p;
  p.edge_length = median_edge_length(s);
  const TetMesh explicit_h = tetrahedralize_surface(s, p);
  const TetMesh by_default = tetrahedralize_surface(s, {});
  EXPECT_EQ(explicit_h.tets, by_default.tets);
  EXPECT_EQ(explicit_h.points, by_default.points);
}

TEST(Tetrahedralize, Deterministic) {
  const TriMesh s = test::make_capped_cylinder(1.0, 2.0, 20, 8);
  const TetMesh a = tetrahedralize_surface(s, {});
  const TetMesh b = tetrahedralize_surface(s, {});
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ(a.boundary_faces, b.boundary_faces);
  EXPECT_EQ(a.boundary_labels, b.boundary_labels);
  EXPECT_EQ(a.boundary_face_tet, b.boundary_face_tet);
}

TEST(Tetrahedralize, VerboseReportGoesToStderrNeverStdout) {
  const TriMesh s = test::make_labelled_box(1, 1, 1, 2, 2, 2);
  VolumeParams p;
  p.quiet = false;
  set_verbosity(Verbosity::normal);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const TetMesh m = tetrahedralize_surface(s, p);
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  set_verbosity(Verbosity::quiet);
  EXPECT_GT(m.num_tets(), 0);
  EXPECT_EQ(out, "");
  EXPECT_NE(err.find("arbormesh: tetgen: "), std::string::npos) << err;
}

TEST(Tetrahedralize, SwitchString) {
  VolumeParams p;
  EXPECT_EQ(tetgen_switches(p, 0.5), "pq1.4/10a5.000000e-01O9/7o/150YMnz");
  EXPECT_EQ(tetgen_switches(p, 0.5, true), "pq1.4/10a5.000000e-01mO9/7o/150YMnz");
  p.preserve_surface = false;
  p.quiet = false;
  p.radius_edge = 2;
  p.min_dihedral_deg = 0;
  p.optimize_level = 2;
  p.optimize_max_dihedral_deg = 165;
  EXPECT_EQ(tetgen_switches(p, 1e-3), "pq2/0a1.000000e-03O2/7o/165nz");
}

// ---- bad input -------------------------------------------------------------------------

TEST(TetrahedralizeBadInput, OpenSurface) {
  TriMesh s = make_open_cylinder(1.0, 2.0, 16, 4);
  s.face_labels.assign(s.triangles.size(), 1);
  try {
    tetrahedralize_surface(s, {});
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("open"), std::string::npos) << e.what();
  }
}

TEST(TetrahedralizeBadInput, NonManifold) {
  // Two boxes sharing one edge: an edge with four triangles.
  TriMesh a = test::make_labelled_box(1, 1, 1, 1, 1, 1);
  TriMesh b = test::make_labelled_box(1, 1, 1, 1, 1, 1, Vec3(1, 1, 0));
  TriMesh s = test::merge(a, b);
  // Weld b's vertices at (1,1,0) and (1,1,1) onto a's.
  for (Tri& t : s.triangles)
    for (int32_t& v : t)
      for (int32_t w = 0; w < a.num_vertices(); ++w)
        if (v >= a.num_vertices() && s.points[v] == a.points[w]) v = w;
  EXPECT_THROW(tetrahedralize_surface(s, {}), TopologyError);
}

TEST(TetrahedralizeBadInput, MissingOrZeroLabels) {
  TriMesh s = test::make_labelled_box(1, 1, 1, 2, 2, 2);
  s.face_labels.clear();
  EXPECT_THROW(tetrahedralize_surface(s, {}), InvalidInput);
  s = test::make_labelled_box(1, 1, 1, 2, 2, 2);
  s.face_labels[5] = 0;
  try {
    tetrahedralize_surface(s, {});
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 5"), std::string::npos) << e.what();
  }
}

TEST(TetrahedralizeBadInput, SelfIntersectingSurfaceNamesALocation) {
  // Two closed boxes that overlap in [0.5, 1] × [0.25, 0.75] × [0.25, 0.75].
  const TriMesh a = test::make_labelled_box(1, 1, 1, 4, 4, 4);
  const TriMesh b = test::make_labelled_box(1, 0.5, 0.5, 4, 2, 2, Vec3(0.5, 0.25, 0.25));
  const TriMesh s = test::merge(a, b);
  try {
    tetrahedralize_surface(s, {});
    FAIL() << "no exception";
  } catch (const StageError& e) {
    FAIL() << "StageError instead of InvalidInput: " << e.what();
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    std::smatch mt;
    const std::regex re(
        R"(input surface self-intersects near \(([-0-9.e+]+), ([-0-9.e+]+), ([-0-9.e+]+)\))");
    ASSERT_TRUE(std::regex_search(msg, mt, re)) << msg;
    const Vec3 p(std::stod(mt[1]), std::stod(mt[2]), std::stod(mt[3]));
    // The point lies where the two surfaces cross: in the closure of the overlap.
    EXPECT_GE(p.x(), 0.5 - 1e-6) << msg;
    EXPECT_LE(p.x(), 1.0 + 1e-6) << msg;
    for (double y : {p.y(), p.z()}) {
      EXPECT_GE(y, 0.25 - 1e-6) << msg;
      EXPECT_LE(y, 0.75 + 1e-6) << msg;
    }
  }
}

TEST(TetrahedralizeBadInput, NestedComponent) {
  const TriMesh outer = test::make_labelled_box(2, 2, 2, 4, 4, 4);
  const TriMesh inner = test::make_labelled_box(0.5, 0.5, 0.5, 2, 2, 2, Vec3(0.75, 0.75, 0.75));
  try {
    tetrahedralize_surface(test::merge(outer, inner), {});
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("inside another"), std::string::npos) << e.what();
  }
}

TEST(TetrahedralizeFailure, NonConvergingRefinementIsStageError) {
  // A dihedral bound of 25° makes TetGen's refinement add points without end; the cap on
  // added points turns that into a StageError instead of exhausting memory.
  const TriMesh s = test::make_capped_cylinder(1.0, 2.0, 16, 6);
  VolumeParams p;
  p.min_dihedral_deg = 25;
  try {
    tetrahedralize_surface(s, p);
    FAIL() << "no exception";
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos) << e.what();
  }
}

TEST(TetrahedralizeFailure, TetGenErrorCodeIsStageError) {
  // Two boxes 1e-9 apart pass the exact self-intersection test, but without -M TetGen
  // merges vertices closer than its tolerance, finds duplicated facets and throws code 3
  // (before the terminatetetgen replacement this crashed the process).
  const TriMesh s = test::merge(test::make_labelled_box(1, 1, 1, 2, 2, 2),
                                test::make_labelled_box(1, 1, 1, 2, 2, 2, Vec3(1 + 1e-9, 0, 0)));
  VolumeParams p;
  p.preserve_surface = false;
  try {
    tetrahedralize_surface(s, p);
    FAIL() << "no exception";
  } catch (const StageError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("TetGen failed"), std::string::npos) << msg;
    EXPECT_NE(msg.find("self-intersection"), std::string::npos) << msg;
  }
  // With -Y -M nothing is merged and the two boxes are meshed (the tolerance is TetGen's).
  const TetMesh m = tetrahedralize_surface(s, {});
  double v = 0;
  for (int64_t t = 0; t < m.num_tets(); ++t) v += tet_volume(m, t);
  EXPECT_NEAR(v, 2.0, 1e-9);
}

TEST(TetrahedralizeBadInput, Parameters) {
  const TriMesh s = test::make_labelled_box(1, 1, 1, 2, 2, 2);
  VolumeParams p;
  p.edge_length = -1;
  EXPECT_THROW(tetrahedralize_surface(s, p), InvalidInput);
  p = {};
  p.edge_length = std::nan("");
  EXPECT_THROW(tetrahedralize_surface(s, p), InvalidInput);
  p = {};
  p.radius_edge = 0.9;
  EXPECT_THROW(tetrahedralize_surface(s, p), InvalidInput);
  p = {};
  p.min_dihedral_deg = 35;
  EXPECT_THROW(tetrahedralize_surface(s, p), InvalidInput);
  p = {};
  p.min_dihedral_deg = -1;
  EXPECT_THROW(tetrahedralize_surface(s, p), InvalidInput);
}

}  // namespace
}  // namespace arbor

namespace arbor {
namespace {

// About a million tets (run with --gtest_also_run_disabled_tests; ~25 s on this machine):
// a long capped cylinder r = 5, L = 50 at H = 0.39 with the default -Y.
TEST(VolumeBenchmark, DISABLED_MillionTetCylinder) {
  const double h = 0.39;
  const int n = static_cast<int>(std::lround(2 * M_PI * 5 / h));
  const int na = static_cast<int>(std::lround(50 / (h * std::sqrt(3.0) / 2)));
  const TriMesh s = test::make_capped_cylinder(5, 50, n, na);
  VolumeParams p;
  p.edge_length = h;
  Stopwatch clock;
  const TetMesh m = tetrahedralize_surface(s, p);
  const double sec = clock.seconds();
  EXPECT_GE(m.num_tets(), 1000000);
  double v = 0;
  for (int64_t t = 0; t < m.num_tets(); ++t) v += tet_volume(m, t);
  EXPECT_NEAR(v, test::capped_cylinder_volume(5, 50, n), 1e-6 * v);
  RecordProperty("tets", std::to_string(m.num_tets()));
  RecordProperty("seconds", std::to_string(sec));
  std::fprintf(stderr, "volume benchmark: %lld tets, %lld points in %.2f s = %.0f tets/s\n",
               static_cast<long long>(m.num_tets()), static_cast<long long>(m.num_points()), sec,
               m.num_tets() / sec);
}

}  // namespace
}  // namespace arbor

// Phantom surfaces through the real pipeline (marching cubes, smoothing, outlets, caps)
// into TetGen: the checks of the cylinder tests, on caps cut by the outlet stage.

#include "core/mesh_check.h"
#include "outlets/find_outlets.h"
#include "outlets/truncate_and_cap.h"
#include "phantoms/phantom.h"
#include "surface/extract.h"
#include "surface/smooth.h"
#include "volume/mesh_volume.h"

namespace arbor {
namespace {

CappedSurface capped_phantom(const PhantomTree& tree, double spacing) {
  TriMesh s = extract_surface(rasterize_mask(tree, phantom_geometry(tree, spacing)));
  smooth_surface(s, SmoothParams{});
  const Topology topo = require_closed_manifold(s, "phantom");
  const OutletResult found = find_outlets(s, topo);
  std::vector<CutPlane> cuts;
  for (const Tip& t : found.tips) cuts.push_back({t.center, t.normal, t.radius});
  return truncate_and_cap(s, topo, cuts);
}

int64_t expect_volume_mesh_of(const CappedSurface& c) {
  const TetMesh m = tetrahedralize_surface(c.mesh);
  expect_consistent(m);
  EXPECT_NEAR(sum_volume(m) / signed_volume(c.mesh), 1.0, 1e-6);
  // Each outlet's faces lie in its cap plane and add up to its cap area.
  const double tol = 1e-9 * bounding_box(c.mesh).diagonal();
  for (const OutletInfo& o : c.outlets) {
    double area = 0, off = 0;
    for (int64_t f = 0; f < m.num_boundary_faces(); ++f) {
      if (m.boundary_labels[f] != o.id) continue;
      const Tri& t = m.boundary_faces[f];
      for (int32_t v : t) off = std::max(off, std::abs((m.points[v] - o.center).dot(o.normal)));
      area += 0.5 * (m.points[t[1]] - m.points[t[0]]).cross(m.points[t[2]] - m.points[t[0]]).norm();
    }
    EXPECT_LE(off, tol) << "outlet " << o.id << " faces leave its plane";
    EXPECT_NEAR(area, o.area, 1e-6 * o.area) << "outlet " << o.id;
  }
  expect_quality(m);
  return m.num_tets();
}

TEST(TetrahedralizePhantom, YBifurcation) {
  const PhantomTree tree = make_y_bifurcation(1.0, 35.0);
  const CappedSurface c = capped_phantom(tree, 0.125);
  ASSERT_EQ(c.outlets.size(), 3u);
  expect_volume_mesh_of(c);
}

TEST(TetrahedralizePhantom, TreeWithFiftyOutlets) {
  // Also: the radius-sized mesh (mesh_volume defaults) of this lung-like tree has at most
  // a quarter of the tets of the uniform median-edge mesh, same outlets, min dihedral ≥ 10°.
  PhantomParams p;  // a lung-like tree with 56 tips (the benchmarks' 250k surface)
  p.seed = 2;
  p.generations = 12;
  p.root_radius = 2.34;
  p.min_radius = 0.5;
  p.asymmetry = 0.3;
  p.spacing = 0.2;
  const PhantomTree tree = make_phantom_tree(p);
  const CappedSurface c = capped_phantom(tree, p.spacing);
  EXPECT_GE(c.outlets.size(), 50u);
  EXPECT_EQ(c.outlets.size(), tree.tips.size());
  const int64_t uniform_tets = expect_volume_mesh_of(c);
  const VolumeResult sized = mesh_volume(c.mesh);
  expect_consistent(sized.mesh);
  EXPECT_EQ(boundary_ids(sized.mesh).size(), c.outlets.size() + 1);
  EXPECT_LE(4 * sized.mesh.num_tets(), uniform_tets)
      << "radius-sized " << sized.mesh.num_tets() << " tets, uniform median edge " << uniform_tets;
  const MeshQuality q = mesh_quality(sized.mesh, sized.surface);
  EXPECT_GE(q.min_dihedral_deg, 10.0);
  EXPECT_EQ(q.faces_non_orthogonal_over_70, 0);
  // With the outlet defaults (axis_depth_radii 3, grow_when_stalled) TetGen leaves tets
  // with all four corners on the surface here (measured 2, at 4.8° and 7.2°); one retry on
  // the surface refined around them removes them. Each outlet keeps its plane and area.
  EXPECT_EQ(sized.boundary_slivers.after, 0);
  EXPECT_LE(sized.boundary_slivers.retries, 1);
  const double tol = 1e-9 * bounding_box(c.mesh).diagonal();
  for (const OutletInfo& o : c.outlets) {
    double area = 0, off = 0;
    for (int64_t f = 0; f < sized.mesh.num_boundary_faces(); ++f) {
      if (sized.mesh.boundary_labels[f] != o.id) continue;
      const Tri& t = sized.mesh.boundary_faces[f];
      const auto& P = sized.mesh.points;
      for (int32_t v : t) off = std::max(off, std::abs((P[v] - o.center).dot(o.normal)));
      area += 0.5 * (P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]).norm();
    }
    EXPECT_LE(off, tol) << "outlet " << o.id << " faces leave its plane";
    EXPECT_NEAR(area, o.area, 1e-6 * o.area) << "outlet " << o.id;
  }
  RecordProperty("uniform_tets", std::to_string(uniform_tets));
  RecordProperty("sized_tets", std::to_string(sized.mesh.num_tets()));
  RecordProperty("boundary_sliver_retries", std::to_string(sized.boundary_slivers.retries));
  std::fprintf(
      stderr,
      "56-outlet tree: uniform median edge %lld tets, radius-sized %lld tets (min dihedral "
      "%.2f deg, %d retries for boundary slivers, %lld before)\n",
      static_cast<long long>(uniform_tets), static_cast<long long>(sized.mesh.num_tets()),
      q.min_dihedral_deg, sized.boundary_slivers.retries,
      static_cast<long long>(sized.boundary_slivers.before));
}

}  // namespace
}  // namespace arbor
