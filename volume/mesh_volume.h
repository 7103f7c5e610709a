// The volume stage's meshing: sizing from the anatomy, wall remeshing, TetGen.
#pragma once

#include "core/tri_mesh.h"
#include "volume/boundary_slivers.h"
#include "volume/tet_mesh.h"
#include "volume/tetrahedralize.h"

namespace arbor {

/// What mesh_volume did besides the mesh.
struct VolumeResult {
  TetMesh mesh;
  /// tet_face_neighbours(mesh), as TetGen gave it (for mesh_quality and write_openfoam).
  std::vector<int32_t> face_neighbours;
  TriMesh surface;           ///< the surface TetGen meshed (the remeshed wall and the caps)
  double expected_tets = 0;  ///< the estimate printed before TetGen ran
  double min_edge = 0, max_edge = 0;  ///< range of the target edge length (mm)
  double min_wall_angle_deg = 0;      ///< smallest wall triangle angle of `surface`
  bool remesh_fell_back = false;  ///< the remeshed wall crossed itself; the given wall was meshed
  int remesh_kept_rounds = 0;     ///< remeshes with more of the given wall kept before the one used
  int64_t remesh_kept_triangles = 0;  ///< given wall triangles kept around crossings
  int64_t slivers_before = 0,
          slivers_after = 0;  ///< tets below min_dihedral_deg around the sliver pass
  /// The retries for slivers with all corners on the surface (remove_boundary_slivers).
  BoundarySliverResult boundary_slivers;
  double seconds_sizing = 0, seconds_remesh = 0, seconds_tetgen = 0, seconds_slivers = 0;
  double seconds_boundary_slivers = 0;  ///< finding them, and the retries when there were some
};

/// Sizes, remeshes and tetrahedralizes `capped` (closed, labelled: wall 1, caps ≥ 2):
///  1. target edge length: p.edge_length when > 0, else anatomy_sizing (h = r / k);
///  2. with p.remesh, remesh_wall to that size (caps and rims untouched); when the remeshed
///     wall crosses itself and the given one does not, it is remeshed again with the given
///     wall kept as it is around each crossing (RemeshParams::kept_wall_retries), and when
///     it still crosses the whole given wall is kept (a warning);
///  3. logs the expected number of tets (estimate_tets) and warns, naming
///     volume.cells_per_radius / volume.min_edge / volume.edge_length, when it exceeds
///     p.max_tets;
///  4. tetrahedralize_surface with the sizes as TetGen's point metric;
///  5. improve_slivers towards p.min_dihedral_deg (interior vertices only);
///  6. when tets below it are left whose four corners are all on the surface,
///     remove_boundary_slivers: the surface refined around them and steps 4–5 again (then
///     `surface` is the refined surface and slivers_after counts the mesh kept); the ones
///     left are named in a warning.
/// Throws what those throw. Deterministic. O(T log T) before TetGen.
VolumeResult mesh_volume(const TriMesh& capped, const VolumeParams& p = {});

}  // namespace arbor
