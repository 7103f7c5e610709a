// Reading and writing 3-D images: NIfTI, NRRD, MetaImage and DICOM series (ITK inside,
// arbor::Image outside). Geometry (origin, spacing, direction) follows ITK's convention
// exactly (core/image.h): world = origin + direction · diag(spacing) · index, LPS.
#pragma once

#include <string>

#include "core/image.h"

namespace arbor {

/// Reads a scalar image as float.
/// `path` is a file ending in .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd or .dcm (one DICOM
/// file; also a DICOM file without extension), or a folder holding a DICOM series: read with the
/// GDCM series reader, slices sorted by position; the series with the most slices is taken unless
/// `series_uid` (a SeriesInstanceUID) is given. Any stored pixel type is converted to float (DICOM
/// rescale slope/intercept applied); multi-component pixels are converted to gray by ITK.
/// Origin, spacing and direction are kept as the format stores them (NIfTI keeps them in
/// float32, so to about 1e-6 relative).
/// Throws IoError (one line naming the path) for a missing file, an unsupported extension,
/// an unreadable or corrupt file, a folder without DICOM files, an unknown `series_uid`.
/// Complexity O(voxels).
GrayImage read_image(const std::string& path, const std::string& series_uid = "");

/// The geometry read_image() gives for `path`, from the file's header alone (the voxels are
/// not read; a DICOM folder is read whole). Same errors as read_image().
ImageGeometry read_image_geometry(const std::string& path);

/// read_image() and every nonzero voxel → 1, zero → 0. Same errors.
MaskImage read_mask(const std::string& path);

/// Writes a mask as uint8: NIfTI (.nii, .nii.gz), NRRD (.nrrd) or MetaImage (.mha),
/// chosen by extension, compressed where the format allows. Atomic (core/atomic_file.h).
/// Throws InvalidInput if voxels.size() does not match the geometry; IoError for another
/// extension (.nhdr/.mhd are refused because they write two files) or a failed write.
void write_mask(const MaskImage& mask, const std::string& path);

/// Writes a float image; same formats, rules and errors as write_mask().
void write_image(const GrayImage& image, const std::string& path);

/// Writes a CT-like DICOM series into `dir` (created if needed): one file per z slice,
/// `IM_0001.dcm` …, int16 stored values round(v / rescale_slope) with RescaleSlope =
/// rescale_slope and RescaleIntercept = 0, one Study/Series/FrameOfReference UID, Modality
/// CT, ImagePositionPatient / ImageOrientationPatient / PixelSpacing / SliceThickness from
/// the geometry. Each file is written atomically.
/// Preconditions: rescale_slope > 0; direction columns orthonormal (DICOM cannot store
/// anything else); every round(v / rescale_slope) within int16 [-32768, 32767].
/// Reading the folder back with read_image() gives the same geometry (to the DS precision,
/// about 1e-6 mm) when the direction is right-handed (det = +1); for a left-handed
/// direction the reader returns the same voxels in world space with z reversed.
/// Throws InvalidInput for a broken precondition, IoError for a failed write. O(voxels).
void write_dicom_series(const GrayImage& image, const std::string& dir, double rescale_slope = 1.0);

}  // namespace arbor
