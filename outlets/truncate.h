// Truncation of the tips: cut a closed surface with planes and make each rim exactly
// planar without slivers (DESIGN.md §3 step 8).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/topology.h"
#include "core/tri_mesh.h"
#include "outlets/band_remesh.h"

namespace arbor {

/// One cut: a plane through a tube near a tip.
struct CutPlane {
  Vec3 point;                ///< a point of the plane on the tube axis
  Vec3 normal;               ///< unit normal pointing out of the kept domain (towards the tip end)
  double radius;             ///< tube radius estimate at the cut; picks the loop around `point`
  bool improve_band = true;  ///< improve the wall band next to this rim (TruncateParams::band_*)
  bool may_move_out =
      true;  ///< a retry may move the plane towards the tip end (false: only deeper)
};

/// Result of truncate_surface.
struct CutResult {
  TriMesh mesh;  ///< truncated surface: open, one planar border loop per accepted cut
  /// Per accepted cut, the rim's vertex ids in `mesh`, ordered counter-clockwise about
  /// the plane normal (the order of the cap's boundary; the border half-edges of `mesh`
  /// run the other way).
  std::vector<std::vector<int32_t>> rims;
  std::vector<int32_t> accepted;             ///< index into the input cuts for each rim
  std::vector<std::string> rejected;         ///< "cut k at (x, y, z): <reason>" per cut not made
  std::vector<int32_t> rejected_index;       ///< per entry of `rejected`: k, its input cut
  std::vector<std::string> rejected_reason;  ///< per entry of `rejected`: the reason alone
  /// Per triangle of `mesh`: 1 when the truncation made it or moved one of its corners (rim
  /// fragments, remeshed bands), 0 for an input triangle as it was: what a check of the
  /// result has to look at again.
  std::vector<char> changed;
};

/// Parameters of truncate_surface (defaults suit marching-cubes surfaces).
struct TruncateParams {
  /// Largest move of a kept-side vertex onto the plane, as a fraction of the edge it
  /// moves along (avoids slivers when the plane passes just above a vertex).
  double max_kept_move = 0.4;
  /// Largest move of a removed-side vertex onto the plane, as a fraction of its edge.
  double max_removed_move = 0.6;
  /// Moves shorter than this fraction of the edge are always taken (the triangles they
  /// touch change by less than the sliver they avoid).
  double always_move = 0.2;
  /// A longer move is taken when the triangles it produces keep at least this min angle (or
  /// improve on splitting); otherwise the triangles are split.
  double good_angle_deg = 20.0;
  /// Rim edges shorter than this fraction of the mean rim edge are merged away when one
  /// end is a new point and no triangle flips (0 = keep every rim point).
  double min_rim_edge = 0.35;
  /// The loop must encircle `point` and pass within this many radii of it.
  double loop_radius_factor = 2.0;
  /// The removed part may be at most as large (in area) as a hemisphere-capped tube of
  /// this many radii; a larger one holds a junction or a whole branch (0 = no bound).
  double max_tip_length = 8.0;
  /// Tracing of a candidate loop stops beyond this many radii from `point`.
  double trace_radius_factor = 3.0;
  /// Rings of wall triangles, beyond the cut triangles, improved next to each rim after
  /// the cut (0 = no band improvement).
  int band_rings = 2;
  /// How remesh_band improves each band (band.passes = 0: not at all).
  BandRemeshParams band;
};

/// Cuts the tips off a closed surface, one plane per cut.
///
/// For each cut, the plane ∩ surface loops are traced near `point` (a loop is kept when it
/// encircles `point` in the plane and passes within loop_radius_factor·radius; of those,
/// the loop whose mean distance from `point` is nearest `radius` wins). The part of the
/// surface beyond the plane bounded by that loop (the tip) is removed. Along the loop, a
/// vertex is moved onto the plane along one of its cut edges when that keeps good
/// triangles (kept side within max_kept_move, removed side within max_removed_move; always
/// below always_move), else the cut triangles are split (one or two new triangles per cut
/// triangle, quads along the better diagonal). Rim edges shorter than min_rim_edge × the
/// mean rim edge are then collapsed where the link condition holds and no triangle flips.
/// Then the wall band next to each rim of a cut with improve_band (the cut triangles and
/// band_rings rings beyond) is remeshed by remesh_band (outlets/band_remesh.h) with
/// p.band: local collapses, splits, flips and moves that keep the surface
/// manifold, the rim a simple polygon in its plane, inner vertices off the plane, the
/// labels, and everything outside the band as it was. Candidates everywhere are ordered by
/// geometry (lengths, angles, positions), never by index, so the result does not depend on
/// the input's numbering.
/// The result is built as a new mesh (kept triangles and the new ones, vertices compacted);
/// each rim is one closed simple polygon whose vertices lie on the plane to rounding
/// (≤ 1e-12 × bounding box).
///
/// A cut is rejected (with a reason in `rejected`, the others still made) when: no loop
/// encircling the point is found; its loop shares triangles or vertices with the loop of
/// an earlier cut; the part beyond the plane contains another cut's loop, is larger than
/// the part kept (the normal points the wrong way, or the plane cuts the trunk), or has
/// more area than a tube of max_tip_length radii with a hemispherical end (a junction or a
/// whole branch beyond the plane); the plane cuts, or the part beyond it holds, a triangle
/// labelled ≥ 2 (a cap of an earlier run); the rim would touch itself or not be a simple
/// polygon.
///
/// Labels: input face_labels are carried (split triangles keep their label); without
/// labels every triangle of the result gets 1 (wall).
///
/// Preconditions (InvalidInput when violated): `topo` is build_topology(closed) and the
/// surface is closed; each cut has a finite point, a non-zero normal (normalised here)
/// and a positive radius; band_rings, band.passes, band.rim_edge, band.short_edge ≥ 0,
/// band.long_rim_edge > 2 band.rim_edge (a split half is never collapsed again), band
/// angles in (0°, 90°].
///
/// Complexity: O(V + T) once (a vertex grid and the final compaction), then per cut
/// O(vertices near the plane within the search ball + loop + removed region): the removed
/// side and the kept side are flooded in lockstep, so a wrong-way cut costs no more than
/// its tip. The band improvement costs O(band size) per rim (local arrays, stamps).
CutResult truncate_surface(const TriMesh& closed, const Topology& topo,
                           const std::vector<CutPlane>& cuts, const TruncateParams& p = {});

}  // namespace arbor
