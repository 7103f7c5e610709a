// The public VMTK aorta surface (1 inlet, 2 outlets) against the openings of its clipped
// version (ARBOR_DATA_DIR/vmtk-aorta; skipped when absent).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "aorta_openings.h"
#include "core/log.h"
#include "outlets/find_outlets.h"
#include "surface/mesh_io.h"

namespace arbor {
namespace {

using test::Opening;
using test::read_openings;

TEST(AortaOutlets, ThreeTipsAtTheOpenings) {
  const std::string dir = std::string(ARBOR_DATA_DIR) + "/vmtk-aorta";
  if (!std::filesystem::exists(dir + "/aorta-surface.vtp"))
    GTEST_SKIP() << "no real data at " << dir;
  set_verbosity(Verbosity::quiet);
  const TriMesh m = read_surface(dir + "/aorta-surface.vtp");
  const std::vector<Opening> open = read_openings(dir + "/groundtruth_openings_from_open-ends.csv");
  ASSERT_EQ(open.size(), 3u);
  const OutletResult res = find_outlets(m, build_topology(m));
  ASSERT_EQ(res.tips.size(), 3u);
  std::vector<char> used(open.size(), 0);
  for (const Tip& t : res.tips) {
    int best = -1;
    double best_d = 1e300;
    for (size_t k = 0; k < open.size(); ++k) {
      const double d = (t.center - open[k].center).norm() / open[k].radius;
      if (d < best_d) best_d = d, best = static_cast<int>(k);
    }
    ASSERT_GE(best, 0);
    const double ang =
        std::acos(std::clamp(t.normal.dot(open[best].normal), -1.0, 1.0)) * 180 / M_PI;
    std::printf("[ outlets ] aorta tip at opening %d: %.2f radii away, normal %.1f deg off\n", best,
                best_d, ang);
    EXPECT_LT(best_d, 1.5);
    EXPECT_LT(ang, 25.0);
    EXPECT_FALSE(used[best]) << "two tips at opening " << best;
    used[best] = 1;
  }
}

}  // namespace
}  // namespace arbor
