#include "outlets/outlet_stage.h"

#include <gtest/gtest.h>

#include <cmath>

#include "checks/self_intersection.h"
#include "core/shapes.h"

using namespace arbor;

namespace {

// Appends `b` moved by `offset` to `a`.
void append_moved(TriMesh& a, const TriMesh& b, const Vec3& offset) {
  const int32_t base = a.num_vertices();
  for (const Vec3& x : b.points) a.points.push_back(x + offset);
  for (const Tri& t : b.triangles) a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

bool has_warning(const OutletStageResult& r, const std::string& text) {
  for (const std::string& w : r.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

// The outlet stage with tips only, no error without tips; `as_given`: never on a smoothed
// copy (the capsules of 4 vertices around below have 7.6 % of their edges folded at their
// ends: searched on a smoothed copy, they give the same 6 tips, but the surface itself is
// then not refined, which is what those tests look at).
OutletStageResult tips_only(const TriMesh& m, const std::string& what, bool as_given = false) {
  OutletStageParams p;
  p.tips_only = true;
  p.find.fail_without_tips = false;
  if (as_given) p.find.search_smoothing_sweeps = 0;
  return find_and_cap_outlets(m, p, what);
}

}  // namespace

// Two coarse capsules (4 vertices around, circumradius 1) side by side with their facing
// sides 0.19 apart: rounding their tubes moves the new points on those sides out from 0.71
// to about 0.88, into each other. A third one lies far away. The rounding is dropped only
// near the crossing: the far capsule's tube is still rounded and the surface does not
// cross itself. (Before, the whole surface was refined without rounding, with a warning.)
TEST(OutletStage, RoundingIsDroppedOnlyWhereItWouldCross) {
  const TriMesh capsule = make_capsule(1.0, 8.0, 4);
  TriMesh m = capsule;
  const Vec3 beside = 1.6 * Vec3(std::sqrt(0.5), std::sqrt(0.5), 0.0);  // across a side
  const Vec3 far(20.0, 0.0, 0.0);
  append_moved(m, capsule, beside);
  append_moved(m, capsule, far);
  ASSERT_FALSE(find_self_intersection(m).found);
  const OutletStageResult r = tips_only(m, "three capsules", true);
  EXPECT_GT(r.refined.split_edges, 0);
  EXPECT_FALSE(has_warning(r, "without rounding"));
  EXPECT_FALSE(find_self_intersection(r.searched).found);
  // Distances of the new mid-tube points from their capsule's axis: the far capsule's, and
  // those of the two near capsules within 20° of the middle of the sides facing each other.
  double far_min = 1e300, facing_min = 1e300;
  int far_points = 0, facing_points = 0;
  const Vec3 across = beside.normalized();
  for (int32_t v = m.num_vertices(); v < r.searched.num_vertices(); ++v) {
    const Vec3& x = r.searched.points[v];
    if (x.z() < 2.0 || x.z() > 6.0) continue;
    if (x.x() > 10.0) {
      ++far_points;
      far_min = std::min(far_min, std::hypot(x.x() - far.x(), x.y() - far.y()));
      continue;
    }
    for (const auto& [axis, towards] :
         {std::pair{Vec3::Zero().eval(), across}, std::pair{beside, Vec3(-across)}}) {
      const Vec3 d(x.x() - axis.x(), x.y() - axis.y(), 0.0);
      if (d.norm() <= 1.0 && d.normalized().dot(towards) > 0.94) {
        ++facing_points;
        facing_min = std::min(facing_min, d.norm());
      }
    }
  }
  EXPECT_GE(far_points, 8);
  EXPECT_GT(far_min, 0.8);  // rounded: the square's chords are at 0.707
  EXPECT_GE(facing_points, 4);
  EXPECT_LT(facing_min, 0.75);  // where the rounding would cross, points stay on the chords
}

// A surface that crosses itself already (two capsules overlapping) keeps the rounding of
// its coarse tubes: the crossing is not the rounding's.
TEST(OutletStage, CrossingsOfTheInputDoNotDropTheRounding) {
  const TriMesh capsule = make_capsule(1.0, 8.0, 4);
  TriMesh m = capsule;
  append_moved(m, capsule, Vec3(1.0, 0.0, 0.0));
  ASSERT_TRUE(find_self_intersection(m).found);
  const OutletStageResult r = tips_only(m, "overlapping capsules", true);
  EXPECT_GT(r.refined.split_edges, 0);
  EXPECT_FALSE(has_warning(r, "without rounding"));
}

// A capsule (radius 1, 8 long: area 62.8) with two islands beside it, small capsules of
// area 0.50 (0.8 % of it), and a cavity inside its tube, an inward-facing sphere of radius
// 0.2 (area 0.50): all three are left out, named in one warning, and the capsule gives its
// two tips as it does alone. Kept (share 0), the islands give tips of their own and the
// cavity is reversed to face outward.
TEST(OutletStage, IslandsAndCavitiesAreLeftOut) {
  const TriMesh capsule = make_capsule(1.0, 8.0, 24);
  const TriMesh island = make_capsule(0.1, 0.6, 24);
  TriMesh cavity = make_icosphere(0.2, 2);
  for (Tri& f : cavity.triangles) std::swap(f[1], f[2]);
  TriMesh m = capsule;
  append_moved(m, island, Vec3(5.0, 0.0, 4.0));
  append_moved(m, island, Vec3(-5.0, 2.0, 1.0));
  append_moved(m, cavity, Vec3(0.0, 0.0, 4.0));
  const OutletStageResult alone = tips_only(capsule, "capsule");
  ASSERT_EQ(alone.found.tips.size(), 2u);

  const OutletStageResult r = tips_only(m, "capsule with islands");
  ASSERT_EQ(r.islands.size(), 3u);
  for (const ComponentSize& s : r.islands) EXPECT_LT(s.area, 0.01 * 62.8);
  EXPECT_TRUE(has_warning(r, "3 of its 4 components left out"));
  EXPECT_EQ(r.flipped_components, 0);
  EXPECT_EQ(r.searched.num_triangles(), alone.searched.num_triangles());
  ASSERT_EQ(r.found.tips.size(), 2u);
  for (size_t i = 0; i < 2; ++i)
    EXPECT_LT((r.found.tips[i].center - alone.found.tips[i].center).norm(), 1e-9);

  OutletStageParams keep;
  keep.tips_only = true;
  keep.find.fail_without_tips = false;
  keep.find.min_component_area_share = 0;
  const OutletStageResult all = find_and_cap_outlets(m, keep, "all components");
  EXPECT_TRUE(all.islands.empty());
  EXPECT_EQ(all.flipped_components, 1);
  EXPECT_GE(all.found.tips.size(), 4u);
}
