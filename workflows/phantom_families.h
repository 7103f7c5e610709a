// Phantom families for the outlet finder on real anatomy (issue 11): each preset is one
// random tree per seed with at least 50 ends of its kind, and family_surface() makes the
// surface a user would hold for that kind (sizes and times per family: docs/measurements.md).
//
// Ends of the kind are ≥ 50 for seeds 1–3
// (PhantomFamilies.EveryPresetHasFiftyEndsOfItsKind). The truth of each end is its
// PhantomTip (kind, flat, end, axis, radius, base); for flared_open use the openings that
// open_flat_ends returns (the cut lies a little behind each face).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/tri_mesh.h"
#include "outlets/open_ends.h"
#include "phantoms/phantom.h"
#include "surface/smooth.h"

namespace arbor {

enum class PhantomFamily { stubs, flared, flared_open, thin_ridged, coarse, coarse_extreme };

/// "stubs" | "flared" | "flared_open" | "thin_ridged" | "coarse"; throws InvalidInput listing them.
PhantomFamily parse_phantom_family(const std::string& name);

/// The name parse_phantom_family accepts.
std::string phantom_family_name(PhantomFamily f);

/// Short terminal branches, as in airway trees: 6 generations from a 2 mm root, segments
/// 6 radii long, mild asymmetry (0.15) and bending (0.2); 85 % of the leaves are stubs
/// whose apex lies 1–3 end radii beyond the junction, half of them tapered to 0.7–1 × the
/// radius; 0.15 mm voxels (ends ≥ 2.1 voxels in radius).
inline PhantomParams stub_family(uint32_t seed) {
  PhantomParams p;
  p.seed = seed;
  p.generations = 6;
  p.root_radius = 2.0;
  p.length_factor = 6.0;
  p.asymmetry = 0.15;
  p.curvature = 0.2;
  p.stub_share = 0.85;
  p.stub_taper = 0.7;
  p.spacing = 0.15;
  return p;
}

/// Flat cut ends like clipped models and an aortic root: 6 generations, every leaf ends
/// flat (a third plain, a third flared to 1.6 r, a third bulbous; a flared or bulbous end
/// without room stays plain), the root end bulbous; 0.2 mm voxels (faces ≥ 2.5 voxels).
inline PhantomParams flared_family(uint32_t seed) {
  PhantomParams p;
  p.seed = seed;
  p.generations = 6;
  p.root_radius = 2.0;
  p.length_factor = 6.0;
  p.curvature = 0.3;
  p.flat_end_share = 1.0;
  p.root_end = PhantomEnd::bulbous;
  p.spacing = 0.2;
  return p;
}

/// Thin, tortuous vessels from a binary label, like cerebral arteries from a TOF-MRA:
/// branching down to 0.47 mm radius (1 voxel), bending 1.2 (up to ~110° per segment),
/// voxels 0.47 × 0.47 × 0.7 mm, boundary voxels flipped with probability 0.15.
inline PhantomParams thin_ridged_family(uint32_t seed) {
  PhantomParams p;
  p.seed = seed;
  p.generations = 12;
  p.root_radius = 2.2;
  p.min_radius = 0.47;
  p.asymmetry = 0.1;
  p.curvature = 1.2;
  p.spacing_xyz = Eigen::Vector3d(0.47, 0.47, 0.7);
  p.label_noise = 0.15;
  return p;
}

/// Coarse triangulations, like an exported coronary STL: 6 generations, tips ~1.35 voxels
/// (0.32 mm voxels), the smoothed marching-cubes surface decimated by
/// kCoarseFamilyReduction: a cross-section of a thin vessel crosses 16–27 triangles
/// (8–13 vertices around; measured in Decimate.CoarseFamilyThinVesselsAreCoarse), long
/// thin triangles along the vessels, the rounded ends kept.
inline PhantomParams coarse_family(uint32_t seed) {
  PhantomParams p;
  p.seed = seed;
  p.generations = 6;
  p.root_radius = 2.0;
  p.length_factor = 6.0;
  p.asymmetry = 0.1;
  p.curvature = 0.3;
  p.spacing = 0.32;
  return p;
}

/// Share of the triangles decimate_surface removes for the coarse family.
constexpr double kCoarseFamilyReduction = 0.7;

/// The same tree on 0.2 mm voxels decimated by 98.5 % (anatomy_bench's coarse_extreme):
/// a cross-section of a thin vessel crosses 7–12 triangles, and the decimation has made
/// the rounded ends into cones of a few triangles.
constexpr double kCoarseExtremeSpacing = 0.2, kCoarseExtremeReduction = 0.985;

/// The preset of a family (flared_open: flared_family).
PhantomParams family_params(PhantomFamily f, uint32_t seed);

/// How family_surface smooths a mask's surface, to see how the finder depends on what a user
/// did (anatomy_bench --smooth): the family's own smoothing unless `iterations` ≥ 0.
struct FamilySmoothing {
  /// Sweeps or filter iterations; -1: the family's own (thin_ridged 5, else 20).
  int iterations = -1;
  SmoothingMethod method = SmoothingMethod::volume_conserving;  ///< used when iterations ≥ 0
  double passband = 0.1;  ///< windowed_sinc's pass band (3D Slicer's smoothing 0.5 is 0.01)
  /// Instead of `method`: VTK's plain Laplacian (vtkSmoothPolyDataFilter, relaxation 0.1),
  /// which shrinks thin vessels and folds their triangles.
  bool vtk_laplacian = false;
  /// The faces where the label meets the image's border are left open, as the surface
  /// stage leaves them (SurfaceConfig::open_image_border); only a cropped field of view
  /// has such faces, and the decimated families (models from other tools) keep theirs.
  bool open_image_border = true;
  /// The wall angle that bound (find_image_border_faces; anatomy_bench --image-border open:A).
  double border_wall_angle_deg = OpenEndParams{}.min_wall_angle_deg;
};

/// A field of view that ends across the tree, as a TOF-MRA slab or a CT's last slice does
/// (anatomy_bench --fov): the mask families' grid cropped by crop_field_of_view.
struct FamilyView {
  int axis = -1;      ///< the grid axis the border is orthogonal to; -1 = the whole tree
  double keep = 1.0;  ///< share of the grid's voxels kept along it, from its low end
};

/// The surface of a family's tree as a user would hold it:
/// - stubs: mask (rasterize_mask on phantom_geometry(tree, phantom_spacing(p))), marching
///   cubes, default smoothing (volume conserving, 20 sweeps).
/// - flared: marching cubes of the signed distance field on that grid (flat faces exact).
/// - flared_open: the same cut open at every flat end (open_flat_ends; where a rim comes out
///   touching itself or off its plane, all ends again with depth_scale 0.75, 1.25, 0.5,
///   1.5, the first that opens them all); `openings` (if
///   given) receives the holes' truth, one per flat tip in tip order.
/// - thin_ridged: mask, add_label_noise(p.label_noise, p.seed), marching cubes, light
///   smoothing (volume conserving, 5 sweeps).
/// - coarse: as stubs, then decimate_surface(kCoarseFamilyReduction); coarse_extreme: on
///   kCoarseExtremeSpacing voxels, decimated by kCoarseExtremeReduction.
/// `smoothing` replaces the mask families' smoothing (not flared, flared_open); `view`
/// crops their grid (`openings` then receives the ends left: FieldOfView::tips; the
/// surface is the root's piece, not the largest; the flared families throw InvalidInput).
/// stubs and thin_ridged then get p.label_islands islands in their mask (add_label_islands).
/// Closed, manifold, one component besides those islands (flared_open: one border loop per
/// flat end).
/// Deterministic. Throws what the steps throw.
TriMesh family_surface(PhantomFamily f, const PhantomTree& tree, const PhantomParams& p,
                       std::vector<PhantomTip>* openings = nullptr,
                       const FamilySmoothing& smoothing = {}, const FamilyView& view = {});

/// The ends a finder should find on family_surface: the tree's tips, or for flared_open the
/// holes (`openings`, as family_surface gave them) followed by the tips left closed (those
/// that are not flat: open_flat_ends opens flat ends only), or through a field of view
/// the ends it leaves (`openings`: FieldOfView::tips).
std::vector<PhantomTip> family_truth(PhantomFamily f, const PhantomTree& tree,
                                     const std::vector<PhantomTip>& openings);

}  // namespace arbor
