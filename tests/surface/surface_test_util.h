// Fixtures for the surface tests: rasterised analytic shapes and normal statistics.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "core/geometry.h"
#include "core/image.h"
#include "core/tri_mesh.h"

namespace arbor::test {

inline std::string tmp_dir(const std::string& sub) {
  const std::string d = std::string(ARBOR_TEST_TMP) + "/surface/" + sub;
  std::filesystem::create_directories(d);
  return d;
}

inline ImageGeometry make_geometry(std::array<int64_t, 3> size, const Vec3& origin,
                                   const Vec3& spacing, const Eigen::Matrix3d& direction) {
  ImageGeometry g;
  g.size = size;
  g.origin = origin;
  g.spacing = spacing;
  g.direction = direction;
  return g;
}

/// Sets every voxel whose centre (world frame) satisfies `inside`. Returns the count.
inline int64_t rasterize(MaskImage& mask, const std::function<bool(const Vec3&)>& inside) {
  const ImageGeometry& g = mask.geometry;
  mask.voxels.assign(g.num_voxels(), 0);
  int64_t n = 0;
  for (int64_t k = 0; k < g.size[2]; ++k)
    for (int64_t j = 0; j < g.size[1]; ++j)
      for (int64_t i = 0; i < g.size[0]; ++i)
        if (inside(g.to_world(Vec3(i, j, k)))) {
          mask.at(i, j, k) = 1;
          ++n;
        }
  return n;
}

/// Closest point to p on the segment [a, b].
inline Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return a + t * d;
}

inline Eigen::Matrix3d rotation(const Vec3& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

/// Mean and standard deviation (degrees) of the angle between each face normal and the
/// analytic normal at the face centroid.
struct AngleStats {
  double mean = 0, stddev = 0, max = 0;
};
inline AngleStats normal_angle_stats(const TriMesh& m,
                                     const std::function<Vec3(const Vec3&)>& normal) {
  double s = 0, s2 = 0, mx = 0;
  const int32_t nt = m.num_triangles();
  for (int32_t t = 0; t < nt; ++t) {
    const Vec3 n = triangle_normal2(m, t).normalized();
    const Vec3 c =
        (m.points[m.triangles[t][0]] + m.points[m.triangles[t][1]] + m.points[m.triangles[t][2]]) /
        3.0;
    const double a = std::acos(std::clamp(n.dot(normal(c).normalized()), -1.0, 1.0)) * 180.0 / M_PI;
    s += a, s2 += a * a, mx = std::max(mx, a);
  }
  AngleStats r;
  r.mean = s / nt;
  r.stddev = std::sqrt(std::max(0.0, s2 / nt - r.mean * r.mean));
  r.max = mx;
  return r;
}

/// Centroid of the enclosed solid (divergence theorem over tetrahedra against point 0).
inline Vec3 volume_centroid(const TriMesh& m) {
  const Vec3 o = m.points[0];
  Vec3 c = Vec3::Zero();
  double v = 0;
  for (const Tri& f : m.triangles) {
    const Vec3 a = m.points[f[0]] - o, b = m.points[f[1]] - o, d = m.points[f[2]] - o;
    const double w = a.dot(b.cross(d));
    c += w * (a + b + d) / 4.0;
    v += w;
  }
  return o + c / v;
}

}  // namespace arbor::test
