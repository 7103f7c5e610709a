// Synthetic vessel / airway trees with known truth (tips, radii, volume), for tests,
// benchmarks and `arbormesh demo`. Pure C++/Eigen: a tree is a set of tubes with an exact
// signed distance; rasterisers turn it into a mask, a CT-like grayscale image or a signed
// distance field on an ImageGeometry.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"

namespace arbor {

/// Shape of a tube end: `round` = hemispherical cap (the default), `flat` = cut
/// orthogonally, `flared` = the radius grows linearly to flare_ratio·r over the last 2 r
/// and is then cut (a trumpet), `bulbous` = grows to bulb_ratio·r and back to about
/// 1.25 r over the last 2.5 r, then cut (like an aortic root's sinus).
enum class PhantomEnd { round, flat, flared, bulbous };

/// "round" | "flat" | "flared" | "bulbous"; throws InvalidInput naming `option` and the choices.
PhantomEnd parse_phantom_end(const std::string& name, const std::string& option = "root_end");

/// The name parse_phantom_end accepts for `e`.
std::string phantom_end_name(PhantomEnd e);

struct PhantomParams {
  uint32_t seed =
      1;  ///< random seed; same seed → identical tree (own generator, platform independent)
  int32_t generations = 3;     ///< bifurcation levels below the root segment (1 → a Y with 3 tips
                               ///< incl. root end); 0..12 (placement is O(segments²))
  double root_radius = 2.0;    ///< mm
  double min_radius = 0.0;     ///< stop branching where a child would be thinner than this (mm; 0 =
                               ///< use generations only)
  double length_factor = 7.0;  ///< segment length / its radius (jittered ±15 % by the seed)
  double murray_exponent = 3.0;  ///< r0^k = r1^k + r2^k at every junction
  double asymmetry = 0.0;  ///< 0 = equal children; up to ~0.5 = lung-like unequal split (max 0.9)
  double branch_angle_deg =
      35.0;                ///< half-angle between children (jittered ±15 % by the seed); (0, 80]
  double curvature = 0.0;  ///< bending of segments: total turn of a segment = curvature × 60° (0 =
                           ///< straight); 0..1.5
  double spacing = 0.25;       ///< voxel size in mm for rasterisation
  double foreground = 400;     ///< grayscale: value inside the tree (CT-like)
  double background = 0;       ///< grayscale: value outside
  double noise_sigma = 25;     ///< grayscale: Gaussian noise σ (seeded, per voxel)
  double blur_sigma_mm = 0.3;  ///< grayscale: Gaussian blur σ in mm (0 = none)
  bool cut_root_at_border =
      false;  ///< the root runs into the image border (a flat, open-by-segmentation end)
  // Ends like real anatomy (issue 11). The defaults change nothing; the choices below come
  // from a random stream of their own (counter-based on seed and segment), so the tree
  // itself is the same tree as without them.
  double stub_share = 0.0;  ///< share of the leaves made short terminal stubs, [0, 1]; stub_share +
                            ///< flat_end_share ≤ 1
  double stub_min_radii =
      1.0;  ///< a stub's apex lies at least this many of its end radii beyond its base, ≥ 1
  double stub_max_radii =
      3.0;  ///< ... and at most this many (uniform in [min, max]), ≥ stub_min_radii
  double stub_taper_share = 0.5;  ///< share of the stubs that taper, [0, 1]
  double stub_taper =
      0.6;  ///< a tapered stub's end radius = start radius × U[stub_taper, 1); in (0, 1)
  double flat_end_share = 0.0;  ///< share of the leaves that end flat (plain, flared or bulbous, a
                                ///< third each by the seed), [0, 1]
  double flare_ratio =
      1.6;  ///< a flared end grows linearly to flare_ratio × r over its last 2 r, [1, 3]
  double bulb_ratio = 1.6;  ///< a bulbous end grows to bulb_ratio × r, then back to ~1.25 r over
                            ///< its last 2.5 r, [1.3, 3]
  PhantomEnd root_end = PhantomEnd::round;  ///< shape of the root end (not with cut_root_at_border)
  Eigen::Vector3d spacing_xyz =
      Eigen::Vector3d::Zero();  ///< per-axis voxel size (mm); all zero = `spacing` on every axis
  double label_noise =
      0.0;  ///< binary mask: probability that a boundary voxel flips (add_label_noise), [0, 0.5]
  int32_t label_islands = 0;  ///< binary mask: islands of 1–20 voxels set apart from the tree
                              ///< (add_label_islands), ≥ 0
};

/// One tube: a polyline axis with the radius varying linearly with arc length from
/// radius_start to radius_end, or given at every axis point by `radii`. Each polyline piece
/// is a round cone (the convex hull of the spheres at its two ends), so ends are
/// hemispherical and bends have no gaps. A flat end clips the segment's solid by the
/// plane through that axis end point orthogonal to the end piece (the half-space behind it
/// is kept): every piece's distance d becomes max(d, distance to the plane), which is the
/// union of the pieces clipped (exact sign; exact distance inside and on the face).
struct PhantomSegment {
  std::vector<Eigen::Vector3d> axis;  ///< ≥ 2 points, from the junction (or the root end) outwards
  double radius_start = 1.0;          ///< mm, at axis.front()
  double radius_end = 1.0;            ///< mm, at axis.back()
  int32_t parent =
      -1;  ///< index of the parent segment (whose axis.back() is our axis.front()), -1 for the root
  int32_t generation = 0;     ///< 0 for the root
  std::vector<double> radii;  ///< optional sphere radius at every axis point (same size as axis, >
                              ///< 0); empty = linear
  bool flat_start = false;    ///< cut orthogonally at axis.front() (normal axis[0] − axis[1])
  bool flat_end = false;      ///< cut orthogonally at axis.back() (normal along the last piece)
};

struct PhantomTip {
  Eigen::Vector3d end;  ///< apex of the rounded tip on the surface; flat end: centre of the flat
                        ///< face (root with a border cut: centre of the cut on the border plane)
  Eigen::Vector3d
      axis;  ///< unit outward tube direction at the tip (flat end: outward normal of the face)
  double radius =
      0;  ///< tube radius at the tip (mm); flat end: the radius of the face (the flared radius)
  Eigen::Vector3d base;  ///< point on the axis where the terminal tube leaves its junction (a
                         ///< correct cut lies between base and end)
  bool is_root = false;
  std::string kind = "round";  ///< "round", "stub", "tapered_stub", "flat", "flared" or "bulbous"
                               ///< (a border-cut root is "flat")
  bool flat = false;           ///< the end is a flat face (flat, flared, bulbous, border cut)
  /// The terminal tube's axis from its junction out to `end` (a curved vessel's local
  /// direction, for scoring planes found on it).
  std::vector<Eigen::Vector3d> path;
  /// An end on an image border (crop_field_of_view): the face the label has there, the
  /// piece of the last layer's mask that holds the end (two vessels whose sections meet
  /// there share it). Its centroid on the border plane, its equivalent radius
  /// √(area / π) and the border's outward normal; opening_radius 0 for every other end.
  Eigen::Vector3d opening = Eigen::Vector3d::Zero();
  Eigen::Vector3d opening_normal = Eigen::Vector3d::UnitZ();
  double opening_radius = 0;
};

struct PhantomTree {
  std::vector<PhantomSegment> segments;  ///< segments[0] is the root
  std::vector<PhantomTip> tips;          ///< the root end first, then every leaf in segment order
  double blend_radius = 0.0;             ///< width of the smooth union at junctions (mm)
  bool border_cut =
      false;  ///< the root is cut by the plane (border_point, border_normal) = the image border
  Eigen::Vector3d border_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d border_normal = Eigen::Vector3d::UnitZ();  ///< points out of the image

