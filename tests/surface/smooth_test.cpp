#include "surface/smooth.h"

#include <gtest/gtest.h>
#include <omp.h>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/mesh_check.h"
#include "core/shapes.h"
#include "surface/extract.h"
#include "surface_test_util.h"

namespace arbor {
namespace {

using test::make_geometry;
using test::rasterize;

struct Staircase {
  TriMesh mesh;
  std::function<Vec3(const Vec3&)> normal;
  double volume_true = 0;
};

// Marching cubes of a rasterised sphere (radius 9 mm, spacing 0.8 / 0.9 / 1.0).
Staircase staircase_sphere() {
  MaskImage mask;
  mask.geometry = make_geometry({30, 28, 26}, Vec3(3, 4, 5), Vec3(0.8, 0.9, 1.0),
                                test::rotation(Vec3(0, 0, 1), 90.0));
  const Vec3 c = mask.geometry.to_world(Vec3(14.6, 13.4, 12.7));
  const double R = 9.0;
  rasterize(mask, [&](const Vec3& p) { return (p - c).norm() <= R; });
  Staircase s;
  s.mesh = extract_surface(mask);
  s.normal = [c](const Vec3& p) { return Vec3(p - c); };
  s.volume_true = 4.0 / 3.0 * M_PI * R * R * R;
  return s;
}

// Marching cubes of a rasterised capsule (radius 4, axis length 16, rotated grid).
Staircase staircase_capsule() {
  MaskImage mask;
  mask.geometry = make_geometry({44, 30, 30}, Vec3::Zero(), Vec3(0.7, 0.7, 0.9),
                                test::rotation(Vec3(1, 1, 0), 25.0));
  const Vec3 a = mask.geometry.to_world(Vec3(10, 15, 14)),
             b = mask.geometry.to_world(Vec3(33, 14.5, 15.5));
  const double r = 4.0;
  rasterize(mask,
            [&](const Vec3& p) { return (p - test::closest_on_segment(p, a, b)).norm() <= r; });
  Staircase s;
  s.mesh = extract_surface(mask);
  s.normal = [a, b](const Vec3& p) { return Vec3(p - test::closest_on_segment(p, a, b)); };
  s.volume_true = M_PI * r * r * (b - a).norm() + 4.0 / 3.0 * M_PI * r * r * r;
  return s;
}

double min_quality(const TriMesh& m) {
  double q = 1e300;
  for (int32_t t = 0; t < m.num_triangles(); ++t) q = std::min(q, min_triangle_angle_deg(m, t));
  return q;
}

void check_volume_conserving(const Staircase& s, const std::string& name) {
  TriMesh m = s.mesh;
  const double v0 = signed_volume(m);
  const test::AngleStats before = test::normal_angle_stats(m, s.normal);
  SmoothParams p;  // volume_conserving, relaxation 0.5
  p.iterations = 1;
  double worst = 0;
  for (int sweep = 0; sweep < 20; ++sweep) {
    smooth_surface(m, p);
    const double rel = std::abs(signed_volume(m) - v0) / v0;
    worst = std::max(worst, rel);
    ASSERT_LE(rel, 1e-9) << name << ": sweep " << sweep;
  }
  const test::AngleStats after = test::normal_angle_stats(m, s.normal);
  EXPECT_LE(std::abs(signed_volume(m) - v0) / v0, 1e-3);
  EXPECT_LE(after.stddev, 0.5 * before.stddev) << name;
  EXPECT_LT(after.mean, before.mean) << name;
  // No face turned over: every face normal still agrees with the analytic normal.
  EXPECT_LT(after.max, 90.0) << name;
  const MeshReport r = check_mesh(m, name);
  EXPECT_TRUE(r.closed && r.outward && r.components == 1);
  // Smoothing the staircase also brings the volume toward the analytic one? It must not
  // change it at all: the volume stays that of the voxel surface.
  std::printf(
      "[ figures  ] %s: T=%d normal angle mean %.2f -> %.2f deg, stddev %.2f -> %.2f "
      "deg, max %.1f -> %.1f deg; max |dV|/V over 20 sweeps %.2e; V/analytic %.4f; "
      "min angle %.1f deg\n",
      name.c_str(), m.num_triangles(), before.mean, after.mean, before.stddev, after.stddev,
      before.max, after.max, worst, v0 / s.volume_true, min_quality(m));
}

TEST(VolumeConservingSmooth, StaircaseSphereKeepsVolumeAndGetsSmoother) {
  check_volume_conserving(staircase_sphere(), "sphere");
}

TEST(VolumeConservingSmooth, StaircaseCapsuleKeepsVolumeAndGetsSmoother) {
  check_volume_conserving(staircase_capsule(), "capsule");
}

TEST(VolumeConservingSmooth, OneCallOfTwentyEqualsTwentyCallsAndIsDeterministic) {
  const Staircase s = staircase_sphere();
  TriMesh a = s.mesh, b = s.mesh, c = s.mesh;
  SmoothParams p;
  p.iterations = 20;
  smooth_surface(a, p);
  smooth_surface(c, p);
  p.iterations = 1;
  for (int i = 0; i < 20; ++i) smooth_surface(b, p);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    ASSERT_EQ(a.points[i], b.points[i]) << "vertex " << i;
    ASSERT_EQ(a.points[i], c.points[i]) << "vertex " << i;
  }
  EXPECT_EQ(a.triangles, s.mesh.triangles);  // connectivity untouched
}

TEST(VolumeConservingSmooth, ReportCountsMovesAndKeepsLabels) {
  Staircase s = staircase_sphere();
  s.mesh.face_labels.assign(s.mesh.num_triangles(), 1);
  s.mesh.face_labels[5] = 7;
  const TriMesh before = s.mesh;
  const Topology topo = build_topology(s.mesh);
  const SmoothReport r = volume_conserving_smooth(s.mesh, topo, 3, 0.5);
  // Every edge of a closed surface is interior: E = 3T/2.
  EXPECT_EQ(r.edges, 3 * int64_t(before.num_triangles()) / 2);
  EXPECT_EQ(r.moves + r.undone, 3 * r.edges);
  EXPECT_GT(r.moves, r.undone);
  EXPECT_EQ(s.mesh.face_labels, before.face_labels);
  std::printf("[ figures  ] 3 sweeps: %lld moves, %lld undone\n", static_cast<long long>(r.moves),
              static_cast<long long>(r.undone));
}

TEST(VolumeConservingSmooth, RoughSurfaceMovesThatWouldFoldAreUndone) {
  // An icosphere with every vertex pushed in or out by up to 40 % of the radius: with
  // relaxation 1 some edge moves would turn triangles over; they must be undone while
  // the volume stays exact and the surface still gets smoother.
  const Vec3 c(0.5, -1, 2);
  TriMesh m = make_icosphere(1.0, 2, c);
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    const double f = 1.0 + 0.4 * (static_cast<int>((v * 2654435761u) % 9) - 4) / 4.0;
    m.points[v] = c + f * (m.points[v] - c);
  }
  auto normal = [c](const Vec3& p) { return Vec3(p - c); };
  const test::AngleStats before = test::normal_angle_stats(m, normal);
  const double v0 = signed_volume(m);
  const Topology topo = build_topology(m);
  const SmoothReport r = volume_conserving_smooth(m, topo, 20, 1.0);
  EXPECT_GT(r.undone, 0);
  EXPECT_LE(std::abs(signed_volume(m) - v0) / v0, 1e-9);
  double min_area = 1e300;
  for (int32_t t = 0; t < m.num_triangles(); ++t)
    min_area = std::min(min_area, triangle_area(m, t));
  EXPECT_GT(min_area, 1e-6);
  const test::AngleStats after = test::normal_angle_stats(m, normal);
  EXPECT_LT(after.stddev, 0.5 * before.stddev);
  EXPECT_LT(after.max, 90.0);
  std::printf(
      "[ figures  ] rough icosphere: %lld moves, %lld undone; normal angle stddev "
      "%.1f -> %.1f deg, max %.1f -> %.1f deg\n",
      static_cast<long long>(r.moves), static_cast<long long>(r.undone), before.stddev,
      after.stddev, before.max, after.max);
}

