// Tests of remesh_band on the band next to a plane cut of a capsule (a cylinder of
// radius kR): the cut is made by truncate_surface without band improvement, the band
// (the cut triangles and two rings beyond) is remeshed alone and put back.
#include "outlets/band_remesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "capsule_cuts.h"
#include "core/boundary_loops.h"
#include "core/geometry.h"
#include "core/mesh_check.h"
#include "core/plane_geometry.h"
#include "core/shapes.h"
#include "core/topology.h"
#include "outlets/truncate.h"

namespace arbor {
namespace {

using test::kL;
using test::kR;
using test::plane_at;

constexpr int kSegments = 64;  // around the capsule

// A cut capsule and the band next to its rim, in the band's local numbering.
struct CutBand {
  CutPlane cut;
  TriMesh cut_mesh;  // the truncated capsule (one rim, no band work)
  BandMesh band;
  std::vector<int32_t> global;   // band-local → cut_mesh vertex
  std::vector<int32_t> outside;  // cut_mesh triangles not in the band
};

CutBand make_cut_band(double tilt_deg) {
  CutBand cb;
  const TriMesh caps = make_capsule(kR, kL, kSegments);
  cb.cut = plane_at(6.0, tilt_deg, true);
  TruncateParams p;
  p.band.passes = 0;
  CutResult res = truncate_surface(caps, build_topology(caps), {cb.cut}, p);
  EXPECT_EQ(res.rims.size(), 1u);
  cb.cut_mesh = std::move(res.mesh);
  const TriMesh& m = cb.cut_mesh;
  // The band: triangles touching the rim, then two rings of triangles around those.
  std::vector<char> in_band(m.triangles.size(), 0);
  std::vector<char> reached(m.points.size(), 0);
  for (int32_t v : res.rims[0]) reached[v] = 1;
  for (int ring = 0; ring < 3; ++ring) {
    std::vector<char> next = reached;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      const Tri& f = m.triangles[t];
      if (in_band[t] || !(reached[f[0]] || reached[f[1]] || reached[f[2]])) continue;
      in_band[t] = 1;
      for (int32_t v : f) next[v] = 1;
    }
    reached = next;
  }
  std::vector<int32_t> local(m.points.size(), -1);
  auto loc = [&](int32_t g) {
    if (local[g] < 0) {
      local[g] = static_cast<int32_t>(cb.global.size());
      cb.global.push_back(g);
      cb.band.points.push_back(m.points[g]);
    }
    return local[g];
  };
  for (int32_t v : res.rims[0]) cb.band.rim.push_back(loc(v));
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    if (!in_band[t]) {
      cb.outside.push_back(static_cast<int32_t>(t));
      continue;
    }
    const Tri& f = m.triangles[t];
    cb.band.triangles.push_back({loc(f[0]), loc(f[1]), loc(f[2])});
    cb.band.labels.push_back(m.face_labels[t]);
  }
  cb.band.on_other_rim.assign(cb.band.points.size(), 0);
  cb.band.plane_point = cb.cut.point;
  cb.band.plane_normal = cb.cut.normal.normalized();
  return cb;
}

// The cut surface with the (remeshed) band put back; unused vertices dropped.
TriMesh reassemble(const CutBand& cb, std::vector<int32_t>* rim_out) {
  const TriMesh& m = cb.cut_mesh;
  const BandMesh& b = cb.band;
  std::vector<Vec3> pts = m.points;
  std::vector<int32_t> global = cb.global;
  for (size_t v = 0; v < b.points.size(); ++v) {
    if (v >= global.size()) global.push_back(-1);
    if (b.vertex_removed.size() > v && b.vertex_removed[v]) continue;
    if (global[v] < 0) {
      global[v] = static_cast<int32_t>(pts.size());
      pts.push_back(b.points[v]);
    } else {
      pts[global[v]] = b.points[v];
    }
  }
  std::vector<Tri> tris;
  for (int32_t t : cb.outside) tris.push_back(m.triangles[t]);
  for (size_t t = 0; t < b.triangles.size(); ++t) {
    if (b.triangle_removed.size() > t && b.triangle_removed[t]) continue;
    const Tri& f = b.triangles[t];
    tris.push_back({global[f[0]], global[f[1]], global[f[2]]});
  }
  std::vector<int32_t> map(pts.size(), -1);
  TriMesh out;
  for (Tri& f : tris)
    for (int32_t& v : f) {
      if (map[v] < 0) {
        map[v] = static_cast<int32_t>(out.points.size());
        out.points.push_back(pts[v]);
      }
      v = map[v];
    }
  out.triangles = std::move(tris);
  if (rim_out) {
    rim_out->clear();
    for (int32_t v : b.rim) rim_out->push_back(map[global[v]]);
  }
  return out;
}

