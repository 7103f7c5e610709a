// Local remeshing of the wall band next to one planar rim (after a truncation cut):
// short edges collapsed, long rim edges split, edges flipped and vertices relaxed, with
// the rim kept a simple polygon in its plane and nothing outside the band changed.
#pragma once

#include <cstdint>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

/// Parameters of remesh_band. Lengths are fractions of the band's mean rim edge length.
struct BandRemeshParams {
  /// Rounds of the collapse, split, flip and relaxation passes (0 = leave the band as it
  /// is); the rounds stop early when one changes nothing.
  int passes = 4;
  /// Rim edges shorter than this × the mean rim edge are collapsed where that is safe.
  double rim_edge = 0.5;
  /// Rim edges longer than this × the mean rim edge are split at their midpoint (must be
  /// > 2 rim_edge, so a split half is never collapsed again).
  double long_rim_edge = 1.6;
  /// Inner band edges shorter than this × the mean rim edge are collapsed where that is
  /// safe.
  double short_edge = 0.4;
  /// Smallest angle an operation may leave when it does not improve on what it replaces
  /// (degrees).
  double good_angle_deg = 20.0;
  /// Edges are flipped, and vertices relaxed, only at triangles whose smallest angle is
  /// below this (degrees): good triangles are left as they are.
  double work_below_deg = 30.0;
  /// Edges are flipped only between triangles whose normals differ by at most this, and
  /// the new triangles stay within it of both (degrees).
  double flip_normal_deg = 15.0;
  /// Collapses and vertex moves turn no triangle's normal by more than this (degrees).
  double normal_change_deg = 25.0;
  /// On a rim of n vertices (a coarse tube, whose neighbouring wall triangles turn by about
  /// 360°/n), flip_normal_deg and normal_change_deg are raised to this × 360°/n, at most
  /// 60° (0 = never): the slivers a cut leaves on a tube of 6–12 vertices around can then be
  /// flipped away.
  double rim_turn_factor = 2.0;
};

/// One band in its own (local) numbering: the input of remesh_band, which rewrites it.
struct BandMesh {
  /// The rim's plane: the kept wall lies at n·(x − plane_point) < 0.
  Vec3 plane_point = Vec3::Zero(), plane_normal = Vec3::UnitZ();
  std::vector<Vec3> points;        ///< vertex positions (moved in place; new ones appended)
  std::vector<Tri> triangles;      ///< band triangles (rewritten in place; new ones appended)
  std::vector<int32_t> labels;     ///< per triangle (a new triangle takes its parent's)
  std::vector<int32_t> rim;        ///< the rim's vertices in order (a closed polygon)
  std::vector<char> on_other_rim;  ///< per input vertex: on the rim of another band (frozen)

  // Written by remesh_band, one entry per vertex or triangle (input and new ones).
  std::vector<char> frozen;            ///< vertex neither moved nor removed
  std::vector<char> vertex_removed;    ///< vertex collapsed away
  std::vector<char> vertex_moved;      ///< vertex moved, or new
  std::vector<char> triangle_removed;  ///< triangle collapsed away
  std::vector<char> triangle_changed;  ///< triangle rewritten, or new
};

/// Remeshes the band (see BandRemeshParams) and returns the number of operations made
/// (0: the band is unchanged).
///
/// A vertex is frozen, and neither moves nor disappears, when it is on the band's outer
/// border (a border edge that is not a rim edge), is on_other_rim, or lies between
/// triangles of different labels: so nothing outside the band changes. Per round: short
/// rim edges are collapsed (shortest first; the merged vertex at the midpoint, in the
/// plane, else at one end), long rim edges split at their midpoint (longest first), short
/// inner edges collapsed (into the rim vertex when one end is on the rim), edges flipped
/// between nearly coplanar triangles where that raises the smaller angle by > 0.1°, and
/// vertices at bad triangles relaxed (inner ones tangentially towards the centroid of
/// their neighbours, rim ones along the rim towards the middle of their rim edges).
/// Every operation keeps the band manifold (link condition), turns no triangle over,
/// makes no triangle or chord between rim vertices (of any rim), keeps inner vertices off
/// the plane, keeps the rim a simple polygon (collapsing rim edges only while it has more
/// than 8 vertices), changes no label, and is taken only when the smallest angle it leaves is at
/// least the smaller of what it replaces and good_angle_deg (moves and flips: better than
/// before). Candidates are ordered by geometry (lengths, angles, positions), never by
/// index.
///
/// Preconditions: the triangles form an oriented manifold; `rim` holds ≥ 3 distinct
/// vertices in the plane, consecutive ones joined by a border edge of the band;
/// on_other_rim has one entry per point. Complexity: O(passes × band size × valence).
int64_t remesh_band(BandMesh& band, const BandRemeshParams& p = {});

}  // namespace arbor
