// Orientation, refinement and fine-tuning of a tip's cut plane (DESIGN.md §3 steps 6–7).
#pragma once

#include <string>
#include <vector>

#include "outlets/grow_tip.h"

namespace arbor {

/// The surface cut by a plane around a tip.
struct PlaneCut {
  bool clean = false;           ///< region stayed inside the limit ball and is a disc (χ = 1)
  std::vector<int32_t> region;  ///< triangles on or beyond the plane reached from the seed
  std::vector<int32_t> beyond_vertices;  ///< region vertices strictly beyond the plane
  Rim rim;                               ///< plane ∩ surface (one segment per cut triangle)
  double radius = 0;                     ///< mean distance of the cut curve from its centroid
};

/// Cuts the surface with the plane (point, unit normal) and collects, by breadth-first
/// search from the seed's triangles, the triangles with a vertex strictly beyond the
/// plane (signed distance > 0). The cut is clean when no region vertex lies outside the
/// ball (limit_center, limit_radius) and the region is a disc. Returns false when the
/// seed is not beyond the plane. O(region size).
bool cut_with_plane(const TipContext& ctx, Workspace& ws, int32_t seed, const Vec3& point,
                    const Vec3& normal, const Vec3& limit_center, double limit_radius,
                    PlaneCut& out);

/// Normal covariance N = Σ w_τ n_τ n_τᵀ over the cut triangles, w_τ the cut length in τ.
/// Returns the σ3 eigenvector (sign chosen along `reference`) and ρ = σ3/σ2.
Vec3 cut_normal(const TipContext& ctx, const Rim& rim, const Vec3& reference, double* rho);

/// A finished cut plane.
struct CutPlaneResult {
  bool ok = false;
  std::string reason;
  Vec3 point = Vec3::Zero();   ///< plane point: centroid of the cut curve (on the tube axis)
  Vec3 normal = Vec3::Zero();  ///< unit normal towards the tip end
  double radius = 0;           ///< tube radius at the cut
  double min_angle_deg = 0;    ///< minimum angle between plane and surface along the cut
  double rho = 1;
  PlaneCut cut;               ///< the final cut (region = tip triangles)
  std::vector<int32_t> dome;  ///< refused on an aneurysm's dome: its vertices (no tip there)
};

/// Step 6–7 for a grown tip: initial plane from the normal covariance of the sphere's
/// rim (ρ ≤ rho_max required), up to params.refinements re-orientations accepted only
/// while the cut stays clean and the minimum angle improves and stays ≥
/// orthogonality_deg, then up to params.fine_tune_steps moves of the plane through the
/// AICC of the region beyond it while that AICC lies below the plane. The cut is limited
/// to the ball of twice the sphere radius. O(Σ region sizes).
CutPlaneResult orient_cut_plane(const TipContext& ctx, Workspace& ws, int32_t seed,
                                const GrowResult& grown, const OutletParams& params);

/// Where tube_axis_at_cut takes its sections (OutletParams::axis_depth_radii,
/// axis_above_radii, axis_section_tolerance).
struct AxisSections {
  double depth_radii = 3.0;  ///< down to this many radii below the cut
  double above_radii = 1.0;  ///< up to this many radii above it
  double tolerance = 0.4;    ///< a section's radius within this share of the cut's
};

/// The axis of the tube at a cut: the principal direction of the centroids of the cut curve
/// and of sections parallel to it every half radius, down to depth_radii below it and up
/// to above_radii above it, each side while its sections are clean and of about the cut's
/// radius; oriented along c.normal. False when fewer than two sections are clean.
/// O(Σ section regions).
bool tube_axis_at_cut(const TipContext& ctx, Workspace& ws, int32_t seed, const CutPlaneResult& c,
                      const Vec3& limit_center, double limit_radius, const AxisSections& sections,
                      Vec3* axis);

/// The axis of the wall around a cut: the direction most orthogonal to the fitted vertex
/// normals (the smallest eigenvector of Σ n nᵀ) over the vertices within `radius` of the cut
/// curve's centroid, reached from the cut triangles; oriented along `towards`. False when
/// fewer than 6 vertices are reached. O(vertices reached).
bool wall_axis_near_cut(const TipContext& ctx, Workspace& ws, const PlaneCut& cut,
                        const Vec3& towards, double radius, Vec3* axis);

/// The ends beyond a cut: peaks of the height above the plane (point: the rim's centroid)
/// over cut.beyond_vertices that stand at least `prominence` above the height at which
/// they join a higher peak through those vertices (pieces not joined that way meet at the
/// plane), the highest peak counted too (1 for a tip end, 2 for two branches past a
/// junction). O(n log n) in the region.
int ends_beyond_cut(const TipContext& ctx, Workspace& ws, const PlaneCut& cut, const Vec3& normal,
                    double prominence);

/// Refinement loop shared with flat ends: starting from a clean `cut` of plane
/// (point, normal), re-orients by the cut's normal covariance while it improves.
void refine_cut_plane(const TipContext& ctx, Workspace& ws, int32_t seed, const Vec3& limit_center,
                      double limit_radius, const OutletParams& params, CutPlaneResult& r);

}  // namespace arbor
