// The shared VMTK aorta (ARBOR_DATA_DIR/vmtk-aorta; skipped when absent) decimated as coarse
// as the coronary STL of issue 11 and coarser: real anatomy through the coarse path
// (refinement, the decimated ends' seeds and starts), not a phantom made for it. Its ends
// are wide and round: arbormesh before those rules (93fcf3e) also cut three on such decimations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "aorta_openings.h"
#include "checks/self_intersection.h"
#include "core/log.h"
#include "core/orientation.h"
#include "core/topology.h"
#include "outlets/outlet_stage.h"
#include "surface/decimate.h"
#include "surface/mesh_io.h"

namespace arbor {
namespace {

using test::Opening;
using test::read_openings;

// Decimated to 10 %, 2 % and 1 % of its 12,932 triangles (1,292, 258 and 128: the iliacs then
// have 5–8 vertices around), the aorta is cut and capped at its three ends. Measured against
// the openings of the clipped version: at 10 % each outlet 0.7–1.8 radii inside its opening
// (the closed surface's rounded ends lie beyond the clip planes; 1.8 is a plane moved down
// from its end where its axis was unclear, OutletParams::apex_clearance_radii);
// coarser, the rounded ends' tubes are shorter and the cuts lie deeper, up to 2.6 radii at
// 2 % and 3.8 at 1 %, within 1.3 radii of the opening's axis, normals 6–21° off it.
TEST(RealCoarse, DecimatedAortaKeepsItsThreeOutlets) {
  const std::string dir = std::string(ARBOR_DATA_DIR) + "/vmtk-aorta";
  if (!std::filesystem::exists(dir + "/aorta-surface.vtp"))
    GTEST_SKIP() << "no real data at " << dir << " (../shared/data is absent)";
  set_verbosity(Verbosity::quiet);
  const TriMesh full = read_surface(dir + "/aorta-surface.vtp");
  const std::vector<Opening> open = read_openings(dir + "/groundtruth_openings_from_open-ends.csv");
  ASSERT_EQ(open.size(), 3u);
  for (const auto& [reduction, deepest] : {std::pair{0.9, 2.0}, {0.98, 3.0}, {0.99, 4.5}}) {
    const TriMesh coarse = decimate_surface(full, reduction);
    SCOPED_TRACE(std::to_string(coarse.num_triangles()) + " triangles");
    const OutletStageResult r = find_and_cap_outlets(coarse, {}, "decimated aorta");
    const TriMesh& m = r.capped.mesh;
    ASSERT_EQ(r.capped.outlets.size(), 3u);
    EXPECT_TRUE(r.capped.rejected.empty());
    const Topology t = build_topology(m);
    EXPECT_TRUE(is_closed(t));
    EXPECT_TRUE(is_outward(m, t));
    EXPECT_FALSE(find_self_intersection(m).found);
    std::vector<char> used(open.size(), 0);
    for (const OutletInfo& o : r.capped.outlets) {
      int best = -1;
      double best_d = 1e300;
      for (size_t k = 0; k < open.size(); ++k) {
        const double d = (o.center - open[k].center).norm() / open[k].radius;
        if (d < best_d) best_d = d, best = static_cast<int>(k);
      }
      const Opening& q = open[best];
      const double along = q.normal.dot(o.center - q.center) / q.radius;  // < 0: inside
      const double across = std::sqrt(std::max(0.0, best_d * best_d - along * along));
      const double ang = std::acos(std::clamp(o.normal.dot(q.normal), -1.0, 1.0)) * 180 / M_PI;
      std::printf(
          "[decimated aorta] %d triangles: outlet %d at opening %d, %.2f radii along its "
          "axis, %.2f across, normal %.1f deg off, radius %.2f (opening %.2f)\n",
          coarse.num_triangles(), o.id, best, along, across, ang, o.radius, q.radius);
      EXPECT_FALSE(used[best]) << "two outlets at opening " << best;
      used[best] = 1;
      EXPECT_GT(along, -deepest);
      EXPECT_LT(along, 0.5);
      EXPECT_LT(across, 1.5);
      EXPECT_LT(ang, 25.0);
      EXPECT_NEAR(o.radius, q.radius, 0.15 * q.radius);
    }
  }
}

}  // namespace
}  // namespace arbor
