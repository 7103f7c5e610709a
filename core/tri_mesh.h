// The triangle surface every stage exchanges: flat arrays, like a file (DESIGN.md §2).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace arbor {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<int32_t, 3>;

/// A triangle soup with shared vertices. Triangles are counter-clockwise seen from
/// outside; `face_labels` is empty or holds one label (CellEntityIds) per triangle.
struct TriMesh {
  std::vector<Vec3> points;
  std::vector<Tri> triangles;
  std::vector<int32_t> face_labels;

  int32_t num_vertices() const { return static_cast<int32_t>(points.size()); }
  int32_t num_triangles() const { return static_cast<int32_t>(triangles.size()); }
  bool has_labels() const { return !face_labels.empty(); }
};

/// Throws InvalidInput naming `what` when the mesh is empty, a triangle refers to a
/// vertex out of range or repeats a vertex, a coordinate is NaN/inf, or the label
/// array has the wrong size. O(V + T).
void validate_mesh(const TriMesh& mesh, const std::string& what);

}  // namespace arbor