// Calls f(triangle) for every triangle of the band not removed.
template <class F>
void for_each_live_triangle(const BandMesh& b, F f) {
  for (size_t t = 0; t < b.triangles.size(); ++t)
    if (!(b.triangle_removed.size() > t && b.triangle_removed[t])) f(b.triangles[t]);
}

double band_min_angle(const BandMesh& b) {
  double a = 180.0;
  for_each_live_triangle(b, [&](const Tri& f) {
    a = std::min(a, min_angle_deg(b.points[f[0]], b.points[f[1]], b.points[f[2]]));
  });
  return a;
}

double band_area(const BandMesh& b) {
  double a = 0.0;
  for_each_live_triangle(b, [&](const Tri& f) {
    a += 0.5 * (b.points[f[1]] - b.points[f[0]]).cross(b.points[f[2]] - b.points[f[0]]).norm();
  });
  return a;
}

double longest_edge(const BandMesh& b) {
  double l = 0.0;
  for_each_live_triangle(b, [&](const Tri& f) {
    for (int i = 0; i < 3; ++i) l = std::max(l, (b.points[f[i]] - b.points[f[(i + 1) % 3]]).norm());
  });
  return l;
}

// Area of the rim polygon about the plane normal, and its longest edge.
double rim_polygon_area(const BandMesh& b, double* longest) {
  Vec3 s = Vec3::Zero();
  *longest = 0.0;
  const size_t n = b.rim.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3 &p = b.points[b.rim[i]], &q = b.points[b.rim[(i + 1) % n]];
    s += (p - b.plane_point).cross(q - b.plane_point);
    *longest = std::max(*longest, (q - p).norm());
  }
  return 0.5 * s.dot(b.plane_normal);
}

class TruncateBandRemesh : public ::testing::TestWithParam<double> {};

