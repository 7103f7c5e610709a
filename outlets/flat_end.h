// Flat ends: tips that are already cut, a planar cap with a sharp rim (a vessel cut by
// the image border, make_capsule_flat_end). Handled before the sphere growth so that the
// seeds along their sharp rim do not grow spurious tips.
#pragma once

#include <vector>

#include "outlets/cut_plane.h"

namespace arbor {

struct FlatEnd {
  CutPlaneResult plane;                   ///< cut plane just inside the flat face
  int32_t seed = -1;                      ///< face vertex nearest the face centroid
  std::vector<int32_t> covered_vertices;  ///< face, rim and the wall checked below it
  /// The image border's face itself, no orthogonal cut fitting behind it: kept only where no
  /// tip found by growth reaches it (find_outlets adds it last).
  bool last_resort = false;
};

/// How far below `fc` along unit `dir` the face's lowest vertex lies: the largest
/// (fc − p)·dir over the vertices p of the triangles `face` (−∞ for none). O(|face|).
double face_reach_below(const TriMesh& m, const std::vector<int32_t>& face, const Vec3& fc,
                        const Vec3& dir);

/// The flat end of a face (its triangles `face`, centre `fc`), in `fe`: the plane
/// orthogonal to the tube axis `axis`, `margin` below the face's lowest vertex along it, cut
/// from `seed` within the ball (limit_c, limit_r); `rho` is the tube's, and the vertices of
/// `check_region` (what lay beyond the tube test's section) are the ones it covers. Returns
/// nullptr when the cut is clean and orthogonal (orthogonality_deg), else why not.
const char* cut_below_face(const TipContext& ctx, Workspace& ws, const OutletParams& params,
                           const std::vector<int32_t>& face, const Vec3& fc, const Vec3& axis,
                           double margin, int32_t seed, const Vec3& limit_c, double limit_r,
                           double rho, const std::vector<int32_t>& check_region, FlatEnd& fe);

/// Finds flat ends: edge-connected sets of flat triangles (all vertices with
/// max(|κ1|,|κ2|)·edge ≤ 0.01, neighbouring normals within flat_face_angle_deg), grown to
/// the whole face (normals within flat_face_angle_deg of the face normal, vertices within
/// half an edge of its plane), that are discs of radius ≥ 3 edges with aspect ≤ 3, bounded
/// (≥ 90 % of the rim length) by a convex edge sharper than flat_rim_angle_deg, behind
/// which the wall is a tube (a cut at depth max(3 edges, r/2) is clean, tube-like
/// (ρ ≤ rho_max), orthogonal (≥ orthogonality_deg) and of comparable radius). The plane
/// is orthogonal to that tube axis, max(1.5 edges, r/10) below the lowest face vertex.
/// Candidates are examined in triangle order. Then, unless small_flat_rim_deg is 0, small
/// faces (a decimated vessel's end: a few triangles, under 3 edges in radius) from the
/// triangles next to an edge sharper than small_flat_rim_deg: any triangles, neighbouring
/// normals within small_flat_face_deg, the rim sharper than small_flat_rim_deg, the tube
/// checked orthogonal to the wall across the rim (within 60° of the face's normal: a
/// decimated end cut aslant) r/2 below the face's lowest vertex, and the plane r/10 below
/// it. Then, unless oblique_flat_end_deg is 0, the faces of tubes cut aslant that both
/// passes leave (find_oblique_flat_ends, outlets/oblique_flat_end.h), and the image border's
/// faces behind which no orthogonal cut fits, as last resorts. O(T + Σ local regions).
std::vector<FlatEnd> find_flat_ends(const TipContext& ctx, Workspace& ws,
                                    const OutletParams& params);

}  // namespace arbor
