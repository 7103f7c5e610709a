// A phantom seen through a scan's field of view: the image ends at a plane across the tree
// (a TOF-MRA slab, a CT's last slice), so every vessel running out of it ends in a flat,
// open-by-segmentation face on the image border, and what lies beyond is not in the image.
#pragma once

#include <cstdint>
#include <vector>

#include "core/image.h"
#include "phantoms/phantom.h"

namespace arbor {

struct FieldOfView {
  ImageGeometry geometry;  ///< the grid cropped to the field of view
  double border = 0;       ///< world coordinate of the border plane on `axis`
  int axis = 0;            ///< the grid axis the border is orthogonal to
  bool keeps_low = true;   ///< the image is the low end of the grid on `axis` (else the high)
  /// The ends a segmentation of that image has, in tree order: every tip of the tree on the
  /// side of the root kept as it is, and per vessel leaving the field of view one "border"
  /// end (flat) where its axis last crosses the border plane before its whole section lies
  /// beyond it (a vessel grazing the border stays one piece): end = that crossing, axis =
  /// the tube's outward direction there (not the border's normal: a vessel may leave
  /// obliquely), radius = the tube's there, base = the tip base its segment would have as a
  /// leaf (the junction itself when the border comes less than the tube's radius past that
  /// base: an orthogonal cut of a face aslant needs that much tube), path = its axis from
  /// the junction to the crossing. Where the border passes through a junction before every
  /// child's base, the image has one face there: the parent's end (its axis's end moved
  /// along its direction onto the border). Tips and vessels beyond a
  /// crossing (re-entering the image, for a tortuous vessel) are not connected to the root
  /// through the image and are left out. Each border end has its opening: the face of the
  /// last layer's mask that holds it (PhantomTip::opening).
  std::vector<PhantomTip> tips;
  int32_t left_out_tips = 0;  ///< tips of the tree beyond the border or cut off by it
};

/// `g` cropped along grid axis `axis` (0, 1, 2) to the share `keep` of its voxels from the
/// end where the root starts (the low end when the root's start lies in that share of it,
/// else the high end), the border halfway between the last layer kept and the next: a mask
/// rasterised on the result and extracted with padding has a flat face there. The root's
/// start and its end must lie inside. Throws InvalidInput for an axis outside 0..2, keep outside (0, 1],
/// a direction that is not the identity, or a root start outside the kept part.
/// O(segment axis points).
FieldOfView crop_field_of_view(const PhantomTree& tree, const ImageGeometry& g, int axis,
                               double keep);

}  // namespace arbor
