#include "core/geometry.h"

#include <algorithm>
#include <cmath>

namespace arbor {

Vec3 triangle_normal2(const TriMesh& mesh, int32_t t) {
  const Tri& f = mesh.triangles[t];
  const Vec3& a = mesh.points[f[0]];
  return (mesh.points[f[1]] - a).cross(mesh.points[f[2]] - a);
}

double triangle_area(const TriMesh& mesh, int32_t t) {
  return 0.5 * triangle_normal2(mesh, t).norm();
}

double surface_area(const TriMesh& mesh) {
  double s = 0;
  for (int32_t t = 0; t < mesh.num_triangles(); ++t) s += triangle_area(mesh, t);
  return s;
}

std::vector<double> vertex_areas(const TriMesh& mesh) {
  std::vector<double> a(mesh.points.size(), 0.0);
  for (int32_t t = 0; t < mesh.num_triangles(); ++t) {
    const double third = triangle_area(mesh, t) / 3.0;
    for (int32_t v : mesh.triangles[t]) a[v] += third;
  }
  return a;
}

double signed_volume(const TriMesh& mesh) {
  // Sum of tetrahedra against the centroid of the box, for round-off away from origin.
  const Vec3 o = mesh.points.empty() ? Vec3::Zero() : mesh.points[0];
  double v = 0;
  for (const Tri& f : mesh.triangles) {
    const Vec3 a = mesh.points[f[0]] - o, b = mesh.points[f[1]] - o, c = mesh.points[f[2]] - o;
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

BoundingBox bounding_box(const TriMesh& mesh) {
  BoundingBox box;
  for (const Tri& f : mesh.triangles)
    for (int32_t v : f) box.extend(mesh.points[v]);
  return box;
}

double median_edge_length(const TriMesh& mesh) {
  std::vector<double> len;
  len.reserve(3 * mesh.triangles.size());
  for (const Tri& f : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      len.push_back((mesh.points[f[k]] - mesh.points[f[(k + 1) % 3]]).norm());
  if (len.empty()) return 0.0;
  auto mid = len.begin() + len.size() / 2;
  std::nth_element(len.begin(), mid, len.end());
  return *mid;
}

double min_triangle_angle_deg(const TriMesh& mesh, int32_t t) {
  const Tri& f = mesh.triangles[t];
  double best = 180.0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 u = mesh.points[f[(k + 1) % 3]] - mesh.points[f[k]];
    const Vec3 w = mesh.points[f[(k + 2) % 3]] - mesh.points[f[k]];
    const double ang = std::atan2(u.cross(w).norm(), u.dot(w)) * 180.0 / M_PI;
    best = std::min(best, ang);
  }
  return best;
}

}  // namespace arbor
