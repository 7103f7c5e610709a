// Small geometric measures of a TriMesh.
#pragma once

#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

struct BoundingBox {
  Vec3 min = Vec3::Constant(1e300), max = Vec3::Constant(-1e300);
  void extend(const Vec3& p) { min = min.cwiseMin(p), max = max.cwiseMax(p); }
  Vec3 size() const { return max - min; }
  double diagonal() const { return size().norm(); }
};

/// Area-weighted (unnormalised, |n| = 2·area) normal of triangle t.
Vec3 triangle_normal2(const TriMesh& mesh, int32_t t);

/// Area of triangle t.
double triangle_area(const TriMesh& mesh, int32_t t);

/// Total surface area. O(T).
double surface_area(const TriMesh& mesh);

/// One third of the area of the triangles around each vertex (the lumped vertex area).
std::vector<double> vertex_areas(const TriMesh& mesh);

/// Enclosed volume by the divergence theorem; positive for a closed outward surface.
/// Meaningful only for a closed surface. O(T).
double signed_volume(const TriMesh& mesh);

/// Bounding box of the vertices referenced by triangles.
BoundingBox bounding_box(const TriMesh& mesh);

/// Median edge length over all triangle edges (each interior edge counted twice). O(T).
double median_edge_length(const TriMesh& mesh);

/// Smallest interior angle of triangle t, in degrees.
double min_triangle_angle_deg(const TriMesh& mesh, int32_t t);

}  // namespace arbor
