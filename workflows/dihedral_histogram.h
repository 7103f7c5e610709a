// The distribution of dihedral angles of a tetrahedral mesh, read back from the VTU the
// volume stage wrote (mesh-quality.json keeps only the extremes and the median), for the
// histogram of report.html.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace arbor {

struct DihedralHistogram {
  double bin_deg = 5;               ///< width of a bin; bin i holds [i·bin_deg, (i+1)·bin_deg)
  std::vector<int64_t> min_counts;  ///< tets whose smallest dihedral angle falls in each bin
  std::vector<int64_t> max_counts;  ///< tets whose largest dihedral angle falls in each bin
  int64_t tets = 0;                 ///< tetrahedra counted
};

/// Reads the tetrahedra of a VTU file (other cells, e.g. the boundary triangles of
/// mesh.vtu, are ignored) and bins each tet's smallest and largest dihedral angle
/// (volume/quality.h) over [0°, 180°]; 180° falls in the last bin. Throws IoError naming
/// the file when it cannot be read, InvalidInput for bin_deg outside (0, 180]. O(T).
DihedralHistogram dihedral_histogram_vtu(const std::string& vtu_path, double bin_deg = 5);

}  // namespace arbor
