// The tetrahedral mesh the volume stage produces and the writers consume (DESIGN.md §4).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

/// Tetrahedra with their labelled boundary, flat arrays, 0-based indices.
struct TetMesh {
  std::vector<Vec3> points;
  /// Four corners per tet, positive orientation: (b−a)·((c−a)×(d−a)) > 0.
  std::vector<std::array<int32_t, 4>> tets;
  /// Triangles of the domain boundary, counter-clockwise seen from outside.
  std::vector<Tri> boundary_faces;
  /// Surface id per boundary face (1 wall, 2.. outlets; the input surface's face_labels).
  std::vector<int32_t> boundary_labels;
  /// The tet owning each boundary face (the one tet that has the face).
  std::vector<int32_t> boundary_face_tet;
  /// Coordinate frame of the points, "LPS" (ITK's, the default) or "RAS"; the VTK
  /// writers store it as the string field data array "Frame".
  std::string frame = "LPS";

  int64_t num_points() const { return static_cast<int64_t>(points.size()); }
  int64_t num_tets() const { return static_cast<int64_t>(tets.size()); }
  int64_t num_boundary_faces() const { return static_cast<int64_t>(boundary_faces.size()); }
};

/// Signed volume of tet t, positive for the orientation above. O(1).
double tet_volume(const TetMesh& mesh, int64_t t);

/// The distinct boundary ids in increasing order. O(F log F).
std::vector<int32_t> boundary_ids(const TetMesh& mesh);

/// Throws InvalidInput naming `what` when an index is out of range, the per-face arrays
/// differ in size, or the mesh has no tets. O(P + T + F).
void validate_tet_mesh(const TetMesh& mesh, const std::string& what);

/// For each tet face 4t+i (face i of tet t, the one opposite corner i), the other tet
/// that has the same three corners, or -1 when none has. Throws InvalidInput naming `what` for
/// the first face, in the order of (sorted corners, tet), shared by more than two tets.
/// Precondition: validate_tet_mesh passes. O(T) plus a small sort per point, parallel.
std::vector<int32_t> tet_face_neighbours(const TetMesh& m, const std::string& what = "tet mesh");

}  // namespace arbor
