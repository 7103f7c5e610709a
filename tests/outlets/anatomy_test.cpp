// The outlet finder on phantom families that look like real anatomy rather than like the
// algorithm's favourite case (workflows/phantom_families.h): short terminal stubs (straight
// and tapered), flat, flared and bulbous cut ends (an aortic root), the same left open,
// thin tortuous vessels from noisy labels on anisotropic voxels, coarse decimated tubes;
// and one tree in metres, millimetres and centimetres. Per family at least 50 ends, and
// sensitivity and precision of at least 0.98 each.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "checks/self_intersection.h"
#include "core/components.h"
#include "core/log.h"
#include "core/orientation.h"
#include "outlets/outlet_stage.h"
#include "phantoms/phantom_score.h"
#include "workflows/phantom_families.h"

namespace arbor {
namespace {

struct FamilyRun {
  PhantomScore score;
  OutletStageResult result;
  int holes = 0;                            ///< the open family's holes (the other families: 0)
  int border_ends = 0, border_matched = 0;  ///< ends on a field of view's border
};

// The family's surface for `seed`, its outlets as the CLI finds them (tips only, or cut
// and capped), scored against family_truth (for the open family its holes and the ends left
// closed).
// `smoothing` replaces the family's own smoothing of its surface, `find` the finder's defaults.
// `view` crops the image to a field of view (FamilyView).
FamilyRun run_family(PhantomFamily f, uint32_t seed, bool cap,
                     const FamilySmoothing& smoothing = {}, const OutletParams& find = {},
                     const FamilyView& view = {}) {
  const PhantomParams p = family_params(f, seed);
  const PhantomTree tree = make_phantom_tree(p);
  std::vector<PhantomTip> openings;
  const TriMesh surf = family_surface(f, tree, p, &openings, smoothing, view);
  OutletStageParams sp;
  sp.find = find;
  sp.tips_only = !cap;
  FamilyRun run;
  run.result = find_and_cap_outlets(surf, sp, phantom_family_name(f));
  std::vector<FoundPlane> found;
  if (cap) {
    for (const OutletInfo& o : run.result.capped.outlets) found.push_back({o.center, o.normal});
  } else {
    for (const CutPlane& c : run.result.plan.cuts) found.push_back({c.point, c.normal});
  }
  run.holes = static_cast<int>(openings.size());
  const std::vector<PhantomTip> truth = family_truth(f, tree, openings);
  run.score = score_against_truth(truth, found);
  for (size_t t = 0; t < truth.size(); ++t)
    if (truth[t].kind == "border") {
      ++run.border_ends;
      run.border_matched += run.score.found_of_truth[t] >= 0;
    }
  std::printf(
      "[anatomy] %-12s seed %u: %d triangles, %d ends, %d outlets found, %d matched: "
      "sensitivity %.3f, precision %.3f\n",
      phantom_family_name(f).c_str(), seed, surf.num_triangles(), run.score.truth, run.score.found,
      run.score.matched, run.score.sensitivity(), run.score.precision());
  for (size_t t = 0; t < run.score.found_of_truth.size(); ++t)
    if (run.score.found_of_truth[t] < 0) {
      const PhantomTip& tip = truth[t];
      // The nearest plane found: where it lies along base → end, off the axis, and turned.
      int best = -1;
      for (size_t k = 0; k < found.size(); ++k)
        if (best < 0 || (found[k].point - tip.end).norm() < (found[best].point - tip.end).norm())
          best = static_cast<int>(k);
      double u = 0, off = 0, ang = 0;
      if (best >= 0) {
        const AxisPlace at = place_on_tip(tip, found[best].point);
        u = at.u;
        off = at.off / tip.radius;
        ang = std::acos(std::clamp(found[best].normal.normalized().dot(at.dir), -1.0, 1.0)) * 180 /
              M_PI;
      }
      std::printf(
          "[anatomy]   missed: end (%.3f, %.3f, %.3f), radius %.3f, %s, %.2f radii from its base; "
          "nearest plane at u %.2f, %.2f radii off the axis, %.1f deg\n",
          tip.end.x(), tip.end.y(), tip.end.z(), tip.radius, tip.kind.c_str(),
          (tip.end - tip.base).norm() / tip.radius, u, off, ang);
    }
  for (size_t k = 0; k < run.score.truth_of_found.size(); ++k)
    if (run.score.truth_of_found[k] < 0)
      std::printf("[anatomy]   spurious: (%.3f, %.3f, %.3f)\n", found[k].point.x(),
                  found[k].point.y(), found[k].point.z());
  return run;
}

// `bar` is issue 11's 0.98 where it is met; where it is not yet (flat ends that swell into
// a bulb, vessels of one voxel in radius from a noisy label), the level measured now, so
// that the test still fails on a regression (the note of issue 11 gives the figures).
void expect_family(PhantomFamily f, double bar) {
  const FamilyRun run = run_family(f, 1, false);
  EXPECT_GE(run.score.truth, 50) << phantom_family_name(f);
  EXPECT_GE(run.score.sensitivity(), bar) << phantom_family_name(f);
  EXPECT_GE(run.score.precision(), bar) << phantom_family_name(f);
}

// The capped surface is closed, outward, free of crossings, with sound caps and rims.
void expect_capped_well(const FamilyRun& run) {
  const TriMesh& m = run.result.capped.mesh;
  const Topology t = build_topology(m);
  EXPECT_TRUE(is_closed(t));
  EXPECT_TRUE(is_outward(m, t));
  EXPECT_FALSE(find_self_intersection(m).found);
  EXPECT_GE(run.result.capped.min_rim_angle_deg, 20.0);
  // A rim on a decimated wall of needles is held to the input's wall next to it
  // (CappingParams::wall_angle_as_input), and says so.
  if (run.result.capped.held_to_input.empty())
    EXPECT_GE(run.result.capped.min_triangle_angle_near_rims_deg, 10.0);
  else
    EXPECT_GE(run.result.capped.min_triangle_angle_near_rims_deg, 1.0);
}

TEST(AnatomyFamilies, ShortStubs) { expect_family(PhantomFamily::stubs, 0.98); }

// Seed 2 with the plane taking the mean of its axis and of the wall's own within 3 radii
// (OutletParams::axis_ball_radii): 65 of 65 ends, 63 without (0.969).
TEST(AnatomyFamilies, StubPlanesTakeTheWallsAxisToo) {
  const FamilyRun run = run_family(PhantomFamily::stubs, 2, false);
  EXPECT_GE(run.score.sensitivity(), 0.99);
  EXPECT_GE(run.score.precision(), 0.99);
}

// Measured 0.969 / 0.969 on seed 1 without axis_depth_radii and grow_when_stalled (two
// bulbous ends), 0.985 / 0.985 with them, 1.000 / 1.000 with the axis taken through the cut
// (OutletParams::axis_above_radii, axis_section_tolerance; the defaults).
TEST(AnatomyFamilies, FlatFlaredAndBulbousEnds) { expect_family(PhantomFamily::flared, 0.98); }

// Not yet at 0.98: every end of this family is one voxel in radius (0.47–0.61 mm on
// 0.47 × 0.47 × 0.7 mm voxels); the misses are planes at the right place turned 30–50° from
// the axis. Measured 0.836 / 0.836 on seed 1 without axis_depth_radii and
// grow_when_stalled, 0.866 / 0.866 with them, 0.925 / 0.925 with the planes moved down
// from the ends where their axis is unclear (OutletParams::apex_clearance_radii), 0.940 /
// 0.940 aligned twice (OutletParams::axis_passes; the defaults).
TEST(AnatomyFamilies, ThinRidgedVesselsFromNoisyLabels) {
  expect_family(PhantomFamily::thin_ridged, 0.90);
}

// The same label as a user may hold it from other tools: marching cubes left raw, or
// smoothed by VTK's Laplacian (which shrinks thin vessels and folds their triangles). Voxel
// steps and folds read as tips and leaning rims; such a rough, uniformly sampled surface
// is searched on a copy smoothed by 5 volume-conserving sweeps and cut as given
// (OutletParams::search_smoothing_*). Measured on seed 1: raw 0.612 / 0.477 searched as
// given, 0.955 / 0.955 on the smoothed copy; Laplacian 20 iterations 0.851 / 0.695, then
// 0.940 / 0.940 (with blunt ends grown over, OutletParams::end_piece_iterations; before
// that, raw 0.582 / 0.459 and Laplacian 0.836 / 0.691 as given).
TEST(AnatomyFamilies, ThinRidgedRawOrLaplacianSmoothedAreSearchedOnASmoothedCopy) {
  FamilySmoothing raw;
  raw.iterations = 0;
  raw.method = SmoothingMethod::none;
  FamilySmoothing laplacian;
  laplacian.iterations = 20;
  laplacian.vtk_laplacian = true;
  OutletParams as_given;
  as_given.search_smoothing_sweeps = 0;
  for (const FamilySmoothing& s : {raw, laplacian}) {
    const FamilyRun run = run_family(PhantomFamily::thin_ridged, 1, false, s);
    EXPECT_GT(run.result.roughness.fold_share, 0.005);
    EXPECT_EQ(run.result.roughness.long_edge_share, 0.0);
    EXPECT_EQ(run.result.search_smoothed_sweeps, 5);
    EXPECT_GE(run.score.sensitivity(), 0.92);
    EXPECT_GE(run.score.precision(), 0.92);
    const FamilyRun before = run_family(PhantomFamily::thin_ridged, 1, false, s, as_given);
    EXPECT_EQ(before.result.search_smoothed_sweeps, 0);
    EXPECT_LE(before.score.sensitivity(), 0.87);
    EXPECT_LE(before.score.precision(), 0.70);
  }
}

// Smoothed as 3D Slicer smooths (windowed sinc, pass band 0.01) the one-voxel vessels
// shrink to a third of an edge and fold; the input crosses itself. A cut there once made
// the capped surface non-manifold, and the crossing test's error then ended the whole run;
// now that cut is tried again and, failing, left out like any other. Seed 1: the search
// finds 60 of its 67 ends (0.896 / 0.882); cut and capped on the surface as given, 55
// outlets match 49 (0.731 / 0.891), 13 cuts failing where the input's triangles fold; with
// the wall within 5 radii of those taken from the smoothed copy
// (OutletParams::search_smoothing_rewall_radii), 10 of them are made: 65 outlets match 57
// (0.851 / 0.877).
TEST(AnatomyFamilies, ThinRidgedSmoothedAsSlicerDoesIsCutWithoutAborting) {
  FamilySmoothing slicer;
  slicer.iterations = 20;
  slicer.method = SmoothingMethod::windowed_sinc;
  slicer.passband = 0.01;
  OutletParams as_given;
  as_given.search_smoothing_rewall_radii = 0;
  const FamilyRun before = run_family(PhantomFamily::thin_ridged, 1, true, slicer, as_given);
  EXPECT_EQ(before.result.rewalled_cuts, 0);
  EXPECT_GE(before.result.capped.rejected.size(), 10u);
  const FamilyRun run = run_family(PhantomFamily::thin_ridged, 1, true, slicer);
  EXPECT_EQ(run.result.search_smoothed_sweeps, 5);
  EXPECT_GE(run.result.rewalled_cuts, 10);
  EXPECT_LE(run.result.capped.rejected.size(), 5u);
  const Topology t = build_topology(run.result.capped.mesh);
  EXPECT_TRUE(is_closed(t));
  EXPECT_TRUE(is_outward(run.result.capped.mesh, t));
  EXPECT_GE(run.score.sensitivity(), 0.82);
  EXPECT_GE(run.score.precision(), 0.85);
}

// Boundary voxels flipped at the end of a one-voxel vessel leave a bump there, which the
// growth may stop on: its plane (0.3–0.7 of the vessel's radius, leaning 40–110°) has no
// tube below it, and its sections below widen to the end's radius. Such a plane moves to
// the end (OutletParams::wider_end_ratio). Seed 8: its ends 11 and 21 are found so, and
// missed without the move (69 ends, 66 matched of 69 found; without it 64 of 69).
TEST(AnatomyFamilies, ThinRidgedPlanesOnABumpMoveToTheEnd) {
  OutletParams off;
  off.wider_end_ratio = 0;
  const FamilyRun without = run_family(PhantomFamily::thin_ridged, 8, false, {}, off);
  const FamilyRun with = run_family(PhantomFamily::thin_ridged, 8, false);
  ASSERT_GT(with.score.found_of_truth.size(), 21u);
  EXPECT_LT(without.score.found_of_truth[11], 0);
  EXPECT_LT(without.score.found_of_truth[21], 0);
  EXPECT_GE(with.score.found_of_truth[11], 0);
  EXPECT_GE(with.score.found_of_truth[21], 0);
  EXPECT_GE(with.score.matched, without.score.matched + 2);
  EXPECT_LE(with.score.found, without.score.found);
}

// Bumps of label noise on a vessel's wall (0.05–0.3 mm on 0.47 mm voxels) are cut by tiny
// triangles and pass the bound in segments of their own cut. On this uniformly sampled,
// smooth surface a tip must be a third of its median edge across
// (OutletParams::min_tip_radius_median_edges). Seed 7: 2 such bumps fewer, no end lost
// (measured 73 found without the bound, 71 with it, 64 matched either way).
TEST(AnatomyFamilies, ThinRidgedBumpsUnderAThirdOfAnEdgeAreNotTips) {
  OutletParams off;
  off.min_tip_radius_median_edges = 0;
  const FamilyRun without = run_family(PhantomFamily::thin_ridged, 7, false, {}, off);
  const FamilyRun with = run_family(PhantomFamily::thin_ridged, 7, false);
  const double bound = 0.3 * with.result.roughness.median_edge;
  EXPECT_GT(bound, 0.0);
  int small = 0;
  for (const Tip& t : without.result.found.tips) small += t.radius < bound;
  EXPECT_GE(small, 2);
  for (const Tip& t : with.result.found.tips) EXPECT_GE(t.radius, bound);
  EXPECT_EQ(with.score.matched, without.score.matched);
  EXPECT_LE(with.score.found, without.score.found - 2);
}

// A thresholded label has specks apart from the tree, and a surface made from it by another
// tool keeps them. thin_ridged seed 1 with 30 islands of 1–20 voxels in its label (a surface
// of 31 components): the islands are left out, and the planes are exactly those of the
// tree's surface alone (its largest component). Kept (min_component_area_share 0), they
// give planes of their own, all false (seed 1: precision 0.526 kept, 0.896 left out; on 25
// seeds 0.530 and 0.905).
TEST(AnatomyFamilies, IslandsOfAThinLabelAreLeftOut) {
  PhantomParams p = family_params(PhantomFamily::thin_ridged, 1);
  p.label_islands = 30;
  const PhantomTree tree = make_phantom_tree(p);
  const TriMesh surf = family_surface(PhantomFamily::thin_ridged, tree, p);
  const Topology topo = build_topology(surf);
  ASSERT_EQ(connected_components(surf, topo).count, 31);
  auto score = [&](const OutletStageResult& r) {
    std::vector<FoundPlane> found;
    for (const CutPlane& c : r.plan.cuts) found.push_back({c.point, c.normal});
    return score_against_truth(family_truth(PhantomFamily::thin_ridged, tree, {}), found);
  };
  OutletStageParams sp;
  sp.tips_only = true;
  const OutletStageResult with = find_and_cap_outlets(surf, sp, "thin_ridged with islands");
  EXPECT_EQ(with.islands.size(), 30u);
  const OutletStageResult alone =
      find_and_cap_outlets(keep_largest_component(surf, topo), sp, "its tree alone");
  ASSERT_EQ(with.plan.cuts.size(), alone.plan.cuts.size());
  for (size_t i = 0; i < alone.plan.cuts.size(); ++i)
    EXPECT_LT((with.plan.cuts[i].point - alone.plan.cuts[i].point).norm(), 1e-12) << "cut " << i;
  OutletStageParams keep = sp;
  keep.find.min_component_area_share = 0;
  const OutletStageResult all = find_and_cap_outlets(surf, keep, "thin_ridged, islands kept");
  const PhantomScore s_with = score(with), s_all = score(all);
  std::printf("[anatomy] thin_ridged seed 1 with 30 islands: precision %.3f left out, %.3f kept\n",
              s_with.precision(), s_all.precision());
  EXPECT_EQ(s_all.matched, s_with.matched);
  EXPECT_GE(s_all.found, s_with.found + 20);
  EXPECT_GE(s_with.precision(), 0.85);  // seed 1's tree alone: 60 of 67
  EXPECT_LT(s_all.precision(), 0.6);
}

TEST(AnatomyFamilies, CoarseDecimatedTubes) { expect_family(PhantomFamily::coarse, 0.98); }

// Not yet at 0.98: a cross-section of a thin vessel crosses 6–10 triangles (the real
// coronary STL), 3–5 vertices around, whose every edge is a crease by the 70° rule, and
// the decimation leaves long straight edges along it. Measured on seed 1: 0.031 / 0.50
// before RefineCoarseParams::coarse_crease_share (those tubes were not refined at all),
// 0.375 / 0.828 with it, 0.844 / 0.982 with long_edge_ratio as well (the long edges split).
// Its root (radius 2, a tube of 14 needles each running the whole 10 mm from the end to
// the first junction) was cut at the junction on 8 of seeds 1–15 until the needles were
// split (RefineCoarseParams::needle_length): the seed's 2-ring spanned the tube. Then
// 54 / 64 ends; 56 since a growth may fall back on its first sphere's disc
// (OutletParams::accept_first_disc): a thin end's 2-ring already spans it; 58 since the
// round vertices of a rejected band are skipped only in its core
// (OutletParams::band_skip_share_umbilic): the band may stop just short of an end; 59
// since a failed growth whose 2-ring ran down the tube is grown again from a smaller start
// (OutletParams::coarse_start_edges); 62 since a vertex holding 60° of angle deficit is a
// seed however flat it is one way (OutletParams::seed_deficit_deg: chisel ends).
TEST(AnatomyFamilies, ExtremelyCoarseDecimatedTubes) {
  const FamilyRun run = run_family(PhantomFamily::coarse_extreme, 1, false);
  EXPECT_GE(run.score.truth, 50);
  EXPECT_GE(run.score.found_of_truth[0], 0) << "the root";
  EXPECT_GE(run.score.sensitivity(), 0.96);
  EXPECT_GE(run.score.precision(), 0.95);
}

// Decimated ends whose growth was accepted, but whose sphere (about 3 radii) had reached the
// junction: the cut plane failed (it did not separate the tip, or two branches lay beyond
// it). Such a seed is grown again from the smaller start (grow_tip_from_coarse_start): on
// seed 2, 63 of its 65 ends are found, 61 without.
TEST(AnatomyFamilies, ExtremelyCoarseEndsWhoseSphereReachedTheJunction) {
  const FamilyRun run = run_family(PhantomFamily::coarse_extreme, 2, false);
  EXPECT_GE(run.score.sensitivity(), 0.96);
  EXPECT_GE(run.score.precision(), 0.98);
}

// Decimated ends that are a flat face of a few triangles, its rim sharper than 45° and its
// corners too curved for the flat-vertex test (OutletParams::small_flat_rim_deg): their
// seeds grew into tube bands past the junction. On seed 15, 65 of its 65 ends are found,
// 63 without.
TEST(AnatomyFamilies, ExtremelyCoarseFlatEndsOfAFewTriangles) {
  const FamilyRun run = run_family(PhantomFamily::coarse_extreme, 15, false);
  EXPECT_GE(run.score.sensitivity(), 0.98);
  EXPECT_GE(run.score.precision(), 0.98);
}

// The same tubes cut and capped: on a tube of 6–12 vertices around a cut leaves wall
// slivers at its rim that the band remesh could not flip while it kept flips within 15°
// (BandRemeshParams::rim_turn_factor). Measured on seed 1: 15 of the 55 cuts left uncut
// without it (40 outlets), 3 with it (52).
TEST(AnatomyFamilies, ExtremelyCoarseTubesAreCutAndCapped) {
  const FamilyRun run = run_family(PhantomFamily::coarse_extreme, 1, true);
  EXPECT_LE(run.result.capped.rejected.size(), 5u);
  EXPECT_GE(run.score.sensitivity(), 0.75);
  EXPECT_GE(run.score.precision(), 0.95);
  expect_capped_well(run);
}

// The trunk of a decimated tree (radius 2, 14 needles around, each split four times) is its
// inlet. Its cut left wall triangles of 4-8 deg at the rim on every try and was left out on
// 20 of the 30 coarse and coarse_extreme trees of seeds 1-15 (coarse seeds 1 and 3 among
// them): the tree had no inlet, and a thin outlet was called one. The decimated wall next
// to that rim is itself as thin (1.3 deg on seed 1), so the cut is now made on its last try,
// held to the input's wall, and said. (Seed 3's trunk is now made one try earlier, its plane
// a radius out: CappingParams::retry_far_shift.)
TEST(AnatomyFamilies, DecimatedTrunksKeepTheirInlet) {
  for (const uint32_t seed : {1u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const FamilyRun run = run_family(PhantomFamily::coarse, seed, true);
    const CappedSurface& c = run.result.capped;
    EXPECT_TRUE(c.rejected.empty());
    const auto inlet = std::find_if(c.outlets.begin(), c.outlets.end(),
                                    [](const OutletInfo& o) { return o.role == "inlet"; });
    ASSERT_NE(inlet, c.outlets.end());
    EXPECT_GT(inlet->radius, 1.5);  // the trunk (radius 2), not a leaf (under 1)
    if (seed == 1u) {
      ASSERT_FALSE(c.held_to_input.empty());
      EXPECT_NE(c.held_to_input[0].find("made although"), std::string::npos);
    }
    expect_capped_well(run);
  }
}

// Seeds 5 and 7 cut and capped: a band remeshed next to a rim reached through a nearby wall
// (3 and 4 crossing pairs in the written surface, which the volume stage then refused) while
// the crossing test looked only at the caps and the triangles touching a rim. Now every
// triangle the truncation made or moved is tested, and such a cut is tried again or left
// out. Seed 5 left 6 cuts out, 5 of them a sibling's whose loop shared triangles with the
// other's next to their junction, until a retry moved such a plane a radius out
// (CappingParams::retry_shifts): now 2, and 0 on seed 7. With the mean of two axes
// (OutletParams::axis_ball_radii) seed 5 leaves 4 (3 of them such siblings), though the
// family leaves 11 cuts uncut on seeds 1-7 with it and without it.
TEST(AnatomyFamilies, ExtremelyCoarseBandsCrossNoNearbyWall) {
  for (const uint32_t seed : {5u, 7u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const FamilyRun run = run_family(PhantomFamily::coarse_extreme, seed, true);
    EXPECT_LE(run.result.capped.rejected.size(), 4u);
    expect_capped_well(run);
  }
}

TEST(AnatomyFamilies, OpenEndsAreCutAndCapped) {
  const FamilyRun run = run_family(PhantomFamily::flared_open, 1, true);
  EXPECT_GE(run.score.truth, 50);
  EXPECT_EQ(static_cast<int>(run.result.open_ends.size()), run.holes);
  EXPECT_GE(run.score.sensitivity(), 0.98);
  EXPECT_GE(run.score.precision(), 0.98);
  expect_capped_well(run);
}

// The same tree in metres, centimetres and millimetres gives the same tips, scaled: a
// smooth one, and a decimated one (its needles, refinement and first-sphere fallbacks).
void expect_units_do_not_matter(PhantomFamily family, uint32_t seed) {
  const PhantomParams p = family_params(family, seed);
  const PhantomTree tree = make_phantom_tree(p);
  const TriMesh mm = family_surface(family, tree, p);
  OutletStageParams sp;
  sp.tips_only = true;
  const OutletStageResult ref = find_and_cap_outlets(mm, sp, "mm");
  ASSERT_GE(ref.plan.cuts.size(), 50u) << phantom_family_name(family);
  const double diag = bounding_box(mm).diagonal();
  for (const double scale : {0.001, 0.1}) {
    TriMesh scaled = mm;
    for (Vec3& x : scaled.points) x *= scale;
    const OutletStageResult r = find_and_cap_outlets(scaled, sp, "scaled");
    ASSERT_EQ(r.plan.cuts.size(), ref.plan.cuts.size()) << "scale " << scale;
    double worst = 0, worst_angle = 0;
    for (size_t k = 0; k < ref.plan.cuts.size(); ++k) {
      worst = std::max(worst, (r.plan.cuts[k].point / scale - ref.plan.cuts[k].point).norm());
      worst_angle = std::max(worst_angle,
                             std::acos(std::min(1.0, r.plan.cuts[k].normal.normalized().dot(
                                                         ref.plan.cuts[k].normal.normalized()))));
      EXPECT_NEAR(r.plan.cuts[k].radius / scale, ref.plan.cuts[k].radius, 1e-6 * diag);
    }
    EXPECT_LE(worst, 1e-6 * diag) << "scale " << scale;
    EXPECT_LE(worst_angle * 180 / M_PI, 1e-4) << "scale " << scale;
    std::printf(
        "[anatomy] units: scale %g gives the same %zu tips (largest offset %.2e of the box, "
        "normals %.2e deg)\n",
        scale, r.plan.cuts.size(), worst / diag, worst_angle * 180 / M_PI);
  }
}

TEST(AnatomyFamilies, UnitsDoNotMatter) { expect_units_do_not_matter(PhantomFamily::stubs, 2); }

TEST(AnatomyFamilies, UnitsDoNotMatterOnADecimatedTree) {
  expect_units_do_not_matter(PhantomFamily::coarse_extreme, 1);
}

// Vessels leaving a scan's field of view (FamilyView: the image cut across the tree, 0.6 of
// it kept along z): their ends are flat faces on the border, most of them aslant, domed
// and round-rimmed by the smoothing (the stubs family's label, 20 sweeps), as a surface
// from elsewhere has them (the surface stage opens them instead: tests/workflows/
// image_border_test.cpp). Not yet at 0.98:
// the floor is the level measured now (docs/measurements.md, "Vessels leaving the field
// of view"); the pass for faces cut aslant (OutletParams::oblique_flat_end_deg) must find
// more of them than the finder without it, the faces kept as last resorts where no
// orthogonal cut fits (OutletParams::border_face_share) more than without those, and the
// other ends must stay found.
TEST(AnatomyFamilies, VesselsLeavingTheFieldOfView) {
  FamilyView view;
  view.axis = 2;
  view.keep = 0.6;
  OutletParams without, no_faces;
  without.oblique_flat_end_deg = 0;
  no_faces.border_face_share = 0;
  FamilySmoothing round;
  round.open_image_border = false;
  int ends = 0, matched = 0, found = 0, border = 0, border_matched = 0, border_without = 0;
  int on_faces = 0, border_no_faces = 0;
  for (uint32_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const FamilyRun run = run_family(PhantomFamily::stubs, seed, false, round, {}, view);
    ends += run.score.truth, matched += run.score.matched, found += run.score.found;
    border += run.border_ends, border_matched += run.border_matched;
    on_faces += run.score.matched_on_opening;
    border_without +=
        run_family(PhantomFamily::stubs, seed, false, round, without, view).border_matched;
    border_no_faces +=
        run_family(PhantomFamily::stubs, seed, false, round, no_faces, view).border_matched;
  }
  std::printf(
      "[anatomy] field of view: %d ends (%d on the border), %d found, %d matched; "
      "border ends %d matched (%d in their faces only), %d without the pass for faces cut "
      "aslant, %d without the faces as last resorts\n",
      ends, border, found, matched, border_matched, on_faces, border_without, border_no_faces);
  EXPECT_GE(border, 20);
  EXPECT_GT(border_matched, border_without);
  EXPECT_GT(border_matched, border_no_faces);
  EXPECT_GT(on_faces, 0);
  EXPECT_GE(static_cast<double>(border_matched) / border, 0.75);
  EXPECT_GE(static_cast<double>(matched - border_matched) / (ends - border), 0.95);
  EXPECT_GE(static_cast<double>(matched) / found, 0.9);
}

}  // namespace
}  // namespace arbor
