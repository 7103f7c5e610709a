// Gmsh 4.1 ASCII mesh with physical groups per boundary id (DESIGN.md §4).
#pragma once

#include <cstdint>
#include <string>

#include "volume/tet_mesh.h"

namespace arbor {

/// Physical tag of the volume group "fluid": one more than the largest surface id, so no
/// 2-D and 3-D physical tag coincide (some readers key physical names by tag alone).
int32_t gmsh_fluid_tag(const TetMesh& m);

/// Writes `path` (.msh, Gmsh 4.1 ASCII, `$MeshFormat 4.1 0 8`):
///  - $PhysicalNames: 2-D "wall" (tag 1), "inlet" (tag inlet_id) and "outlet_<id>" (tag
///    id) for every other id; 3-D "fluid" (tag gmsh_fluid_tag).
///  - $Entities: no points or curves, one surface entity per id (entity tag = id,
///    physical tag = id, its bounding box), one volume entity (tag 1) bounded by them.
///  - $Nodes: one block on the volume, node tags 1..P.
///  - $Elements: tets (type 4) on volume 1, tags 1..T; then one block of triangles
///    (type 2, outward) per surface id, tags T+1.., in increasing id order.
/// `inlet_id` -1 names every non-wall id "outlet_<id>". Atomic (no partial file).
/// Throws InvalidInput for an inconsistent mesh or an inlet_id that is not a boundary
/// id other than 1, IoError naming the path when it cannot be written. O(P + T + F).
void write_gmsh(const TetMesh& m, const std::string& path, int32_t inlet_id);

}  // namespace arbor
