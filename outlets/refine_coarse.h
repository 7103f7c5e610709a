// Local refinement where a surface is too coarse for the 2-ring curvature fit: thin vessels
// of real STL models and of thin labels have only 6–10 triangles around, so a vertex's
// 2-ring wraps half the tube and the quadratic fit no longer sees a tube.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "core/topology.h"

namespace arbor {

struct RefineCoarseParams {
  /// An edge is split where the smoothed normals of its ends differ by more than this
  /// (degrees): 360°/n for a tube with n edges around (30° ≈ 12 around). 0 = no refinement.
  double max_normal_turn_deg = 30.0;
  /// Edges whose two triangles meet at more than this (degrees) are creases (the rim of a
  /// flat end, a cap), not coarse tubes: never split for their own sake.
  double crease_deg = 70.0;
  /// A crease is a facet edge of a tube with 4–5 vertices around, not a feature, where at
  /// least this share of the edges at its ends and their neighbours (averaged over the two
  /// 1-rings) join vertex normals more than 60° apart (1 = every crease is a feature).
  double coarse_crease_share = 0.4;
  /// Next to an edge split where its end normals are more than 60° apart, edges longer than
  /// this times it are split too (the long straight edges along a decimated tube; 0 = never).
  double long_edge_ratio = 0.5;
  /// Needles first (a decimated model's triangles that run the length of a vessel, the
  /// root of coarse_extreme: its 2-ring spanned the tube, and the sphere growth cut it at its
  /// junction), in up to needle_levels rounds: a wall edge longer than needle_length × the
  /// input's median edge and than needle_aspect × its height in one of its triangles is split
  /// at its midpoint, so the shape stays exact (needle_length 0 = never; why these values:
  /// docs/measurements.md).
  int needle_levels = 4;
  double needle_length = 2.5;
  double needle_aspect = 6.0;
  /// Rounds of refinement (each halves the edges where the surface is still coarse).
  int max_levels = 2;
  /// New points on the curve through the edge (true) or at its midpoint (false: the
  /// surface keeps its shape exactly, so it cannot come to cross itself).
  bool curved = true;
  /// Balls (centre, radius) inside which new points are edge midpoints even when `curved`
  /// (where the rounding made the surface cross itself).
  std::vector<std::pair<Vec3, double>> straight_near;
};

struct RefineCoarseReport {
  int levels = 0;             ///< rounds that split something (needle rounds included)
  int32_t split_edges = 0;    ///< edges split in all rounds
  int32_t needle_splits = 0;  ///< of which needles' long sides
  int32_t added_triangles = 0;
};

/// Splits the edges where the surface turns too fast between neighbouring vertices
/// (normals averaged over each vertex's 1-ring, so that marching-cubes staircases do not
/// count as coarse) and the triangles around them: three split edges give four triangles,
/// one gives two, and a triangle with two split edges gets its third split too. A new
/// point lies on the cubic curve through the edge's end points tangent to their surfaces
/// (the PN-triangle midpoint: (a+b)/2 − ((b−a)·n_a n_a + (a−b)·n_b n_b)/8), so a coarse
/// tube becomes rounder. Only wall edges (label 1, or no labels) are split, and none at a
/// vertex on a crease (unless the crease lies where most edges turn sharply:
/// coarse_crease_share) or next to a cap or an open end's fan (their normals mix the faces
/// of a feature); labels are carried. Vertices keep their ids; new points follow in edge order, so
/// the result is deterministic. Next to the edges whose end normals are more than 60° apart,
/// the long edges along the tube are split too (long_edge_ratio). Returns `mesh` unchanged when
/// nothing is coarse. Precondition: closed manifold mesh and its topology. O(V + T) per level.
TriMesh refine_coarse_regions(const TriMesh& mesh, const Topology& topo,
                              const RefineCoarseParams& p = {},
                              RefineCoarseReport* report = nullptr);

}  // namespace arbor
