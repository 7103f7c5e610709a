// Shared by the capping tests: the outlet step run again on its own output recognises
// every cap, cuts nothing, and gives the same outlets.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "core/geometry.h"
#include "outlets/outlet_stage.h"

namespace arbor::test {

/// Runs find_and_cap_outlets on `first.mesh`: no cut, the same ids, centres (to 1e-9 of
/// the bounding box) and areas (1e-9 relative), the same triangles. Returns the rerun.
/// `p`: the stage's parameters as the first run used them (a first run through
/// find_outlets alone did not refine coarse tubes: p.find.refine_coarse_deg = 0).
inline OutletStageResult expect_rerun_unchanged(const CappedSurface& first, const std::string& name,
                                                const OutletStageParams& p = {}) {
  const OutletStageResult again = find_and_cap_outlets(first.mesh, p, name + " (rerun)");
  EXPECT_TRUE(again.plan.cuts.empty())
      << name << ": the rerun would cut " << again.plan.cuts.size() << " tips again";
  EXPECT_TRUE(again.open_ends.empty()) << name;
  EXPECT_EQ(again.caps_of_input, static_cast<int32_t>(first.outlets.size())) << name;
  EXPECT_EQ(again.capped.outlets.size(), first.outlets.size()) << name;
  const double q = 1e-9 * bounding_box(first.mesh).diagonal();
  for (size_t i = 0; i < std::min(again.capped.outlets.size(), first.outlets.size()); ++i) {
    const OutletInfo &a = again.capped.outlets[i], &b = first.outlets[i];
    EXPECT_EQ(a.id, b.id) << name;
    EXPECT_EQ(a.role, b.role) << name;
    EXPECT_LE((a.center - b.center).norm(), q) << name << " outlet " << b.id;
    EXPECT_NEAR(a.area, b.area, 1e-9 * b.area) << name << " outlet " << b.id;
  }
  EXPECT_EQ(again.capped.mesh.triangles, first.mesh.triangles) << name;
  std::printf("[%s] rerun: %zu tips found, %d of them at caps, %zu cut; %zu outlets\n",
              name.c_str(), again.found.tips.size(), again.plan.tips_at_caps,
              again.plan.cuts.size(), again.capped.outlets.size());
  return again;
}

}  // namespace arbor::test
