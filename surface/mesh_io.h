// Reading and writing triangle surfaces: STL, VTP, legacy VTK, OBJ, PLY.
#pragma once

#include <string>

#include "core/tri_mesh.h"

namespace arbor {

/// Reads a surface, choosing the format by extension (case-insensitive): .stl (ascii or
/// binary), .vtp (VTK XML polydata), .vtk (legacy VTK polydata), .obj, .ply.
/// Polygons are triangulated, exactly coincident points are merged (so an STL triangle
/// soup becomes a connected surface), triangles that repeat a vertex after merging are
/// dropped, unused points are removed, and the cell array / face property
/// "CellEntityIds" (any integer type) becomes face_labels.
/// Does NOT require the surface to be closed (check with core/mesh_check.h).
/// Throws IoError "<path>: ..." for a missing, empty (0 bytes), unreadable or malformed
/// file or an unsupported extension; InvalidInput "<path>: ..." when the file holds no
/// triangles or fails validate_mesh (NaN/inf coordinates, bad indices).
/// O(V + T).
TriMesh read_surface(const std::string& path);

/// Writes a surface, choosing the format by extension: binary STL, VTP (appended raw
/// binary, uncompressed, Int32 connectivity), binary legacy VTK, OBJ, binary PLY. CellEntityIds
/// (Int32) is written for VTP, VTK and PLY when the mesh has labels (STL and OBJ cannot hold them);
/// VTP and VTK also get the string field array "Frame" = output_frame() (surface/frame.h).
/// The file appears atomically (core/atomic_file.h): no partial file is ever left.
/// Throws InvalidInput when the mesh fails validate_mesh, IoError naming `path` for an
/// unsupported extension, a missing output folder or a failed write. O(V + T).
void write_surface(const TriMesh& mesh, const std::string& path);

/// Merges points with exactly equal coordinates (keeping the first occurrence, points in
/// first-occurrence order), drops triangles (and their labels) that then repeat a vertex,
/// and removes points no triangle uses. A mesh with nothing to merge, drop or remove (a
/// file whose points are already shared) comes back as it is, without a copy when moved
/// in. Precondition: finite coordinates. O(V + T) expected (a hash of the coordinates).
TriMesh merge_coincident_points(TriMesh mesh);

}  // namespace arbor
