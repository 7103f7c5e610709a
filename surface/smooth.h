// Surface smoothing: volume-conserving Laplacian (ours, after Kuprat et al. 2001),
// VTK's windowed-sinc filter, or none.
#pragma once

#include <string>

#include "core/topology.h"
#include "core/volume_smooth.h"
#include "surface/undo_crossings.h"

namespace arbor {

enum class SmoothingMethod { volume_conserving, windowed_sinc, none };

/// "volume_conserving" | "windowed_sinc" | "none"; throws InvalidInput listing the choices.
SmoothingMethod parse_smoothing_method(const std::string& name);

/// The name parse_smoothing_method accepts for `m`.
std::string smoothing_method_name(SmoothingMethod m);

struct SmoothParams {
  SmoothingMethod method = SmoothingMethod::volume_conserving;  ///< which smoother
  int iterations = 20;  ///< sweeps (volume_conserving) or filter iterations (windowed_sinc); ≥ 0
  double relaxation = 0.5;  ///< predictor step factor in (0, 1] (volume_conserving)
  double passband = 0.1;    ///< windowed_sinc pass band in (0, 2]
  /// Afterwards, move vertices back where smoothing made two parts of the surface cross
  /// (undo_crossings): vessels that nearly touch stay apart.
  bool undo_crossings = true;
};

struct SmoothSummary {
  SmoothReport moves;             ///< volume_conserving's sweeps (zeros otherwise)
  UndoCrossingsReport crossings;  ///< what undo_crossings restored
};

/// Moves the points of `mesh` (connectivity and labels unchanged) with the chosen method.
/// volume_conserving: see volume_conserving_smooth; the enclosed volume of a closed
/// surface is unchanged to round-off (unless crossings were undone, which moves their
/// vertices back towards the input). windowed_sinc: vtkWindowedSincPolyDataFilter with
/// normalized coordinates, border and feature edges not smoothed (it shrinks volume a
/// little). none: leaves the mesh untouched. Then, with p.undo_crossings, undo_crossings
/// against the input positions, so the result never crosses itself where the input did
/// not. The vertices flagged in `pinned` (if given, one flag per vertex) keep their
/// positions with every method (with windowed_sinc they are put back after the filter).
/// Throws InvalidInput for a parameter out of range or a mesh failing validate_mesh,
/// TopologyError for a non-manifold mesh. O(iterations · T + T log T).
SmoothSummary smooth_surface(TriMesh& mesh, const SmoothParams& p,
                             const std::vector<char>* pinned = nullptr);

/// VTK's windowed-sinc filter as smooth_surface uses it (no crossing check). O(iterations · T).
void windowed_sinc_smooth(TriMesh& mesh, const SmoothParams& p);

}  // namespace arbor