  /// Signed distance (mm), negative inside: exact distance to the union of the round cones
  /// of each segment, and between segments a polynomial smooth-min of the two nearest
  /// segments with width blend_radius (rounds junctions; changes nothing where the two
  /// nearest segments differ by more than blend_radius). Flat ends clip their segment
  /// (PhantomSegment). Ignores the border cut. Throws InvalidInput for a segment whose
  /// radii do not match its axis.
  /// O(total pieces) per call (the rasterisers below use a grid instead).
  double signed_distance(const Eigen::Vector3d& p) const;
  /// Axis-aligned box of the tubes (world), clipped at the border plane if border_cut and
  /// at flat ends (exact where the pieces that reach a flat face run along its normal, as
  /// the generator makes them; a box containing the solid otherwise).
  BoundingBox bounds() const;
};

/// A random tree: the root segment starts at the origin and runs along −z (its tip axis is
/// +z); every bifurcation splits by Murray's law with the given asymmetry, children at
/// branch angles weighted by radius (the thinner child turns more), branching planes
/// turned ~90° per generation. A child that would pass closer than 0.5·(r1 + r2) to
/// the surface of a non-adjacent segment (not parent, child or sibling) is re-drawn up to
/// 16 times (roll and length); a junction whose children cannot be placed becomes a leaf,
/// so the tip count can fall below 2^generations + 1 in crowded trees.
/// Then the ends are shaped (stub_share, flat_end_share, root_end), each leaf in segment
/// order by its own counter-based draws:
/// - a stub is the leaf shortened (and, for stub_taper_share of them, tapered) so that its
///   apex lies k ∈ U[stub_min_radii, stub_max_radii] end radii from its base (the point
///   where the tube leaves the junction, as for every tip), solved by bisection on the
///   cut length; shortening only removes material, so no collision can appear. A leaf too
///   short for its k stays round.
/// - a flat end replaces the last 1 r (plain), 2 r (flared) or 2.5 r (bulbous) of the axis
///   by a straight stretch along the tangent there, with the radius profile of the shape,
///   and cuts it at the end point. A flared or bulbous end that would come within
///   0.25·(R + r_other) of another tube's surface, or begin less than 0.5 r beyond the
///   base, becomes a plain flat end; a plain one that fails stays round.
/// - the root end the same at the root's start.
/// Throws InvalidInput naming the field for a parameter out of range. Deterministic.
/// Complexity O(S²) in the number of segments S.
PhantomTree make_phantom_tree(const PhantomParams& p);

/// Root along −z from the origin (length 7·radius) and two children at ±angle_deg from
/// the root direction in the x-z plane (length 7·radius each); all three tubes have the
/// same radius. 3 tips. Throws InvalidInput for radius ≤ 0 or an angle outside (0, 80].
PhantomTree make_y_bifurcation(double radius, double angle_deg);

/// Root along −z and three children 40° off its axis, 120° apart around it, all of the
/// same radius and length 7·radius. 4 tips. Throws InvalidInput for radius ≤ 0.
PhantomTree make_trifurcation(double radius);

/// The same tree with every length multiplied by `factor` (axes, radii, tips, blend
/// radius, border point): for trees in metres (0.001), centimetres (0.1) or other units.
/// signed_distance(factor·x) of the result = factor · signed_distance(x) of the input.
/// Throws InvalidInput for a factor that is not positive and finite.
PhantomTree scale_phantom_tree(const PhantomTree& tree, double factor);

/// A grid covering the tree's bounds plus pad_voxels on every side, cubic voxels of
/// `spacing`, with the given direction (orthonormal columns; the box is built in that
/// frame). With a border cut, the grid ends on the border side with its last voxel centre
/// half a voxel inside the border plane (the plane normal must then be ± one direction
/// column). A flat end face orthogonal to a grid axis (a flat root end) lies halfway
/// between two layers of voxel centres: the origin moves back by up to one voxel on that
/// axis (the first such face in segment order decides). Throws InvalidInput for spacing ≤ 0, pad <
/// 0, a non-orthonormal direction, a border plane not along a grid axis, or more than 2^31 voxels.
ImageGeometry phantom_geometry(const PhantomTree& tree, double spacing, int pad_voxels = 4,
                               const Eigen::Matrix3d& direction = Eigen::Matrix3d::Identity());

/// The same with voxels of `spacing` (x, y, z of the grid frame; anisotropic allowed): the
/// scalar overload is this one with (s, s, s). Throws InvalidInput as above naming the axis.
ImageGeometry phantom_geometry(const PhantomTree& tree, const Eigen::Vector3d& spacing,
                               int pad_voxels = 4,
                               const Eigen::Matrix3d& direction = Eigen::Matrix3d::Identity());

/// The voxel size the parameters ask for: spacing_xyz when it is set, else `spacing` on
/// every axis.
Eigen::Vector3d phantom_spacing(const PhantomParams& p);

/// 1 where the voxel centre is inside (signed distance < 0). Parallel over z slices,
/// deterministic. Cost O(voxels + Σ per-voxel candidate pieces) via a coarse grid of piece
/// lists (timing: docs/measurements.md).
MaskImage rasterize_mask(const PhantomTree& tree, const ImageGeometry& g);

/// CT-like image: partial volume (coverage = clamp(0.5 − d/h, 0, 1), h the mean voxel
/// size), foreground/background levels, separable Gaussian blur (blur_sigma_mm), then
/// Gaussian noise (noise_sigma) from a counter-based generator seeded by p.seed (the same
/// for any thread count). One float grid. Throws InvalidInput for negative σ's.
GrayImage rasterize_gray(const PhantomTree& tree, const ImageGeometry& g, const PhantomParams& p);

/// Signed distance at every voxel centre (mm, negative inside), exact as signed_distance()
/// wherever it is below band − blend_radius, with band = 4 × the largest spacing +
/// blend_radius; clamped to +band further out. Marching cubes at level 0 gives an
/// analytic-quality surface.
GrayImage signed_distance_field(const PhantomTree& tree, const ImageGeometry& g);

/// Enclosed volume (mm³), border cut ignored, by integrating the partial-volume coverage
/// clamp(0.5 − d/h, 0, 1) over a grid of step h = `spacing` (parallel over slices, summed in
/// a fixed order); the ramp's bias is about +(h/r)²/12 for a tube (accuracy measured:
/// docs/measurements.md). Throws InvalidInput for spacing ≤ 0 or more than 2^31 samples.
double phantom_volume(const PhantomTree& tree, double spacing);

/// {"format":"arbormesh.phantom/1","tips":[{"end":[x,y,z],"axis":[..],"radius":r,"base":[..],
/// "role":"root"|"leaf","kind":"round"|"stub"|...,"flat":bool}],"volume_mm3":V,
/// "volume_spacing_mm":h,"segments":S,"blend_radius_mm":b}
/// with V = phantom_volume(tree, h), h = the smallest tube radius / 8, coarsened if needed
/// to keep the integration grid under 6·10⁷ samples.
nlohmann::json phantom_truth_json(const PhantomTree& tree);

}  // namespace arbor
