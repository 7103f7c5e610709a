// Where a mask meets its image's border, as a vessel does that leaves the field of view:
// the faces of its surface there, kept flat through smoothing and left open, so that each
// is an outlet of the outlet step (outlets/open_ends.h), cut in the border's plane.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/tri_mesh.h"
#include "outlets/open_ends.h"

namespace arbor {

/// The faces of a surface extracted from an image on the image's border.
struct BorderFaces {
  std::vector<int32_t> face;     ///< per triangle: its face, −1 on the wall
  std::vector<Vec3> centre;      ///< per face: area centroid
  std::vector<int> side;         ///< per face: 2 · axis + (0 on the low side, 1 on the high)
  std::vector<double> lean_deg;  ///< per face: acos(minor / major axis), see below
  std::vector<std::string> why;  ///< per face: why it stays closed; "" to be opened
  std::vector<char> pinned;      ///< per vertex: on a face to be opened (held in smoothing)
};

/// The faces on the image's border of `mesh`, the surface extract_surface gives of `mask`:
/// connected sets of triangles
/// whose vertices all lie in the padding on one side of the image, between the last
/// layer's voxel centres and the padded ones (index coordinate under −0.25 or over
/// size − 0.75; every other vertex lies between two voxel centres inside). A face is to
/// be opened when the wall of the vessel it cuts meets it at p.min_wall_angle_deg or more,
/// as an open end's wall must (the vessel leaning at most 90° − that from the border's
/// normal), the lean being that of a round vessel whose section the face would be: acos
/// of the ratio of its axes (from its second moments of area). A face leaning more (a
/// vessel leaving aslant or grazing the border, or two vessels in one face) is left to the
/// outlet step's search, whose cut is orthogonal to the vessel. So is a face under which
/// the mask one equivalent radius (√(area/π)) inside, within the reach of a vessel leaning
/// up to that bound, covers less than half its area: not the section of a vessel going on
/// into the image (a vessel cut along its length by the border). O(V + T + the voxels of
/// those layers).
BorderFaces find_image_border_faces(const TriMesh& mesh, const MaskImage& mask,
                                    const OpenEndParams& p = {});

struct BorderOpening {
  TriMesh mesh;                       ///< the surface with the opened faces taken out
  int32_t faces = 0;                  ///< faces on the image's border
  int32_t opened = 0;                 ///< of them opened
  std::vector<int32_t> opened_faces;  ///< their indices in BorderFaces
  std::vector<std::string> kept;      ///< the faces kept closed: "face at (x, y, z): why"
};

/// Takes out of `mesh` (closed and manifold; the connectivity `faces` was found on, its
/// pinned vertices not moved since) each face to be opened. A face stays closed (and is
/// said in `kept`) also when it is not a disc, when it touches another face or itself at
/// a vertex (the opened surface would not be manifold there), when its rim comes within
/// two rim edges of a face's on another side (a vessel leaving through an edge of the
/// image box: the cuts just inside the two would meet), or when its hole could not be an outlet by
/// the open-end rules `p` (open_end_problem). Labels are carried. O(V + T + the rim vertices of
/// faces whose boxes come that near, pairwise).
BorderOpening open_image_border(const TriMesh& mesh, const BorderFaces& faces,
                                const OpenEndParams& p = {});

}  // namespace arbor
