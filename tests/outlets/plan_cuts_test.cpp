// plan_cuts.h: the inlet among the planned cuts (tips only, before anything is cut).
#include "outlets/plan_cuts.h"

#include <gtest/gtest.h>

using namespace arbor;

namespace {

CutPlan three_cuts() {
  CutPlan plan;
  plan.cuts.push_back({Vec3(0, 0, 0), Vec3(0, 0, 1), 1.0});
  plan.cuts.push_back({Vec3(10, 0, 0), Vec3(1, 0, 0), 2.5});
  plan.cuts.push_back({Vec3(0, 10, 0), Vec3(0, 1, 0), 2.5});
  plan.tip_of_cut = {0, 1, 2};
  return plan;
}

}  // namespace

TEST(InletCut, LargestRadiusFirstOnTies) { EXPECT_EQ(inlet_cut(three_cuts(), std::nullopt), 1u); }

TEST(InletCut, NearestTheGivenPoint) {
  EXPECT_EQ(inlet_cut(three_cuts(), Vec3(0.5, 9, 0)), 2u);
  EXPECT_EQ(inlet_cut(three_cuts(), Vec3(0, 0, -3)), 0u);
}

TEST(InletCut, NoCutsGivesZero) { EXPECT_EQ(inlet_cut(CutPlan{}, Vec3(1, 2, 3)), 0u); }
