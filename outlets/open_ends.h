// Open-ended input: each hole of an open surface (a model whose ends were clipped in VMTK,
// SimVascular or 3D Slicer) is an outlet (DESIGN.md §7 "Open-ended input").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/topology.h"
#include "outlets/truncate.h"

namespace arbor {

/// Label of the temporary fan that closes a hole until its cut removes it (never in an
/// output: wall is 1 and caps are ≥ 2).
constexpr int32_t kHoleFanLabel = 0;

struct OpenEndParams {
  /// Smallest angle in degrees between the fitted plane of a hole and the wall along its
  /// border (median over the border); a hole in the side of a wall lies in the wall
  /// (≈ 0°), a clipped vessel end across it (≈ 90°).
  double min_wall_angle_deg = 30.0;
  /// Largest distance of a border vertex from the fitted plane, in hole radii.
  double max_deviation = 0.35;
};

/// One hole of the input and the cut that makes it an outlet.
struct OpenEnd {
  std::vector<int32_t> loop;   ///< border vertices, in border half-edge order
  Vec3 center = Vec3::Zero();  ///< length-weighted centroid of the border
  Vec3 normal = Vec3::Zero();  ///< unit normal of the fitted plane, out of the surface
  double radius = 0.0;         ///< mean distance of the border from the centre
  double deviation = 0.0;      ///< largest distance of a border vertex from the plane
  CutPlane cut;                ///< the plane just inside the wall below the hole
};

/// The surface closed by one fan per hole, with the cuts that replace the fans by caps.
struct ClosedSurface {
  TriMesh mesh;               ///< the input, labelled (1 where it had none), plus the fans
  std::vector<OpenEnd> ends;  ///< one per hole
};

/// Closes every hole of a manifold surface: the border is fitted with a plane (normal =
/// least-covariance direction of the border, pointing away from the wall next to it), a
/// fan from the border's centroid closes it (kHoleFanLabel), and the hole's cut is that
/// plane moved into the vessel below the lowest border vertex by max(half the mean border
/// edge, 0.05 radius), so that truncating it removes the fan and leaves a planar rim.
/// Cuts made there only move deeper on a retry (CutPlane::may_move_out is false).
/// Throws InvalidInput listing every hole that cannot be a rim, one per line, "<what>:
/// hole at (x, y, z) (radius r): <why>": the wall along it is not across the plane (a hole
/// in the side of a wall), or its border is far from planar. O(V + T).
ClosedSurface close_open_ends(const TriMesh& mesh, const Topology& topo, const std::string& what,
                              const OpenEndParams& p = {});

/// Why the hole of `mesh` bounded by `loop` (a border loop, as boundary_loops gives it)
/// cannot be an outlet, by close_open_ends' rules: "" when it can. O(V + loop).
std::string open_end_problem(const TriMesh& mesh, const Topology& topo,
                             const std::vector<int32_t>& loop, const OpenEndParams& p = {});

}  // namespace arbor
