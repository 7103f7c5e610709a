// Vessel loops: a real cerebral tree holds the circle of Willis, and the label of two
// vessels that touch joins them, so the surface a user holds is not always a tree (genus
// ≥ 1). A loop adds no end and must cost none: a family's tree with bridges between
// sibling branches gives the ends of the tree alone, and no plane on a bridge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "core/boundary_loops.h"
#include "core/topology.h"
#include "outlets/outlet_stage.h"
#include "phantoms/phantom_score.h"
#include "workflows/phantom_families.h"

namespace arbor {
namespace {

// The point at share `t` of a segment's axis, by arc length.
Vec3 point_along(const PhantomSegment& s, double t) {
  double total = 0;
  for (size_t i = 0; i + 1 < s.axis.size(); ++i) total += (s.axis[i + 1] - s.axis[i]).norm();
  double left = t * total;
  for (size_t i = 0; i + 1 < s.axis.size(); ++i) {
    const double l = (s.axis[i + 1] - s.axis[i]).norm();
    if (left <= l && l > 0) return s.axis[i] + (left / l) * (s.axis[i + 1] - s.axis[i]);
    left -= l;
  }
  return s.axis.back();
}

// Bridges between the first `count` pairs of sibling segments that branch again (their
// children keep the leaves' ends apart from the bridge), at 60 % of their length, each
// `thickness` times as thick as the thinner sibling. Returns the number added.
int add_sibling_bridges(PhantomTree& tree, int count, double thickness) {
  std::vector<std::vector<int32_t>> children(tree.segments.size());
  for (size_t i = 1; i < tree.segments.size(); ++i)
    children[tree.segments[i].parent].push_back(static_cast<int32_t>(i));
  int added = 0;
  const size_t n = tree.segments.size();
  for (size_t p = 0; p < n && added < count; ++p) {
    if (children[p].size() != 2) continue;
    const int32_t a = children[p][0], b = children[p][1];
    if (children[a].empty() || children[b].empty()) continue;
    const PhantomSegment& sa = tree.segments[a];
    const PhantomSegment& sb = tree.segments[b];
    PhantomSegment bridge;
    bridge.axis = {point_along(sa, 0.6), point_along(sb, 0.6)};
    const double r = thickness * std::min(std::min(sa.radius_start, sa.radius_end),
                                          std::min(sb.radius_start, sb.radius_end));
    bridge.radius_start = bridge.radius_end = r;
    bridge.parent = a;
    bridge.generation = sa.generation + 1;
    tree.segments.push_back(bridge);
    ++added;
  }
  return added;
}

// Distance from x to the nearest bridge axis (segments from `first` on).
double distance_to_bridges(const PhantomTree& tree, size_t first, const Vec3& x) {
  double best = 1e300;
  for (size_t b = first; b < tree.segments.size(); ++b) {
    const Vec3 a0 = tree.segments[b].axis.front(), a1 = tree.segments[b].axis.back();
    const double t = std::clamp((x - a0).dot(a1 - a0) / (a1 - a0).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (x - (a0 + t * (a1 - a0))).norm());
  }
  return best;
}

struct LoopRun {
  PhantomScore plain, looped;  ///< against the tree's own ends
  int64_t euler_plain = 0, euler_looped = 0, euler_capped = 0;
  bool capped_closed = false;
  double spurious_to_bridge = 1e300;  ///< nearest false plane of the looped tree to a bridge
};

// The family's tree of seed 1 alone and with 4 bridges, cut and capped as `outlets` does.
LoopRun run_with_bridges(PhantomFamily family, double thickness) {
  const PhantomParams p = family_params(family, 1);
  const PhantomTree plain = make_phantom_tree(p);
  PhantomTree looped = plain;
  LoopRun run;
  EXPECT_EQ(add_sibling_bridges(looped, 4, thickness), 4);
  const OutletStageParams sp;
  for (int k = 0; k < 2; ++k) {
    const TriMesh surf = family_surface(family, k ? looped : plain, p);
    (k ? run.euler_looped : run.euler_plain) = euler_characteristic(surf, build_topology(surf));
    const OutletStageResult r = find_and_cap_outlets(surf, sp, k ? "looped" : "plain");
    std::vector<FoundPlane> found;
    for (const OutletInfo& o : r.capped.outlets) found.push_back({o.center, o.normal});
    PhantomScore& score = k ? run.looped : run.plain;
    score = score_against_truth(plain.tips, found);
    std::printf("[loops] %s %s: Euler characteristic %lld, %d ends, %d outlets, %d matched\n",
                phantom_family_name(family).c_str(), k ? "with 4 bridges" : "alone",
                static_cast<long long>(k ? run.euler_looped : run.euler_plain), score.truth,
                score.found, score.matched);
    if (k == 0) continue;
    const Topology t = build_topology(r.capped.mesh);
    run.capped_closed = is_closed(t);
    run.euler_capped = euler_characteristic(r.capped.mesh, t);
    for (size_t f = 0; f < found.size(); ++f)
      if (score.truth_of_found[f] < 0)
        run.spurious_to_bridge =
            std::min(run.spurious_to_bridge,
                     distance_to_bridges(looped, plain.segments.size(), found[f].point));
  }
  // The phantom holds what it claims: χ = 2 for the tree, one handle more per bridge; cut
  // and capped, the surface is closed and keeps them.
  EXPECT_EQ(run.euler_plain, 2);
  EXPECT_EQ(run.euler_looped, 2 - 2 * 4);
  EXPECT_TRUE(run.capped_closed);
  EXPECT_EQ(run.euler_capped, run.euler_looped);
  return run;
}

TEST(VesselLoops, BridgesBetweenBranchesAddNoOutletAndLoseNone) {
  const LoopRun run = run_with_bridges(PhantomFamily::stubs, 0.6);
  EXPECT_GE(run.looped.matched, run.plain.matched - 1);
  EXPECT_LE(run.looped.found, run.plain.found + 1);
  EXPECT_GE(run.looped.sensitivity(), 0.98);
  EXPECT_GE(run.looped.precision(), 0.98);
}

// Loops of thin ridged vessels, as in a cerebral tree: the bridges change the label, and a
// few leaning planes come and go far from them, as islands make them do (the smoothing's
// sweeps run over the whole surface: docs/measurements.md, "Islands"); none of the false
// planes lies near a bridge.
TEST(VesselLoops, BridgesBetweenThinVesselsHoldNoOutlet) {
  const LoopRun run = run_with_bridges(PhantomFamily::thin_ridged, 1.0);
  EXPECT_GE(run.looped.matched, run.plain.matched - 3);
  EXPECT_LE(run.looped.found, run.plain.found + 4);
  EXPECT_GT(run.spurious_to_bridge, 3.0);  // mm: six radii of the thinnest vessels
}

}  // namespace
}  // namespace arbor