TEST(VolumeConservingSmooth, SmoothIcosphereStaysSmooth) {
  // A fine icosphere is already smooth: the volume stays exact, the vertices only
  // redistribute along the surface (umbrella steps have a tangential part), so the
  // radius varies by a fraction of an edge and the face normals stay on the sphere's.
  const Vec3 c(1, 2, 3);
  TriMesh m = make_icosphere(2.0, 3, c);
  const double v0 = signed_volume(m), h = median_edge_length(m);
  auto normal = [c](const Vec3& p) { return Vec3(p - c); };
  const test::AngleStats before = test::normal_angle_stats(m, normal);
  SmoothParams p;
  smooth_surface(m, p);
  EXPECT_LE(std::abs(signed_volume(m) - v0) / v0, 1e-12);
  double dev = 0;
  for (const Vec3& q : m.points) dev = std::max(dev, std::abs((q - c).norm() - 2.0));
  EXPECT_LT(dev, 0.25 * h);
  const test::AngleStats after = test::normal_angle_stats(m, normal);
  EXPECT_LT(after.max, 5.0);
  std::printf(
      "[ figures  ] icosphere: max radial dev %.4f (edge %.3f), normal angle mean "
      "%.2f -> %.2f deg, max %.2f -> %.2f deg\n",
      dev, h, before.mean, after.mean, before.max, after.max);
}

