// Truncation, capping and labelling of all the outlets of a surface, with the checks that
// decide whether each cut is kept: the step the CLI and the runner call (DESIGN.md §3
// steps 8–9, §7 "a part that fails is left out, not fatal").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/topology.h"
#include "core/tri_mesh.h"
#include "outlets/cap.h"
#include "outlets/label_outlets.h"
#include "outlets/truncate.h"

namespace arbor {

/// Parameters of truncate_and_cap.
struct CappingParams {
  TruncateParams truncate;  ///< the cuts and the wall band next to each rim
  CapParams cap;            ///< the cap triangulation
  /// A cut whose cap has a smaller angle than this (degrees) is retried, then left out.
  double min_cap_angle_deg = 20.0;
  /// A cut with a wall triangle touching its rim smaller than this (degrees) is retried,
  /// then left out.
  double min_wall_angle_deg = 10.0;
  /// When every try has failed, the cut as given is tried once more with its rim's wall held
  /// to the input's own wall just beyond the rim's band where that is already worse than
  /// min_wall_angle_deg (a decimated trunk of needles, whose inlet was left uncut; false:
  /// min_wall_angle_deg always).
  bool wall_angle_as_input = true;
  /// Plane moves tried in turn for a failed cut, in radii along its normal (> 0 towards
  /// the tip end, < 0 deeper into the vessel; only deeper for a cut that may not move
  /// out, CutPlane::may_move_out); each with the band improvement.
  std::vector<double> retry_shifts = {0.25, -0.25, 0.5, -0.5};
  /// After the shifts, the original plane once more without the band improvement.
  bool retry_without_band = true;
  /// Then one move this many radii along the normal (as retry_shifts; 0 = none): two
  /// siblings' loops that share triangles next to their junction on a coarse tree part.
  double retry_far_shift = 1.0;
};

/// A cut that was not made, after every try.
struct RejectedCut {
  int32_t cut = -1;            ///< index into the input cuts
  Vec3 center = Vec3::Zero();  ///< the cut's plane point
  double radius = 0.0;         ///< the cut's radius
  std::string reason;          ///< why the first try failed
  int tries = 0;               ///< how many planes were tried
  /// "cut k at (x, y, z): reason (n tries)", for log lines.
  std::string message() const;
};

/// The truncated and capped surface with its outlet report.
struct CappedSurface {
  TriMesh mesh;                     ///< closed, manifold, outward; labels 1 (wall), 2…N+1
  std::vector<OutletInfo> outlets;  ///< ordered by id
  std::vector<int32_t>
      outlet_cut;  ///< per outlet: its index in the input cuts (-1: a cap of the input)
  std::vector<double>
      outlet_shift;  ///< per outlet: how far its plane was moved (mesh units, > 0 towards the tip)
  std::vector<RejectedCut> rejected;  ///< cuts left uncut, in cut order
  /// Per cut made with its rim held to the input's wall (CappingParams::wall_angle_as_input):
  /// "cut k at (x, y, z) made although ...", in rim order.
  std::vector<std::string> held_to_input;
  int32_t retried = 0;             ///< cuts made on a later try
  int32_t passes = 0;              ///< truncate → cap → check passes run
  double min_rim_angle_deg = 0.0;  ///< smallest angle of the new cap triangles (0 without new caps)
  double min_triangle_angle_near_rims_deg =
      0.0;  ///< smallest angle of wall triangles touching a new rim
  double seconds_truncation = 0.0, seconds_capping = 0.0, seconds_checks = 0.0;
};

/// The distinct labels ≥ 2 of a labelled surface (caps of an earlier run), sorted. O(T).
std::vector<int32_t> existing_cap_labels(const TriMesh& mesh);

/// truncate_surface → triangulate_rim per rim → checks → order_and_label (caps already in
/// the input, labels ≥ 2, are kept and numbered with the new ones).
///
/// Each cut is checked on its own: truncation accepted it; its cap could be triangulated;
/// its cap triangles are ≥ min_cap_angle_deg and the wall triangles touching its rim ≥
/// min_wall_angle_deg; the capped surface is closed and manifold near it; neither its cap
/// nor a wall triangle touching its rim crosses another triangle (exact predicates; only
/// the region that changed, the caps and the triangles touching a rim against everything
/// near them, is tested). A cut that fails is tried again with its plane moved by
/// retry_shifts × radius, then without the band improvement, then by retry_far_shift × radius
/// (then held to the input's wall, wall_angle_as_input); all cuts are re-made in each
/// pass, so the result does not depend on which pass a cut succeeded in. A cut that
/// fails every try is left uncut and listed in `rejected` (with the reason of its first
/// try); the others are kept. The whole result is closed, manifold and outward.
///
/// Throws InvalidInput for bad input (as truncate_surface, and for a check parameter out of
/// range), StageError only when the capped surface is not outward or a failure cannot be
/// placed at any outlet (neither happens for valid input). Deterministic, for any number
/// of threads. Complexity: per pass O(V + T) plus the per-cut costs of truncate_surface
/// and the caps; passes ≤ the tries of a cut (8 with the defaults), and a second pass happens only
/// when some cut failed.
CappedSurface truncate_and_cap(const TriMesh& closed, const Topology& topo,
                               const std::vector<CutPlane>& cuts,
                               std::optional<Vec3> inlet = std::nullopt,
                               const CappingParams& p = {});

}  // namespace arbor
