// Coarse triangulations: fewer, larger triangles on the same closed surface (VTK), as in
// surfaces exported by other tools (a coronary STL with 6–10 triangles around a vessel).
#pragma once

#include "core/tri_mesh.h"

namespace arbor {

enum class DecimateMethod {
  quadric,  ///< vtkQuadricDecimation with volume preservation (Garland–Heckbert edge collapses)
  pro       ///< vtkDecimatePro with PreserveTopologyOn, no splitting, no boundary vertex deletion
};

struct DecimateParams {
  DecimateMethod method = DecimateMethod::quadric;  ///< which VTK filter
};

/// `mesh` with about target_reduction of its triangles removed by edge collapses (VTK),
/// vertices compacted, labels dropped. The result is checked: closed, manifold, one
/// component (as the input must be); quadric decimation that breaks this is retried once
/// with DecimateMethod::pro, and a result still failing throws StageError. Deterministic.
/// Throws InvalidInput for target_reduction outside [0, 1) or an input that is not one
/// closed manifold component. O(T log T).
TriMesh decimate_surface(const TriMesh& mesh, double target_reduction,
                         const DecimateParams& p = {});

}  // namespace arbor