TEST(VolumeConservingSmooth, OpenSurfaceBorderVerticesStayFixed) {
  TriMesh m = make_open_cylinder(1.0, 3.0, 24, 12);
  // Roughen the interior so that smoothing has something to do.
  for (size_t i = 0; i < m.points.size(); ++i) {
    const double z = m.points[i].z();
    if (z > 1e-9 && z < 3.0 - 1e-9)
      m.points[i] *= 1.0 + 0.05 * (static_cast<int>((i * 7919) % 5) - 2) / 2.0;
    m.points[i].z() = z;
  }
  const TriMesh before = m;
  const Topology topo = build_topology(m);
  SmoothParams p;
  smooth_surface(m, p);
  int moved_inner = 0;
  for (size_t i = 0; i < m.points.size(); ++i) {
    const bool border =
        std::abs(before.points[i].z()) < 1e-9 || std::abs(before.points[i].z() - 3.0) < 1e-9;
    if (border)
      EXPECT_EQ(m.points[i], before.points[i]) << "border vertex " << i;
    else
      moved_inner += m.points[i] != before.points[i];
  }
  EXPECT_GT(moved_inner, 0);
  // The roughness (spread of the distance to the axis) drops.
  auto spread = [](const TriMesh& t) {
    double s = 0, s2 = 0;
    for (const Vec3& q : t.points) {
      const double r = std::hypot(q.x(), q.y());
      s += r, s2 += r * r;
    }
    const double n = static_cast<double>(t.points.size());
    return std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n)));
  };
  EXPECT_LT(spread(m), 0.5 * spread(before));
}

// A voxelised sphere of radius R = 12 mm on a 0.5 mm grid (24 voxels), centre off the grid.
struct BigSphere {
  TriMesh mesh;
  Vec3 c;
  double R = 12.0;
};
BigSphere big_sphere() {
  BigSphere s;
  MaskImage mask;
  mask.geometry = make_geometry({56, 56, 56}, Vec3(-1, 2, 0.5), Vec3(0.5, 0.5, 0.5),
                                Eigen::Matrix3d::Identity());
  s.c = mask.geometry.to_world(Vec3(27.3, 27.6, 27.9));
  rasterize(mask, [&](const Vec3& p) { return (p - s.c).norm() <= s.R; });
  s.mesh = extract_surface(mask);
  return s;
}

double rms_sphere_distance(const TriMesh& m, const Vec3& c, double R) {
  double s2 = 0;
  for (const Vec3& q : m.points) s2 += ((q - c).norm() - R) * ((q - c).norm() - R);
  return std::sqrt(s2 / static_cast<double>(m.points.size()));
}

TEST(VolumeConservingSmooth, SameResultForAnyThreadCount) {
  const BigSphere s = big_sphere();
  const int saved = omp_get_max_threads();
  std::vector<TriMesh> out;
  std::vector<SmoothReport> reps;
  for (int threads : {1, 2, 4, 8}) {
    omp_set_num_threads(threads);
    TriMesh m = s.mesh;
    const Topology topo = build_topology(m);
    reps.push_back(volume_conserving_smooth(m, topo, 20, 0.5));
    out.push_back(std::move(m));
  }
  omp_set_num_threads(saved);
  // The sweeps must really run in parallel: many chunks in each colour.
  EXPECT_GT(reps[0].chunks, 8 * reps[0].colours) << "too few chunks per colour";
  for (size_t r = 1; r < out.size(); ++r) {
    EXPECT_EQ(reps[r].moves, reps[0].moves);
    EXPECT_EQ(reps[r].undone, reps[0].undone);
    ASSERT_EQ(out[r].points.size(), out[0].points.size());
    for (size_t i = 0; i < out[0].points.size(); ++i)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(out[r].points[i][k], out[0].points[i][k])
            << "run " << r << " vertex " << i << " coordinate " << k;
  }
  // And it did move the vertices.
  EXPECT_NE(out[0].points, s.mesh.points);
  std::printf("[ figures  ] sphere T=%d: %lld chunks in %lld colours, %lld moves, %lld undone\n",
              s.mesh.num_triangles(), static_cast<long long>(reps[0].chunks),
              static_cast<long long>(reps[0].colours), static_cast<long long>(reps[0].moves),
              static_cast<long long>(reps[0].undone));
}

