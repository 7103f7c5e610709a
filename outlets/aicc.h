// Interior centres of curvature and their weighted average (DESIGN.md §3 steps 2–3).
#pragma once

#include <cstdint>
#include <vector>

#include "core/tri_mesh.h"
#include "outlets/curvature.h"

namespace arbor {

/// Per-vertex interior curvature data: κ_p = min(κ1, κ2, −1e-100), IRC = 1/|κ_p|,
/// ICC c = p − IRC·n, and the AICC weight w = κ_p²·a (a = one third of the area of the
/// triangles around the vertex).
struct IccField {
  std::vector<double> irc;     ///< interior radius of curvature
  std::vector<Vec3> center;    ///< interior centre of curvature
  std::vector<double> weight;  ///< κ_p² · vertex area
};

/// Computes the ICC field from the curvatures. Precondition: `curv` computed on `mesh`.
/// O(V + T).
IccField compute_icc(const TriMesh& mesh, const Curvatures& curv);

/// AICC of the patch given by `vertices`: Σ w_i c_i / Σ w_i. When `previous` is not
/// null, vertices with n_i·(previous − p_i) ≥ 0 get weight 0 (visibility rule).
/// Returns false (and leaves `out`) when every weight is 0. O(count).
bool average_icc(const TriMesh& mesh, const Curvatures& curv, const IccField& icc,
                 const int32_t* vertices, size_t count, const Vec3* previous, Vec3* out);

/// Convenience overload over a vector of vertex ids.
inline bool average_icc(const TriMesh& mesh, const Curvatures& curv, const IccField& icc,
                        const std::vector<int32_t>& vertices, const Vec3* previous, Vec3* out) {
  return average_icc(mesh, curv, icc, vertices.data(), vertices.size(), previous, out);
}

}  // namespace arbor
