// OpenFOAM case folder with the mesh in constant/polyMesh (DESIGN.md §7).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "volume/tet_mesh.h"

namespace arbor {

/// The tet mesh as OpenFOAM's face-based polyMesh.
struct FoamMesh {
  std::vector<std::array<int32_t, 3>> faces;  ///< internal faces first, then patch by patch
  std::vector<int32_t> owner;                 ///< one per face
  std::vector<int32_t> neighbour;             ///< one per internal face
  struct Patch {
    std::string name, type;  ///< "wall"/"wall", "inlet"/"patch", "outlet_<id>"/"patch"
    int32_t id = 0;          ///< the surface id (CellEntityIds)
    int64_t start = 0, size = 0;
  };
  std::vector<Patch> patches;  ///< in increasing surface id
};

/// The corners of tet t other than corner `local` (face `local`), ordered so that the
/// right-hand normal points out of the tet. O(1).
std::array<int32_t, 3> outward_tet_face(const TetMesh& m, int32_t t, int local);

/// OpenFOAM's upper-triangular order: internal faces (shared by two tets) sorted by owner
/// then neighbour, owner < neighbour, each oriented so its right-hand normal points from
/// owner to neighbour; then the boundary faces grouped by surface id (increasing; wall
/// first), oriented outward, ordered by owner within a patch. Patches: `wall` (type
/// wall) for id 1, `inlet` for inlet_id, `outlet_<id>` otherwise (type patch), as in
/// mesh.msh. Throws InvalidInput for an inconsistent mesh (validate_tet_mesh) or a face
/// shared by more than two tets. O(T log T). `neighbours`: tet_face_neighbours(m) when the
/// caller has it (VolumeResult::face_neighbours); computed here when absent or not 4T long.
FoamMesh foam_mesh(const TetMesh& m, int32_t inlet_id,
                   const std::vector<int32_t>* neighbours = nullptr);

/// Writes the folder `dir` (created or replaced as a whole, through a temporary folder):
/// constant/polyMesh/{points,faces,owner,neighbour,boundary} (ASCII, points with 17
/// significant digits) and system/{controlDict,fvSchemes,fvSolution}, a minimal case on
/// which `checkMesh -case DIR` runs as is. Throws InvalidInput as foam_mesh, IoError
/// naming the file that cannot be written. O(T log T).
void write_openfoam(const TetMesh& m, const std::string& dir, int32_t inlet_id,
                    const std::vector<int32_t>* neighbours = nullptr);

}  // namespace arbor
