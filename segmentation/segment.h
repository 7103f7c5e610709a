// Threshold segmentation of a grayscale image into a binary mask (ITK inside): a threshold
// window (given or Otsu), an optional seed-connected region, the largest component, and
// hole filling.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/image.h"

namespace arbor {

struct SegmentParams {
  std::optional<double> lower;  ///< lower threshold (inclusive); Otsu when neither bound is given;
                                ///< image minimum when only `upper` is given
  std::optional<double>
      upper;  ///< upper threshold (inclusive); image maximum when only `lower` is given
  std::vector<Eigen::Vector3d>
      seeds;  ///< physical points (mm): keep only the voxels face-connected to them within the
              ///< window (connected threshold); the largest-component step is then skipped
  bool largest_component =
      true;  ///< keep the largest 6-connected (face-connected) component; 6 rather than 26 so that
             ///< the marching-cubes surface of the kept voxels is one piece
  bool fill_holes =
      true;  ///< fill background cavities not face-connected (6-connected) to the image border
};

struct SegmentResult {
  MaskImage mask;    ///< same geometry as the input; 1 inside
  double lower = 0;  ///< window used (inclusive)
  double upper = 0;
  bool otsu = false;   ///< the lower bound came from Otsu's method (window [otsu, max])
  int64_t voxels = 0;  ///< number of mask voxels
};

/// Segments `image`: threshold window [lower, upper] (Otsu's threshold on a 256-bin
/// histogram as the lower bound, image maximum as the upper, when neither bound is given,
/// i.e. the bright class is the object); with seeds, the face-connected region of the
/// window voxels that contains a seed (each seed maps to its nearest voxel); else, if
/// `largest_component`, the largest face-connected component (ties: the one ITK labels
/// first, i.e. the lowest first voxel index); then, if `fill_holes`, background cavities
/// not face-connected to the border are set to 1.
/// Throws InvalidInput for an empty image or voxels/geometry mismatch, lower > upper, a
/// non-finite bound, a seed outside the image (naming the seed, its position and index), a
/// seed whose voxel value lies outside [lower, upper]; StageError when the window selects
/// no voxel ("threshold [L, U] selects no voxel of the image range [min, max]").
/// Complexity O(voxels) (ITK filters, multi-threaded by ITK).
SegmentResult segment(const GrayImage& image, const SegmentParams& params = {});

}  // namespace arbor
