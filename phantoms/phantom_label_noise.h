// Label noise for binary masks: missing and extra voxels at the boundary, as a hand- or
// threshold-made label has them, without changing the topology of the object; and islands,
// small clusters of voxels apart from it, as a thresholded label has them.
#pragma once

#include <cstdint>

#include "core/image.h"

namespace arbor {

struct LabelNoiseSummary {
  int64_t boundary = 0;  ///< voxels with a 6-neighbour of the other class (before any flip)
  int64_t drawn = 0;     ///< boundary voxels the random draw chose
  int64_t removed = 0;   ///< foreground voxels cleared
  int64_t added = 0;     ///< background voxels set
  int64_t refused = 0;   ///< drawn voxels left alone because the flip would change the topology
};

/// Flips voxels at the boundary of `mask` (non-zero = foreground; a boundary voxel has a
/// 6-neighbour of the other class in the input) with the given probability: foreground
/// voxels are cleared (missing), background ones set (extra). The draw of voxel index i
/// depends only on (seed, i) (counter-based), so the result is the same for any thread
/// count. A drawn voxel is flipped only when it is a simple point at that moment (visited
/// in index order), both for (6, 26) and for (26, 6) connectivity (Bertrand & Malandain's
/// topological numbers T6 = T26 = 1 over its 3×3×3 neighbourhood): then no flip splits or
/// joins a component, opens or closes a tunnel or a cavity. So a tree stays one
/// 6-connected component, every tip stays attached to it, and its marching-cubes surface
/// keeps its genus; the truth of the phantom stays valid within a voxel. Voxels on the
/// image border are never flipped. Writes 0/1. Throws InvalidInput for a probability
/// outside [0, 1] or a voxel array that does not match the geometry.
/// O(voxels + drawn · 27²).
LabelNoiseSummary add_label_noise(MaskImage& mask, double probability, uint32_t seed);

struct LabelIslandsSummary {
  int32_t placed = 0;  ///< islands set
  int64_t voxels = 0;  ///< their voxels
};

/// Sets `count` islands in the background of `mask` (non-zero = foreground): each a cluster
/// of 1–20 face-connected voxels grown from a random voxel by random face steps, none of
/// its voxels within 3 voxels (in each axis) of the object as given or of the image border,
/// so that none joins the object through marching cubes. Islands may touch each other. Up
/// to 100·count random places are tried; fewer islands are set where the background has no
/// room. The draws are one counter-based stream of `seed` (the same islands for any thread
/// count). Writes 0/1. O(voxels + count · 20).
LabelIslandsSummary add_label_islands(MaskImage& mask, int32_t count, uint32_t seed);

}  // namespace arbor
