// Quality figures of a tetrahedral mesh (written as DIR/mesh-quality.json by the CLI).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/tri_mesh.h"
#include "volume/tet_mesh.h"

namespace arbor {

struct MeshQuality {
  int64_t tets = 0, points = 0;
  double min_dihedral_deg = 0;     ///< smallest dihedral angle of any tet
  double median_dihedral_deg = 0;  ///< median over tets of each tet's smallest dihedral angle
  double max_dihedral_deg = 0;     ///< largest dihedral angle of any tet
  int64_t tets_below_10_deg = 0;   ///< tets whose smallest dihedral angle is below 10°
  int64_t tets_below_10_deg_all_on_surface =
      0;  ///< of those, tets whose 4 corners lie on the boundary
  /// Circumradius / shortest edge (regular tet: √6/4 ≈ 0.612) at the 50th, 90th, 99th,
  /// 99.9th percentile and the maximum (nearest-rank percentiles).
  std::vector<double> radius_edge_percentiles;
  /// OpenFOAM's measures (checkMesh, primitiveMeshTools), cell centre = tet centroid:
  /// non-orthogonality of an internal face = angle between its area vector and the line
  /// from owner to neighbour centre; skewness as OpenFOAM defines it (internal and
  /// boundary faces, checkMesh fails above 4).
  double max_non_orthogonality_deg = 0;
  int64_t faces_non_orthogonal_over_70 = 0;  ///< checkMesh's "severely non-orthogonal" faces
  double max_skewness = 0;
  double volume = 0;          ///< sum of the tet volumes
  double surface_volume = 0;  ///< volume enclosed by the input surface (divergence theorem)
  struct Face {
    int32_t id;
    int64_t faces;
    double area;
  };
  std::vector<Face> per_id;  ///< boundary faces and area per surface id, increasing id
};

/// The percentile levels of MeshQuality::radius_edge_percentiles.
inline const std::vector<double>& radius_edge_levels() {
  static const std::vector<double> levels{50, 90, 99, 99.9, 100};
  return levels;
}

/// Smallest and largest of the six dihedral angles of a tet, in degrees.
void tet_dihedral_range_deg(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                            double& min_deg, double& max_deg);

/// Circumradius over shortest edge of a tet (infinite for a flat tet).
double tet_radius_edge(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Measures the mesh. `surface` is the surface it was made from (for surface_volume; an
/// empty TriMesh gives 0). Precondition: validate_tet_mesh passes. O(T) plus
/// O(T) selection for the percentiles. `neighbours`: tet_face_neighbours(mesh) when the
/// caller has it (VolumeResult::face_neighbours); computed here when absent or not 4T long.
MeshQuality mesh_quality(const TetMesh& mesh, const TriMesh& surface,
                         const std::vector<int32_t>* neighbours = nullptr);

/// {"format": "arbormesh.mesh-quality/1", "tets", "points", "min_dihedral_deg",
///  "median_dihedral_deg", "max_dihedral_deg", "tets_below_10_deg",
///  "tets_below_10_deg_all_on_surface", "openfoam": {"max_non_orthogonality_deg",
///  "severely_non_orthogonal_faces", "max_skewness"},
///  "radius_edge": {"p50", "p90", "p99",
///  "p99.9", "max"}, "volume", "surface_volume", "volume_relative_difference",
///  "surfaces": [{"id", "faces", "area"}]}
nlohmann::json quality_json(const MeshQuality& q);

}  // namespace arbor
