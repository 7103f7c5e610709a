// SimVascular / svMultiPhysics "mesh-complete" folder (DESIGN.md §4).
#pragma once

#include <cstdint>
#include <string>

#include "volume/tet_mesh.h"

namespace arbor {

/// Writes the folder `dir` (created or replaced as a whole):
///  - mesh-complete.mesh.vtu: all points and the tets only; point data Int32
///    "GlobalNodeID" = 1..P, cell data Int32 "GlobalElementID" = 1..T and
///    "ModelRegionID" = 1.
///  - mesh-complete.exterior.vtp: every boundary triangle (outward) on its own compact
///    point set; point data "GlobalNodeID" (1-based id in the .vtu), cell data
///    "ModelFaceID" (the surface id) and "GlobalElementID" (1-based owning tet).
///  - walls_combined.vtp: the same for the wall (id 1) triangles.
///  - mesh-surfaces/wall.vtp, inlet.vtp (inlet_id), outlet_<id>.vtp: one per surface id.
/// The files are written into a temporary folder beside `dir` which is then renamed onto
/// it, so `dir` is either complete or unchanged. Throws InvalidInput for an inconsistent
/// mesh, a mesh without wall faces or a bad inlet_id (see check_inlet_id), IoError
/// naming the file or folder that cannot be written. O(P + T + F).
void write_simvascular(const TetMesh& m, const std::string& dir, int32_t inlet_id);

}  // namespace arbor
