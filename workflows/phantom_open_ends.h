// Open-ended phantom surfaces: the flat end faces removed, as in models clipped by hand
// (VMTK, SimVascular), so every flat end is a hole whose truth is its tip.
#pragma once

#include "core/tri_mesh.h"
#include "workflows/phantom.h"

namespace arbor {

struct OpenEndsParams {
  double max_normal_angle_deg = 30.0;  ///< a face triangle's normal lies within this angle of the tip axis
  double plane_tolerance = 0.0;        ///< mm a face triangle's vertices may lie off the face plane; 0 = half the median edge length
  double reach = 1.5;                  ///< face triangles lie within reach × the face radius of its centre
};

/// `surface` with the triangles of every flat end face of `tree` removed (the tips with
/// flat = true): starting from the triangle nearest the face centre, the edge-connected
/// triangles whose vertices lie within plane_tolerance of the face plane, whose normals
/// are within max_normal_angle_deg of the tip axis and whose centroids lie within
/// reach × radius of the centre. Islands of kept triangles inside a face are removed too,
/// and a removed triangle is put back where it alone would leave two holes meeting at a
/// vertex, so the result is a manifold surface with exactly one border loop per flat end
/// (the rim of the face). Meant for the marching-cubes surface of the signed distance
/// field (faces exactly planar) or of a mask whose faces lie along grid planes (a border
/// cut). Labels are kept. Throws InvalidInput when `surface` is not closed and manifold,
/// and StageError naming the tip (index and centre) when no face triangle lies within one
/// face radius of a flat tip's centre or the faces do not leave one loop each.
/// O(T + V log V).
TriMesh open_flat_ends(const TriMesh& surface, const PhantomTree& tree, const OpenEndsParams& p = {});

}  // namespace arbor
