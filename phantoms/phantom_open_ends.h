// Open-ended phantom surfaces: every flat end cut off by a plane just behind its face and
// left open, as in models clipped by hand (vmtksurfaceclipper, SimVascular), so every
// flat end is a hole with a planar rim whose truth is known.
#pragma once

#include <vector>

#include "core/tri_mesh.h"
#include "phantoms/phantom.h"

namespace arbor {

struct OpenEndsParams {
  double cut_depth =
      0.0;  ///< mm behind each face where the plane cuts; 0 = min(2 × the median edge length, R/2)
  double depth_scale = 1.0;  ///< multiplies the automatic cut depth (cut_depth 0)
  double max_normal_angle_deg =
      30.0;  ///< the face triangle nearest the centre has its normal within this angle of the axis
  double reach =
      1.5;  ///< only triangles whose centroids lie within reach × R of the face centre are cut
};

/// `surface` cut open at every flat end of `tree` (the tips with flat = true): the plane
/// through end − cut_depth·axis, orthogonal to the axis, cuts the triangles connected to
/// the face (from the face triangle nearest the centre, across triangles reaching beyond
/// the plane, within reach × R of the centre); what lies beyond is removed, triangles
/// crossing the plane are split on it (vertices within 5 % of the median edge length of
/// the plane are first moved onto it, so no sliver is made). The cut depth puts the rim on
/// the tube wall behind the chamfer marching cubes makes at the face's edge. Result: a
/// manifold surface with exactly one border loop per flat end, every loop vertex on its
/// plane; labels kept. `openings` (if given) receives, per flat end in tip order, the
/// truth of the hole: end = centre of the cut, axis = the tip's, radius = the tree's exact
/// radius in the cut plane, base and kind = the tip's. Meant for the marching-cubes surface
/// of the signed distance field or of a mask (border cut). Throws InvalidInput when
/// `surface` is not closed and manifold or a parameter is out of range, StageError naming
/// the tip (index and centre) when no triangle near its centre faces along its axis, or
/// StageError when the cuts do not leave one manifold loop each on its plane (another
/// depth_scale may then succeed). O(T + flat tips × T).
TriMesh open_flat_ends(const TriMesh& surface, const PhantomTree& tree,
                       const OpenEndsParams& p = {}, std::vector<PhantomTip>* openings = nullptr);

}  // namespace arbor