TEST(VolumeConservingSmooth, VoxelisedSphereGetsCloserToTheTrueSphere) {
  BigSphere s = big_sphere();
  const double v0 = signed_volume(s.mesh);
  const double rms0 = rms_sphere_distance(s.mesh, s.c, s.R);
  SmoothParams p;  // 20 sweeps, relaxation 0.5, crossings undone
  smooth_surface(s.mesh, p);
  const double rms1 = rms_sphere_distance(s.mesh, s.c, s.R);
  const double dv = std::abs(signed_volume(s.mesh) - v0) / v0;
  EXPECT_LE(dv, 1e-12);
  // The staircase is 0.10 mm (0.2 voxel) from the sphere in RMS; 20 sweeps must bring it
  // under 30 % of that. The earlier single-threaded sweep (one global scrambled
  // order) measured 0.02700 mm here: the parallel, coloured order must stay within 2 %.
  EXPECT_LT(rms1, 0.3 * rms0);
  EXPECT_LT(rms1, 1.02 * 0.02700);
  std::printf(
      "[ figures  ] sphere R=%.1f mm, h=0.5 mm, T=%d: RMS distance to the sphere %.5f -> "
      "%.5f mm; |dV|/V %.2e; V/analytic %.5f\n",
      s.R, s.mesh.num_triangles(), rms0, rms1, dv, v0 / (4.0 / 3.0 * M_PI * s.R * s.R * s.R));
}

TEST(WindowedSinc, ReducesSpread) {
  const Staircase s = staircase_sphere();
  TriMesh m = s.mesh;
  const double v0 = signed_volume(m);
  const test::AngleStats before = test::normal_angle_stats(m, s.normal);
  SmoothParams p;
  p.method = SmoothingMethod::windowed_sinc;
  smooth_surface(m, p);
  const test::AngleStats after = test::normal_angle_stats(m, s.normal);
  EXPECT_LE(after.stddev, 0.5 * before.stddev);
  EXPECT_EQ(m.triangles, s.mesh.triangles);
  const double dv = (signed_volume(m) - v0) / v0;
  EXPECT_LT(std::abs(dv), 0.05);
  std::printf("[ figures  ] windowed_sinc sphere: stddev %.2f -> %.2f deg, dV/V %.2e\n",
              before.stddev, after.stddev, dv);
}

TEST(NoSmoothing, LeavesPointsUnchanged) {
  const Staircase s = staircase_capsule();
  TriMesh m = s.mesh;
  SmoothParams p;
  p.method = SmoothingMethod::none;
  smooth_surface(m, p);
  EXPECT_EQ(m.points, s.mesh.points);
  EXPECT_EQ(m.triangles, s.mesh.triangles);
  // iterations = 0 is also a no-op for the other methods.
  p.method = SmoothingMethod::volume_conserving;
  p.iterations = 0;
  smooth_surface(m, p);
  EXPECT_EQ(m.points, s.mesh.points);
}

TEST(SmoothingMethod, ParseNames) {
  EXPECT_EQ(parse_smoothing_method("volume_conserving"), SmoothingMethod::volume_conserving);
  EXPECT_EQ(parse_smoothing_method("windowed_sinc"), SmoothingMethod::windowed_sinc);
  EXPECT_EQ(parse_smoothing_method("none"), SmoothingMethod::none);
  for (SmoothingMethod m :
       {SmoothingMethod::volume_conserving, SmoothingMethod::windowed_sinc, SmoothingMethod::none})
    EXPECT_EQ(parse_smoothing_method(smoothing_method_name(m)), m);
  try {
    parse_smoothing_method("laplace");
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("laplace"), std::string::npos);
    EXPECT_NE(w.find("volume_conserving"), std::string::npos);
    EXPECT_NE(w.find("windowed_sinc"), std::string::npos);
    EXPECT_NE(w.find("none"), std::string::npos);
  }
}

TEST(SmoothSurface, BadParametersAndInput) {
  TriMesh m = make_icosphere(1.0, 1);
  SmoothParams p;
  p.relaxation = 0;
  EXPECT_THROW(smooth_surface(m, p), InvalidInput);
  p.relaxation = 1.5;
  EXPECT_THROW(smooth_surface(m, p), InvalidInput);
  p.relaxation = 0.5;
  p.iterations = -1;
  EXPECT_THROW(smooth_surface(m, p), InvalidInput);
  p.iterations = 5;
  p.passband = 0;
  EXPECT_THROW(smooth_surface(m, p), InvalidInput);
  p.passband = 0.1;
  TriMesh empty;
  EXPECT_THROW(smooth_surface(empty, p), InvalidInput);
  // Three triangles on one edge: non-manifold.
  TriMesh fin;
  fin.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1)};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_THROW(smooth_surface(fin, p), TopologyError);
}

}  // namespace
}  // namespace arbor