TEST_P(TruncateBandRemesh, ImprovesTheBandAndKeepsItsBorderAndRim) {
  CutBand cb = make_cut_band(GetParam());
  const BandMesh before = cb.band;
  const BandRemeshParams p;
  const double angle_before = band_min_angle(before);
  const double area_before = band_area(before);
  double edge_before = 0.0;
  const double rim_area_before = rim_polygon_area(before, &edge_before);
  const int64_t ops = remesh_band(cb.band, p);
  const BandMesh& b = cb.band;
  ASSERT_GT(ops, 0);
  ASSERT_EQ(b.frozen.size(), b.points.size());
  ASSERT_EQ(b.triangle_removed.size(), b.triangles.size());
  // The smallest angle never drops below min(what it was, the bar); it rises here.
  const double angle_after = band_min_angle(b);
  std::printf("tilt %g: %lld operations, min angle %.3f -> %.3f deg, %zu -> %zu rim vertices\n",
              GetParam(), static_cast<long long>(ops), angle_before, angle_after, before.rim.size(),
              b.rim.size());
  EXPECT_GE(angle_after, std::min(angle_before, p.good_angle_deg));
  EXPECT_GT(angle_after, angle_before);
  // On these cuts every band triangle ends at or above the bar.
  EXPECT_GE(angle_after, p.good_angle_deg);
  // Frozen vertices (the band's outer border) neither move nor go; there are some.
  int frozen = 0;
  for (size_t v = 0; v < before.points.size(); ++v)
    if (b.frozen[v]) {
      ++frozen;
      EXPECT_FALSE(b.vertex_removed[v]) << v;
      EXPECT_EQ(b.points[v], before.points[v]) << v;
    }
  EXPECT_GT(frozen, 0);
  // The rim stays in the plane (to rounding), a closed loop of distinct live vertices.
  const double scale = kL + 2 * kR;
  std::set<int32_t> rim_set(b.rim.begin(), b.rim.end());
  EXPECT_EQ(rim_set.size(), b.rim.size());
  EXPECT_GE(b.rim.size(), 8u);
  for (int32_t v : b.rim) {
    EXPECT_FALSE(b.vertex_removed[v]);
    EXPECT_LE(std::abs(b.plane_normal.dot(b.points[v] - b.plane_point)), 1e-12 * scale);
  }
  // Inner vertices stay on the kept side of the plane.
  for (size_t v = 0; v < b.points.size(); ++v)
    if (!b.vertex_removed[v] && !rim_set.count(static_cast<int32_t>(v))) {
      EXPECT_LT(b.plane_normal.dot(b.points[v] - b.plane_point), 0.0) << v;
    }
  // Labels are carried.
  for (size_t t = 0; t < b.triangles.size(); ++t)
    if (!b.triangle_removed[t]) {
      EXPECT_EQ(b.labels[t], 1);
    }
  // Put back, the surface is manifold and open along the rim alone: one border loop, the
  // band's rim, and the Euler characteristic of a disk (a tube closed at one end).
  std::vector<int32_t> rim;
  const TriMesh out = reassemble(cb, &rim);
  const Topology topo = require_manifold(out, "remeshed band");
  const auto loops = boundary_loops(out, topo);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(std::set<int32_t>(loops[0].begin(), loops[0].end()),
            std::set<int32_t>(rim.begin(), rim.end()));
  EXPECT_EQ(euler_characteristic(out, topo), 1);
  // Area. The band's vertices lie on the cylinder of radius kR or near it (crossing
  // points on chords, relaxed vertices moved tangentially), so its flat triangles fall
  // short of the cylinder's area by at most the chordal deficit of their widest arc:
  // 1 − sin(φ/2)/(φ/2), φ = 2 asin(L / 2kR) for the longest band edge L (before or
  // after). Before and after both approximate the same cylinder area to that, so their
  // difference is at most twice it.
  const double h = [&] {
    double perim = 0.0;
    const size_t n = before.rim.size();
    for (size_t i = 0; i < n; ++i)
      perim += (before.points[before.rim[i]] - before.points[before.rim[(i + 1) % n]]).norm();
    return perim / static_cast<double>(n);
  }();
  const double longest = std::max(longest_edge(before), longest_edge(b));
  const double half = std::asin(std::min(1.0, longest / (2.0 * kR)));
  const double area_tol = 2.0 * (1.0 - std::sin(half) / half);
  const double area_after = band_area(b);
  std::printf("band area %.6f -> %.6f (relative change %.2e, bound %.2e, longest edge %.4f)\n",
              area_before, area_after, std::abs(area_after - area_before) / area_before, area_tol,
              longest);
  EXPECT_LE(std::abs(area_after - area_before), area_tol * area_before);
  // The rim polygon's vertices lie on the capsule's kSegments-gon prism, in the plane:
  // between the ellipses of semi-axes (a, b) = (kR / cos(tilt), kR) scaled by cos(π /
  // kSegments) (the prism's inscribed cylinder) and by 1 (its circumscribed one). So its
  // area is at most the outer ellipse's, and at least the inner one's less perimeter ×
  // sagitta of its longest edge L (L² κ_max / 8, κ_max = a / b² for the outer ellipse).
  double edge_after = 0.0;
  const double rim_area_after = rim_polygon_area(b, &edge_after);
  const double ea = kR / std::cos(GetParam() * M_PI / 180.0), eb = kR;
  const double inner = std::cos(M_PI / kSegments);
  const double perimeter = 2.0 * M_PI * ea;  // bounds the ellipse's perimeter from above
  const double kmax = ea / (eb * eb);
  for (const auto& [area, edge] :
       {std::pair{rim_area_before, edge_before}, std::pair{rim_area_after, edge_after}}) {
    EXPECT_LE(area, M_PI * ea * eb * (1.0 + 1e-12));
    EXPECT_GE(area, M_PI * ea * eb * inner * inner - perimeter * edge * edge * kmax / 8.0);
  }
  EXPECT_LE(edge_after, p.long_rim_edge * h * (1.0 + 1e-12));
}

INSTANTIATE_TEST_SUITE_P(Tilts, TruncateBandRemesh, ::testing::Values(0.0, 30.0, 50.0));

TEST(TruncateBandRemeshParams, NoPassesLeaveTheBandAlone) {
  CutBand cb = make_cut_band(30.0);
  const BandMesh before = cb.band;
  BandRemeshParams p;
  p.passes = 0;
  EXPECT_EQ(remesh_band(cb.band, p), 0);
  EXPECT_EQ(cb.band.points, before.points);
  EXPECT_EQ(cb.band.triangles, before.triangles);
  EXPECT_EQ(cb.band.rim, before.rim);
}

}  // namespace
}  // namespace arbor
