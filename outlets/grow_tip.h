// Tip seeds and the growth of the minimum containing sphere (DESIGN.md §3 steps 4–5).
#pragma once

#include <string>
#include <vector>

#include "outlets/outlet_params.h"
#include "outlets/tip_context.h"

namespace arbor {

/// The angle deficit of a closed surface at vertex v: 2π minus the angles of its triangles
/// there (its discrete Gaussian curvature; a whole closed end holds 2π). O(valence).
double angle_deficit(const TriMesh& m, const Topology& topo, int32_t v);

/// Seed vertices: both principal curvatures negative with κ2 ≤ min_curvature_ratio·κ1
/// (κ1 ≤ κ2 < 0; 0 keeps every doubly convex vertex, as DESIGN.md §3 step 4 has it) or,
/// when min_deficit_deg > 0, an angle deficit of at least that many degrees (a decimated
/// end whose few vertices are too flat one way for the ratio), and IRC at most half the
/// smallest bounding-box side of the vertex's component; sorted by ascending IRC (IRC
/// compared after rounding to 1e-9 of the component diagonal, so that round-off cannot
/// reorder near-ties), ties by vertex index. O(V log V).
std::vector<int32_t> select_seeds(const TipContext& ctx, double min_curvature_ratio = 0.0,
                                  double min_deficit_deg = 0.0);

/// The crossing of a sphere (or plane) with the surface: one segment per cut triangle.
struct Rim {
  std::vector<int32_t> triangles;  ///< cut triangles (one segment each)
  std::vector<Vec3> a, b;          ///< segment end points
  double length = 0;
  Vec3 centroid = Vec3::Zero();  ///< length-weighted centroid of the segments
};

/// Appends to `rim` the segment of triangle t where the signed corner values d cross
/// zero (a value of exactly 0 counts as positive when `zero_is_positive`), adding to its
/// length and to the length-weighted centroid sum (callers divide by the length at the
/// end). Returns false, appending nothing, when t is not crossed. O(1).
bool append_rim_segment(const TriMesh& m, int32_t t, const double d[3], bool zero_is_positive,
                        Rim& rim);

/// Surface region inside a sphere connected to a seed: the triangles whose three
/// vertices lie inside, reached from the seed through shared edges.
struct SpherePatch {
  std::vector<int32_t> triangles;  ///< inside triangles, in order of discovery
  std::vector<int32_t> vertices;   ///< their vertices
  Rim rim;                  ///< sphere ∩ surface along the patch border (noise holes excluded)
  int64_t euler = 0;        ///< V − E + F of the patch
  int32_t noise_holes = 0;  ///< holes made by one outside vertex's 1-ring (filled for χ)
};

/// Extracts the patch of sphere (center, radius) around `seed` by breadth-first search
/// over half-edges with stamp arrays: O(patch size). With the vertex-based inside test
/// a hole can only be the 1-ring of an outside vertex (one face or the two faces of an
/// edge cannot be missing alone), so that is the noise hole counted.
void extract_sphere_patch(const TipContext& ctx, Workspace& ws, int32_t seed, const Vec3& center,
                          double radius, SpherePatch& out);

/// State of a patch grown by successive spheres (see the overload below).
struct PatchGrowth {
  uint32_t stamp = 0;             ///< Workspace stamp marking the patch (0: no patch yet)
  std::vector<int32_t> frontier;  ///< triangles next to the patch, outside the last sphere
  int64_t boundary = 0;           ///< patch half-edges whose triangle across is not in the patch
};

/// The same, continued from the patch of the previous call when `grow.stamp` is set:
/// then `out` must hold that patch, the sphere must contain all of its vertices, and the
/// Workspace's tmark and vmark (the patch's marks) must not have changed in between, nor
/// its stamps wrapped round (its other arrays may be used); the result equals a fresh extraction
/// (the triangles in order of discovery), at the cost of the new triangles plus the
/// frontier and rim. A fresh `grow` (stamp 0) extracts from scratch.
void extract_sphere_patch(const TipContext& ctx, Workspace& ws, int32_t seed, const Vec3& center,
                          double radius, SpherePatch& out, PatchGrowth& grow);

/// Outcome of growing one seed.
struct GrowResult {
  bool accepted = false;
  std::string reason;          ///< why a seed was rejected
  Vec3 center = Vec3::Zero();  ///< last sphere centre (an AICC), also when rejected
  double radius = 0;           ///< last sphere radius, also when rejected
  int iterations = 0;
  int64_t chi = 1;            ///< χ of the last patch after filling noise holes
  bool unsteady = false;      ///< accepted before the radius settled (a short stub)
  bool coarse_start = false;  ///< grown from the smaller start (OutletParams::coarse_start_edges)
  SpherePatch patch;          ///< final patch (a disc, χ = 1)
};

/// Grows the minimum containing sphere from the seed's 2-ring: AICC of the patch (with
/// the visibility rule after the first step), sphere containing the patch enlarged by
/// params.growth_factor, new patch; stops when the rim is planar
/// (λ3/λ2 ≤ planarity_max), orthogonal (min angle ≥ steady_orthogonality_deg, and never
/// below orthogonality_deg), the radius is steady (relative change ≤ radius_steady_tol)
/// and χ = 1 (after filling noise holes) for two consecutive iterations. Rejects as soon
/// as χ ≠ 1 (0: tube, < 0: junction; but see OutletParams::end_piece_iterations for a
/// blunt end's far side), when the sphere outgrows the component or after
/// max_iterations, unless (with params.accept_unsteady_before_junction) an earlier disc
/// was planar and orthogonal (≥ orthogonality_deg) but not steady: the last such disc is
/// then accepted (a short stub, a tapered end; the first sphere's disc too with
/// params.accept_first_disc). A rejected growth whose 2-ring reaches farther than
/// params.coarse_start_edges median edges is grown once more from a smaller start (its
/// 1-ring and the 2-ring within coarse_start_irc interior radii of curvature); that growth is
/// the result when it is accepted. O(Σ patch sizes).
GrowResult grow_tip(const TipContext& ctx, Workspace& ws, int32_t seed, const OutletParams& params);

/// The growth from that smaller start alone (not accepted, reason "no smaller start", when
/// the seed's 2-ring stays within coarse_start_edges median edges): for a seed whose growth
/// was accepted but whose cut plane failed (a decimated end's sphere reached its junction).
GrowResult grow_tip_from_coarse_start(const TipContext& ctx, Workspace& ws, int32_t seed,
                                      const OutletParams& params);

/// The rim curve's second moment about its centroid (each segment's exact, summed):
/// eigenvalues ascending (λ3 ≤ λ2 ≤ λ1) and the unit eigenvector of λ3. False for an empty rim.
bool rim_moments(const Rim& rim, Vec3* eigenvalues, Vec3* smallest);

/// Plane fitted to the rim points (rim_moments): normal = the eigenvector of λ3;
/// `planarity` = λ3/λ2. False for an empty rim.
bool rim_plane(const Rim& rim, Vec3* normal, double* planarity);

/// Minimum angle in degrees between the plane with unit normal n and the cut triangles.
double min_plane_surface_angle_deg(const TipContext& ctx, const Rim& rim, const Vec3& n);

}  // namespace arbor
