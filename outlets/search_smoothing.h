// The outlet search on a smoothed copy of a rough surface (OutletParams::search_smoothing_*):
// marching cubes of a thin vessel's label, left raw or smoothed by a filter that folds its
// triangles (VTK's Laplacian or windowed sinc), has voxel steps and folds at the scale of
// its triangles, which the curvature fit takes for tips and leaning rims. A few
// volume-conserving sweeps of a copy take them out; the cuts are then made on the surface
// as given. Only a uniformly sampled surface is smoothed: on a decimated one the vessels
// can be thinner than the triangles, and one sweep loses half of them.
#pragma once

#include <string>
#include <vector>

#include "core/topology.h"
#include "outlets/outlet_params.h"
#include "outlets/truncate_and_cap.h"

namespace arbor {

/// What decides whether the search smooths a copy (over the triangles not labelled
/// kHoleFanLabel when `has_hole_fans`: the fans that close an open surface's holes).
struct SurfaceRoughness {
  /// Share of the interior edges whose two triangles face more than 90° apart (their
  /// normals' dot product is negative): voxel steps and folded triangles.
  double fold_share = 0;
  /// Share of the edges longer than 3 median edges: none on a marching-cubes surface
  /// (its edges are bounded by the voxel's diagonal), smoothed or not; 1–2 % on a
  /// decimated one.
  double long_edge_share = 0;
  /// The median edge length (mesh units; 0 for a mesh without counted triangles).
  double median_edge = 0;
};

/// The roughness of `mesh`. O(T).
SurfaceRoughness measure_roughness(const TriMesh& mesh, const Topology& topo, bool has_hole_fans);

/// p.search_smoothing_sweeps > 0, fold_share above p.search_smoothing_fold_share and
/// long_edge_share at most p.search_smoothing_long_edge_share.
bool search_needs_smoothing(const SurfaceRoughness& s, const OutletParams& p);

/// The smallest tip radius the search accepts on `s`'s surface, in mesh units: the larger
/// of p.min_tip_radius and, on a uniformly sampled surface that is not rough (long_edge_share
/// at most p.search_smoothing_long_edge_share, fold_share at most
/// p.search_smoothing_fold_share), p.min_tip_radius_median_edges median edges.
double tip_radius_bound(const SurfaceRoughness& s, const OutletParams& p);

/// A copy of `mesh` smoothed by `sweeps` volume-conserving sweeps (relaxation 0.5); with
/// `has_hole_fans`, the vertices of the triangles labelled kHoleFanLabel (and so their
/// holes' rims) are kept where they are. O(sweeps · T).
TriMesh smoothed_for_search(const TriMesh& mesh, const Topology& topo, int sweeps,
                            bool has_hole_fans);

/// `*walled` = `given` with, for each cut in `rejected` that belongs to a tip
/// (tip_of_cut[cut] ≥ 0), its vertices within radii × the cut's radius of the cut's centre
/// set to their places in `copy` (the smoothed copy, same vertices), cut by cut, and put
/// back where the surface then crosses itself there more than before (`what` names it in
/// messages). Returns the number of cuts whose wall was taken.
/// O(rejected · (V + the crossing tests near them)).
int32_t take_wall_from_copy(const TriMesh& given, const Topology& topo, const TriMesh& copy,
                            const std::vector<RejectedCut>& rejected,
                            const std::vector<int32_t>& tip_of_cut, double radii,
                            const std::string& what, TriMesh* walled);

}  // namespace arbor
