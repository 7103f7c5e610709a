// Pictures of a surface: a PNG with one or more views side by side, coloured by
// CellEntityIds (wall grey, each outlet its own colour) with text labels at 3-D points.
// VTK 9.1 from Debian renders through GLX only, so render_png needs an X display; use
// surface/headless_render.h to render where there is none.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

class vtkPolyData;

namespace arbor {

/// RGB in [0, 1] for a CellEntityIds value: 1 (wall) light grey, every other id a
/// saturated colour that differs from its neighbours'. Deterministic; the HTML report
/// uses the same colours for its swatches.
std::array<double, 3> label_colour(int32_t id);

/// The same as "#rrggbb".
std::string label_colour_hex(int32_t id);

/// A text drawn at a 3-D point, on top of the surface (never hidden by it).
struct RenderLabel {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< physical coordinates (mm)
  std::string text;
  int32_t colour_id = 0;  ///< box colour from label_colour(colour_id); 0 = no box
};

/// One camera. With a `direction`, a parallel projection fitted tightly to the surface and
/// the labels; without (zero), VTK's default perspective camera (looking along −z), turned
/// by azimuth and elevation.
struct RenderView {
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< from the camera towards the surface
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();        ///< view-up, used with `direction`
  double azimuth_deg = 0;    ///< without direction: turn about the view-up after fitting
  double elevation_deg = 0;  ///< without direction: then tilt up
  std::string title;         ///< written in the viewport's corner; "" = none
};

struct RenderParams {
  int width = 1200;   ///< pixels of the whole image (the views share it side by side)
  int height = 1000;  ///< pixels
  std::vector<RenderView> views{1};  ///< one viewport per view, left to right; at least one
  std::vector<RenderLabel> labels;   ///< drawn in every view
  double zoom = 1.5;  ///< magnification after fitting (1: the surface fills the view)
  int64_t max_cells_with_edges = 30000;       ///< draw triangle edges only below this many cells
  std::array<double, 3> background{1, 1, 1};  ///< RGB in [0, 1]
};

/// Two views in which a tree shows the most: looking along the smallest, then along the
/// middle principal axis of the points, each tilted by 25° about the largest axis's
/// normal (first from one end, then from the other), view-up the largest axis. O(V).
std::vector<RenderView> principal_views(const vtkPolyData& surface);

/// Renders `surface` offscreen and writes the PNG atomically. Needs a working X display
/// ($DISPLAY): without one VTK aborts the process, so call it in a process that may die
/// (surface/headless_render.h). Throws InvalidInput for a surface without cells or no
/// views, IoError when the PNG cannot be written.
void render_png(vtkPolyData& surface, const std::string& png_path, const RenderParams& params = {});

/// The same, writing straight to `path` (no temporary name): for a caller that manages
/// the temporary file itself (surface/headless_render.cpp).
void render_png_direct(vtkPolyData& surface, const std::string& path, const RenderParams& params);

}  // namespace arbor
