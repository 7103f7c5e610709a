// Flat ends of vessels cut aslant (a vessel leaving the image's field of view obliquely):
// the third pass of find_flat_ends, over the faces its first two leave. An elliptic face
// on the border plane, its middle domed a little and its rim rounded by smoothing, so that
// neither the flat-vertex test nor a sharp rim finds it; the cut goes orthogonally to the
// tube behind it.
#pragma once

#include <vector>

#include "outlets/flat_end.h"

namespace arbor {

/// Appends to `out` the flat ends of tubes cut aslant, away from the ends already in it
/// (their covered vertices). Faces grow over the triangles whose vertices' fitted normals
/// lie within small_flat_face_deg of the face's normal and within half a median edge of
/// its plane: first from triangles on a side of their component's bounding box, in that
/// plane (an image's border is a grid plane, and the face it cuts is the extreme of what is
/// left), then from any triangle whose vertices' fitted normals agree, flattest first, in
/// the face's mean plane as it grows. A face is then taken when
/// - it is at least 1.5 edges in equivalent radius, at most 6 times as long as wide, and a
///   disc (or one with holes, its outer rim at least 4/5 of its border's length);
/// - its rim is convex along 3/4 of its length and the vertices just outside it turn from
///   its normal by 2.5 × flat_face_angle_deg in the median (not a patch of wall);
/// - the tube behind it is found (sections just below the face, each orthogonal to the axis
///   the last one gave, from the axis of the wall round the face) clean, tube-like (ρ ≤
///   rho_max), orthogonal to its wall (orthogonality_deg) and leaning at most
///   oblique_flat_end_deg from the face's normal;
/// - the face caps that tube: its centre within 0.35 of the tube's radius of its axis, its
///   width 0.4–1.15 times the tube's diameter and its length 0.4–1.25 times that over the
///   cosine of the lean, and beyond the tube's section lies no more than 1.5 times the face
///   and the wall between them.
/// The plane is orthogonal to the tube's axis, max(1.5 edges, r/10) below the face's lowest
/// vertex along it. Faces on a side of the bounding box are grown twice: over the fitted
/// vertex normals as above, then over the facets' normals where that left triangles free
/// (a decimated vessel's face: every vertex on its rim), at least 0.75 edges in radius.
/// Where no tube test passes behind such a face, or behind one whose plane (of its points)
/// supports its component (an image seen aslant), as when the border lies within about a
/// radius of a junction or the vessel leaves too aslant, the face itself is the end
/// (FlatEnd::last_resort, unless border_face_share is 0): in its plane just below its lowest
/// vertex, the face round enough not to be a strip of wall, the cut there clean and
/// tube-like, the face at least border_face_share of that section across (half that on a
/// box side that holds two or more separate faces) and beyond it no more than the face and
/// the band of wall round it. O(T) for the seeds
/// and the faces, plus the local cuts of the faces that reach the tube test.
void find_oblique_flat_ends(const TipContext& ctx, Workspace& ws, const OutletParams& params,
                            std::vector<FlatEnd>& out);

}  // namespace arbor
