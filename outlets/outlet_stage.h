// The whole outlet step on a surface in memory: open ends closed, tips found, cuts planned
// (caps and open ends of the input are outlets already), truncated, capped and labelled.
// The CLI's `outlets` command and the workflow runner call it between reading and writing.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/components.h"
#include "core/tri_mesh.h"
#include "outlets/find_outlets.h"
#include "outlets/open_ends.h"
#include "outlets/plan_cuts.h"
#include "outlets/refine_coarse.h"
#include "outlets/search_smoothing.h"
#include "outlets/truncate_and_cap.h"

namespace arbor {

struct OutletStageParams {
  OutletParams find;          ///< tip identification
  CappingParams capping;      ///< truncation, caps and their checks
  OpenEndParams open_ends;    ///< which holes of an open surface can be outlets
  bool tips_only = false;     ///< identify only: no truncation or caps
  std::optional<Vec3> inlet;  ///< the outlet nearest this point is the inlet
};

struct OutletStageResult {
  TriMesh searched;                ///< the input oriented outward, its holes closed by fans
  std::vector<OpenEnd> open_ends;  ///< the holes of the input, each an outlet
  int32_t flipped_components = 0;  ///< inward-oriented components reversed
  /// Components left out as islands (OutletParams::min_component_area_share), largest first.
  std::vector<ComponentSize> islands;
  RefineCoarseReport refined;  ///< what refine_coarse_regions split
  OutletResult found;          ///< the tips found on `searched`
  CutPlan plan;                ///< the cuts: open ends, then tips not at caps or open ends
  CappedSurface capped;        ///< the result (empty unless tips_only is false)
  int32_t caps_of_input = 0;   ///< outlets that were caps of the input (labels ≥ 2)
  std::vector<std::string> warnings;
  double seconds_check = 0;            ///< manifold check, open ends closed, orientation
  double seconds_refine = 0;           ///< refine_coarse_regions, its crossing test and topology
  double seconds_plan = 0;             ///< plan_cuts
  SurfaceRoughness roughness;          ///< of the input (holes closed), before refinement
  int32_t search_smoothed_sweeps = 0;  ///< > 0 when `found` comes from a smoothed copy
  double copy_splits_per_triangle =
      0;  ///< edges the smoothed copy's refinement split, per triangle
  /// Cuts that failed on the surface as given and were tried again with the wall around
  /// them from the smoothed copy (OutletParams::search_smoothing_rewall_radii); 0 if not.
  int32_t rewalled_cuts = 0;
};

/// Runs the outlet step on `mesh` (`what` names it in messages and warnings):
/// 1. a manifold check (TopologyError naming a vertex otherwise); components under
///    min_component_area_share of the largest one's area are left out (a warning names
///    them); when the surface is open, close_open_ends (InvalidInput listing the holes that cannot
///    be outlets);
/// 2. inward-oriented components are reversed (a warning says how many), and the surface
///    is refined where it is too coarse (OutletParams::refine_coarse_deg);
/// 3. find_outlets (no tips is an error only when the input has neither open ends nor
///    caps), on a copy smoothed and refined as the surface would be when
///    search_needs_smoothing (the surface is then cut as given, not refined; when the copy
///    is too coarse or has no tips, the surface is refined and searched); plan_cuts, and unless
///    tips_only, truncate_and_cap on the surface.
/// An open end whose cut fails every try leaves the surface open: InvalidInput naming its
/// position. Cuts of tips that fail are left out (CappedSurface::rejected) with a warning.
OutletStageResult find_and_cap_outlets(TriMesh mesh, const OutletStageParams& p,
                                       const std::string& what);

}  // namespace arbor
