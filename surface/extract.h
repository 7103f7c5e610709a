// Closed surfaces from images: marching cubes (VTK flying edges) in the physical frame.
#pragma once

#include <vector>

#include "core/components.h"
#include "core/image.h"
#include "core/tri_mesh.h"

namespace arbor {

struct ExtractParams {
  bool largest_component = true;  ///< keep only the connected component with most triangles
};

/// The boundary of the set voxels (value != 0) of `mask`, by flying edges at 0.5 on the
/// mask padded by one empty voxel on every side (so an object touching the image border
/// still gives a closed surface). Points are in the image's physical frame,
/// p = origin + direction · (spacing ∘ ijk) (VTK 9.1's vtkImageData ignores the direction,
/// so it is applied here, and the triangle order is fixed when det(direction) < 0).
/// Result: closed, manifold, triangles counter-clockwise seen from outside the solid, one
/// component (outward, positive volume) when `largest_component`; otherwise every
/// component, where the surfaces of cavities inside an object face into the cavity.
/// Vertex order is the flying-edges order (spatially coherent). Deterministic.
/// Throws InvalidInput for an inconsistent geometry (voxel count, spacing ≤ 0, singular
/// direction), StageError "...: mask is empty (no voxel set)" for an all-zero mask.
/// `left_out` (if given) receives the components not kept (largest_component), largest
/// area first, in the physical frame.
/// O(number of voxels + T).
TriMesh extract_surface(const MaskImage& mask, const ExtractParams& p = {},
                        std::vector<ComponentSize>* left_out = nullptr);

/// The same for a scalar field whose INSIDE is value < level (a signed distance field at
/// level 0, a CT level set). Grid values within a thousandth of a typical crossing step
/// of the level are nudged away from it, so no triangle degenerates (the surface moves
/// by at most ~0.001 voxel). Throws InvalidInput for an inconsistent geometry or a
/// non-finite value, StageError when no value lies below `level`.
/// O(number of voxels + T).
TriMesh extract_isosurface(const GrayImage& field, double level, const ExtractParams& p = {});

}  // namespace arbor
