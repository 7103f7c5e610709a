// Parameters of the automatic outlet identification (DESIGN.md §3 steps 1–7).
#pragma once

namespace arbor {

/// Tuning of find_outlets. Every field has a default that works on smoothed and raw
/// marching-cubes surfaces of vessel and airway trees.
struct OutletParams {
  /// Enlargement of the minimum containing sphere per growth iteration (1.05–1.2).
  double growth_factor = 1.1;
  /// Minimum angle in degrees between a cut plane and the surface along the cut.
  double orthogonality_deg = 50.0;
  /// Minimum plane/surface angle in degrees for a growth to count as steady (the radius
  /// settled); a growth that never gets there may still end at its last state above
  /// orthogonality_deg before a junction (accept_unsteady_before_junction).
  double steady_orthogonality_deg = 60.0;
  /// Largest ρ = σ3/σ2 of the cut's normal covariance for a tube-like cross-section
  /// (DESIGN.md: 0.6; 0.7 because a real vessel end just past a bend measured 0.62–0.71;
  /// no phantom family's result changes between 0.6 and 0.7: docs/measurements.md).
  double rho_max = 0.7;
  /// Largest ratio λ3/λ2 of the rim curve's point covariance for a "planar" rim.
  double planarity_max = 0.08;
  /// Smallest accepted tip radius in mesh units (0: only the edge-length bound applies).
  double min_tip_radius = 0.0;
  /// On a uniformly sampled surface that is not rough (search_smoothing_long_edge_share,
  /// search_smoothing_fold_share), the smallest accepted tip radius in its median edges: a
  /// marching-cubes edge is about a voxel, and a tip of under a third of one is a bump of
  /// label noise, however small its own triangles (find_and_cap_outlets; 0 = none).
  double min_tip_radius_median_edges = 0.3;
  /// Smallest accepted tip radius in segments of its cut (the mean length of the pieces in
  /// which the cut plane crosses its triangles).
  double min_tip_radius_edges = 1.5;
  /// A seed needs κ2 ≤ ratio·κ1 (both negative, κ1 ≤ κ2): its smaller curvature at
  /// least this share of the larger. A rounded tip end is close to umbilic (≈ 1); a tube
  /// has κ2 ≈ 0, and its vertices, half of a tree's surface, would only grow tube bands
  /// to be rejected. 0 accepts every doubly convex vertex (DESIGN.md §3 step 4); why 0.15:
  /// docs/measurements.md.
  double seed_curvature_ratio = 0.15;
  /// A doubly convex vertex is a seed also when its angle deficit (2π minus its triangles'
  /// angles there, in degrees) is at least this: the few vertices of a decimated end share
  /// its 2π, each too flat one way for the ratio (0 = the ratio alone).
  double seed_deficit_deg = 60.0;
  /// Before the search, split edges where the surface turns more than this between
  /// neighbouring vertices (degrees; thin tubes of 6–10 triangles around; 0 = never):
  /// refine_coarse_regions, applied by find_and_cap_outlets.
  double refine_coarse_deg = 30.0;
  /// RefineCoarseParams::coarse_crease_share for that refinement (1 = creases never split).
  double refine_coarse_crease_share = 0.4;
  /// RefineCoarseParams::long_edge_ratio for that refinement (0 = long edges along a coarse
  /// tube are not split for their own sake).
  double refine_coarse_long_edge_ratio = 0.5;
  /// RefineCoarseParams::needle_length for that refinement: needles whose long side exceeds
  /// this many median edges are split first (0 = never).
  double refine_needle_length = 2.5;
  /// RefineCoarseParams::needle_aspect: a needle's long side exceeds this many heights.
  double refine_needle_aspect = 6.0;
  /// Volume-conserving sweeps of a copy of a rough surface on which the search is run again
  /// (raw or VTK-smoothed marching cubes of thin vessels: voxel steps and folded triangles);
  /// the cuts are still made on the surface as given (0 = never; outlets/search_smoothing.h).
  int search_smoothing_sweeps = 5;
  /// A surface is rough when more than this share of its edges join triangles facing more
  /// than 90° apart (a lightly smoothed thin_ridged surface: 0.12–0.18 %, raw 2.9 %).
  double search_smoothing_fold_share = 0.005;
  /// ... and uniformly sampled: at most this share of its edges longer than 3 median edges
  /// (marching cubes: 0; a decimated surface, whose vessels may be thinner than its
  /// triangles and are lost to smoothing: coarse_extreme 1.2–1.6 %).
  double search_smoothing_long_edge_share = 0.001;
  /// ... and the smoothed copy is searched only when its refinement (refine_coarse_deg)
  /// splits at most this many edges per triangle: a surface coarser than that loses its
  /// vessels to smoothing (the aorta decimated to 128 triangles: 1.9; thin_ridged raw 0.55).
  double search_smoothing_max_splits = 1.0;
  /// A cut of such a search that fails on the surface as given is tried once more with the
  /// wall within this many of its radii taken from the smoothed copy (0 = never).
  double search_smoothing_rewall_radii = 5.0;
  /// When a growth's radius is steady but the disc is not accepted (its rim leans: a lumpy
  /// end whose AICC moves out with the patch), the next sphere is at least growth_factor
  /// times the last one, so the growth moves on down the vessel instead of stalling.
  bool grow_when_stalled = true;
  /// The seeds of a rejected tube band or junction patch that are skipped: those closer to
  /// its sphere's centre than its nearest vertex plus this share of the way out to the sphere
  /// radius (0 = none skipped, 1 = the whole band; its outer part may still reach an end).
  double band_skip_share = 0.5;
  /// band_skip_share for a band vertex as round as an end's cap (κ2 ≥ band_umbilic_ratio·κ1):
  /// the band may stop just short of an end, whose seeds are then not skipped.
  double band_skip_share_umbilic = 0.1;
  /// Smallest κ2/κ1 of a band vertex that counts as round (band_skip_share_umbilic); a
  /// voxel ridge along the wall is less (1 = none counts).
  double band_umbilic_ratio = 0.4;
  /// A seed whose growth or cut plane fails and whose 2-ring reaches farther than this many
  /// median edges (a decimated end whose triangles run down its tube: the first sphere holds
  /// the junction) is grown again from its 1-ring and the 2-ring vertices within
  /// coarse_start_irc (0 = never).
  double coarse_start_edges = 2.5;
  /// That smaller start's reach, in the seed's interior radii of curvature (1/|κ1|).
  double coarse_start_irc = 1.0;
  /// In its first this many spheres, a growth whose patch is a disc with one hole, the
  /// piece of surface in it within 1.25 sphere radii (a blunt end's far side), grows on over
  /// it instead of being rejected as a tube band, and is then a tip only in a steady state
  /// (0 = never).
  int end_piece_iterations = 3;
  /// Maximum number of sphere-growth iterations per seed.
  int max_iterations = 40;
  /// Relative change of the sphere radius below which it counts as steady.
  double radius_steady_tol = 0.15;
  /// When the growth stops at a junction (or outgrows the component, or runs out of
  /// iterations) after a disc whose rim was planar and orthogonal but whose radius was
  /// still changing, take that disc as the tip: short terminal stubs (1–3 radii) reach
  /// their junction before the radius settles (the paper's steady-radius criterion).
  bool accept_unsteady_before_junction = true;
  /// That last disc may be the first sphere's (the seed's 2-ring): on a decimated thin
  /// vessel the 2-ring already spans the end, and the next sphere leans on the tube
  /// (false: from the second sphere on, as a steady state needs).
  bool accept_first_disc = true;
  /// Radii of vessel the cut must leave below it (a parallel cut that deep is clean, of
  /// about the same radius); a plane closer to a junction (short stubs) moves out towards
  /// the tip until it is (0 = never moved).
  double junction_clearance = 1.0;
  /// Radii of vessel below the cut whose cross-sections give the tube's axis (their
  /// centroids' line): where the plane from the rim's normals leans on the axis by more than
  /// axis_tilt_deg (voxel ridges, a bulb above a stem), it takes that axis (0 = never).
  double axis_depth_radii = 3.0;
  /// Radii of vessel above the cut (towards the end) whose cross-sections join those below
  /// for that axis, so that it is the tube's direction at the cut, not below it (0 = below only).
  double axis_above_radii = 1.0;
  /// A cross-section counts for that axis while its radius is within this share of the cut's.
  double axis_section_tolerance = 0.4;
  /// Radii around the cut within which the wall's normals give a second estimate of the tube
  /// axis (the direction most orthogonal to them); the plane then takes the mean of the two
  /// directions (voxel ridges tilt each its own way; 0 = never).
  double axis_ball_radii = 3.0;
  /// Radii a cut plane must lie below its tip's apex (the highest point beyond it) where its
  /// axis is unclear (apex_clearance_spread_deg): a plane closer to the rounded end moves down
  /// the tube to that depth and is aligned with the axis there, if that cut is clean and
  /// orthogonal (0 = never).
  double apex_clearance_radii = 2.5;
  /// Spread in degrees between the rim's normal, the sections' axis and the wall's axis
  /// (axis_depth_radii, axis_ball_radii) above which a cut's axis counts as unclear.
  double apex_clearance_spread_deg = 5.0;
  /// Times the plane is aligned with those two axes (axis_depth_radii, axis_ball_radii), each
  /// pass's sections parallel to the plane the last one gave (0 = never aligned).
  int axis_passes = 2;
  /// Lean in degrees between the plane's normal and the tube axis below it above which
  /// the plane is re-oriented along the axis (axis_depth_radii).
  double axis_tilt_deg = 3.0;
  /// A plane with no tube below it (junction_clearance) whose parallel sections within 3 of
  /// its radii below widen to this many times its radius (a bump of label noise on a
  /// vessel's end) moves to that wider end (cut_plane.cpp; 0 = never).
  double wider_end_ratio = 1.3;
  /// ... where that end's cut is at least this round (the square root of the ratio of its
  /// curve's two in-plane variances; a junction's section measured 0.52, such ends 0.78–0.93).
  double wider_end_roundness = 0.7;
  /// ... and where that end's plane turns at least this many degrees from the plane's own
  /// (a bump leans on the end; the narrow end of a taper is in line with its wider part).
  double wider_end_turn_deg = 15.0;
  /// A tip whose region beyond its cut holds a second peak of height standing this many
  /// radii above where it joins the first (two branches past a junction, cut below it) is
  /// refused (0 = never).
  double end_prominence_radii = 0.75;
  /// A tip whose cap is a sphere and whose sections below it close as that sphere does, to
  /// 1 / this of its widest, before the vessel it stands on, is an aneurysm's dome: wall, not
  /// an outlet (aneurysm_dome.h; 0 = never).
  double dome_neck_ratio = 1.1;
  /// ... when that vessel lies within this many of the dome's radii below its widest section.
  double dome_neck_length = 1.5;
  /// Number of cut-plane refinements (step 6).
  int refinements = 4;
  /// Number of fine-tuning moves of the plane through the AICC beyond it (step 7).
  int fine_tune_steps = 4;
  /// Along cuts and rims, use the mean fitted vertex normal of a triangle instead of its
  /// facet normal (robust on raw staircase surfaces).
  bool smooth_cut_normals = true;
  /// Detect flat (planar, sharp-rimmed) ends such as vessels cut by the image border.
  bool detect_flat_ends = true;
  /// Largest angle in degrees between neighbouring normals inside a flat end face.
  double flat_face_angle_deg = 8.0;
  /// Minimum angle in degrees between a flat end face and the wall next to its rim.
  double flat_rim_angle_deg = 60.0;
  /// The same for a small flat end (under 3 median edges in radius: a decimated vessel's end
  /// of a few triangles whose corners defeat the flat-vertex test); 0 = no small flat ends.
  double small_flat_rim_deg = 45.0;
  /// Largest angle in degrees between neighbouring normals inside a small flat end face.
  double small_flat_face_deg = 25.0;
  /// Largest lean in degrees of a flat end's face from the section orthogonal to its
  /// vessel, for faces the passes above leave (a vessel leaving the image's field of view
  /// aslant: a domed, round-rimmed ellipse after smoothing); 0 = no such faces.
  double oblique_flat_end_deg = 65.0;
  /// A face on a side of the surface's bounding box (the image's border) behind which no
  /// orthogonal cut fits is itself the end, in its plane, where no grown tip reaches it and
  /// it spans at least this share of the section just below it across (a round tip's crown
  /// there spans under half), half of it on a side that holds several such faces (an image
  /// border across several vessels); 0 = never.
  double border_face_share = 0.6;
  /// Components of the input whose area is under this share of the largest one's (islands
  /// of label noise, cavities: no part of the vessel) are left out of the search and of the
  /// output, each named in a warning (find_and_cap_outlets; 0 = every component kept).
  double min_component_area_share = 0.01;
  /// Reorder vertices/triangles along a Morton curve before the hot loops (memory
  /// locality; also makes the result bit-identical for any input order).
  bool canonical_order = true;
  /// OpenMP threads for the parallel loops (0 = all available).
  int threads = 0;
  /// Throw StageError when no tip is found (false: return an empty result, e.g. when the
  /// surface's open ends or caps are outlets already).
  bool fail_without_tips = true;
};

}  // namespace arbor
