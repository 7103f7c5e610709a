// The pipeline stages as functions on plain config structs. The CLI (main.cpp) and the
// YAML workflow runner fill the same structs and call the same functions (DESIGN.md §1).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/tri_mesh.h"
#include "outlets/outlet_params.h"
#include "phantoms/phantom.h"
#include "segmentation/segment.h"
#include "surface/extract.h"
#include "surface/frame.h"
#include "surface/smooth.h"
#include "volume/tetrahedralize.h"
#include "volume/volume_formats.h"

namespace arbor {

/// What one stage hands to the next within a workflow run, so that no stage reads the file
/// the previous one has just written (the files are still written: they are the run's
/// checkpoints and outputs). A stage given a handoff takes its input from it when the field
/// is set (moving it out) and reads its input file otherwise (the previous stage was
/// skipped), and puts its own result there. Each field holds exactly what reading the
/// written file would give, so a stage's outputs are the same either way.
struct StageHandoff {
  std::optional<MaskImage> mask;    ///< segmentation → surface (geometry as the file stores it)
  std::optional<TriMesh> surface;   ///< surface → outlets, and outlets (capped) → volume
  std::optional<Frame> frame;       ///< the frame `surface` is written in
  std::optional<int32_t> inlet_id;  ///< outlets → volume: the label of the inlet's cap
};

struct SegmentConfig {
  std::string input;       ///< image file or DICOM folder
  std::string series_uid;  ///< DICOM series to read ("" = the one with most slices)
  std::string output;      ///< mask file (.nii.gz)
  SegmentParams params;
};
/// Reads the image, segments it and writes the mask. Returns counts for the report.
nlohmann::json run_segment(const SegmentConfig& cfg, StageHandoff* handoff = nullptr);

struct SurfaceConfig {
  std::string input;   ///< mask image file (or DICOM folder)
  std::string output;  ///< surface file (.vtp, .stl, …)
  ExtractParams extract;
  SmoothParams smooth;
  /// The faces where the mask meets the image's border (a vessel leaving the field of
  /// view) keep their vertices through smoothing and are left open (open_image_border),
  /// so that the outlet step makes each an outlet in the border's plane.
  bool open_image_border = true;
  Frame frame = Frame::lps;  ///< frame of the written coordinates (RAS: x and y negated)
};
/// Mask → closed surface → smoothing → checks → faces on the image border opened → file.
nlohmann::json run_surface(const SurfaceConfig& cfg, StageHandoff* handoff = nullptr);

struct PhantomConfig {
  PhantomParams params;
  std::string output;     ///< image file (.nii.gz, .mha, .nrrd); "" = none
  bool binary = false;    ///< write the binary mask instead of the CT-like grayscale image
  std::string truth;      ///< tips truth JSON; "" = none
  std::string surface;    ///< analytic-quality surface (marching cubes of the SDF); "" = none
  std::string dicom_dir;  ///< also write the grayscale image as a DICOM series here; "" = none
};
/// Generates a phantom tree and writes the requested files.
nlohmann::json run_phantom(const PhantomConfig& cfg);

struct OutletsConfig {
  std::string input;   ///< closed surface
  std::string output;  ///< capped labelled surface (.vtp with CellEntityIds, .stl without); "" with
                       ///< tips_only
  std::string report;  ///< OUTLETS.json; "" = none
  std::string split_caps_dir;            ///< also write one file per cap here; "" = none
  bool tips_only = false;                ///< identify and report the tips without cutting
  std::optional<Eigen::Vector3d> inlet;  ///< the outlet nearest this point is the inlet
  OutletParams params;
};
/// Finds the tips; unless tips_only, truncates and caps them and writes the labelled
/// surface. Writes the outlet report (DESIGN.md §4) and returns it.
nlohmann::json run_outlets(const OutletsConfig& cfg, StageHandoff* handoff = nullptr);

struct VolumeConfig {
  std::string input;       ///< capped labelled closed surface (CellEntityIds)
  std::string output_dir;  ///< folder for mesh.vtu, mesh.msh, mesh-complete/, mesh-quality.json
  VolumeParams params;
  std::vector<VolumeFormat> formats = {VolumeFormat::vtu, VolumeFormat::msh,
                                       VolumeFormat::simvascular};
  int32_t inlet_id = 2;  ///< surface id named "inlet" in the Gmsh and SimVascular outputs
};
/// The file (or folder) a format is written to inside VolumeConfig::output_dir:
/// mesh.vtu, mesh.msh, mesh-complete.
std::string volume_output_name(VolumeFormat f);

/// Tetrahedralizes the capped surface, writes the chosen formats and mesh-quality.json,
/// and returns the quality summary.
nlohmann::json run_volume(const VolumeConfig& cfg, StageHandoff* handoff = nullptr);

/// Throws InvalidInput when `output` names the same file as `input` (inputs are never
/// modified), or when `input` does not exist.
void check_in_out(const std::string& input, const std::string& output, const std::string& option);

}  // namespace arbor
