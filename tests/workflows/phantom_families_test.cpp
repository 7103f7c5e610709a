// The phantom families of issue 11 (workflows/phantom_families.h): each preset gives at
// least 50 ends of its kind, and its surface is what the header says.
#include "workflows/phantom_families.h"

#include <gtest/gtest.h>

#include <map>

#include "core/boundary_loops.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "core/topology.h"

using namespace arbor;

namespace {

bool of_kind(PhantomFamily f, const PhantomTip& t) {
  switch (f) {
    case PhantomFamily::stubs:
      return t.kind == "stub" || t.kind == "tapered_stub";
    case PhantomFamily::flared:
    case PhantomFamily::flared_open:
      return t.flat;
    default:
      return true;  // thin and coarse: every end
  }
}

}  // namespace

TEST(PhantomFamilies, EveryPresetHasFiftyEndsOfItsKind) {
  for (PhantomFamily f : {PhantomFamily::stubs, PhantomFamily::flared, PhantomFamily::thin_ridged,
                          PhantomFamily::coarse}) {
    for (uint32_t seed = 1; seed <= 3; ++seed) {
      Stopwatch sw;
      const PhantomParams p = family_params(f, seed);
      const PhantomTree t = make_phantom_tree(p);
      int n = 0;
      std::map<std::string, int> kinds;
      double rmin = 1e300;
      for (const PhantomTip& tip : t.tips)
        n += of_kind(f, tip), ++kinds[tip.kind], rmin = std::min(rmin, tip.radius);
      std::printf("  %s(%u): %zu tips, %d of the kind, smallest end %.2f voxels, tree in %.3f s\n",
                  phantom_family_name(f).c_str(), seed, t.tips.size(), n,
                  rmin / phantom_spacing(p).minCoeff(), sw.seconds());
      EXPECT_GE(n, 50) << phantom_family_name(f) << " seed " << seed;
      if (f == PhantomFamily::thin_ridged) {
        EXPECT_GE(rmin / phantom_spacing(p).minCoeff(), 0.99);  // ends of 1–3 voxels
        EXPECT_EQ(phantom_spacing(p), Eigen::Vector3d(0.47, 0.47, 0.7));
      } else if (f == PhantomFamily::coarse) {
        EXPECT_GE(rmin / phantom_spacing(p).minCoeff(),
                  1.25);  // 0.32 mm voxels: ends of 1.3+ voxels
      } else {
        EXPECT_GE(rmin / phantom_spacing(p).minCoeff(), 2.0);
      }
    }
  }
  EXPECT_EQ(parse_phantom_family("thin_ridged"), PhantomFamily::thin_ridged);
  EXPECT_EQ(phantom_family_name(parse_phantom_family("flared_open")), "flared_open");
  EXPECT_THROW(parse_phantom_family("round"), InvalidInput);
}

TEST(PhantomFamilies, ThinRidgedSurfaceIsOneClosedTree) {
  const PhantomParams p = thin_ridged_family(1);
  const PhantomTree t = make_phantom_tree(p);
  Stopwatch sw;
  const TriMesh s = family_surface(PhantomFamily::thin_ridged, t, p);
  const MeshReport r = check_mesh(s, "thin_ridged");
  std::printf("  thin_ridged(1): %d triangles in %.2f s\n", r.triangles, sw.seconds());
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.euler, 2);
  EXPECT_GT(r.triangles, 30000);
}

// Seed 5's flared tree opened at the default depth left a rim touching itself at a vertex
// snapped onto its cut plane (a bow-tie; family_surface threw): now every end is opened at
// another depth instead (0.75 × for this seed), one border loop per flat end, each
// opening's truth on its rim's plane.
TEST(PhantomFamilies, OpenEndsOfSeedFiveAreOneLoopEach) {
  const PhantomParams p = family_params(PhantomFamily::flared_open, 5);
  const PhantomTree t = make_phantom_tree(p);
  std::vector<PhantomTip> openings;
  const TriMesh s = family_surface(PhantomFamily::flared_open, t, p, &openings);
  const Topology topo = build_topology(s);  // throws on a bow-tie
  const auto loops = boundary_loops(s, topo);
  int flat = 0;
  for (const PhantomTip& tip : t.tips) flat += tip.flat;
  EXPECT_EQ(static_cast<int>(loops.size()), flat);
  ASSERT_EQ(static_cast<int>(openings.size()), flat);
  for (const auto& loop : loops) {
    // Every rim vertex lies on the plane of one opening.
    double best = 1e300;
    for (const PhantomTip& o : openings) {
      double worst = 0;
      for (int32_t v : loop) worst = std::max(worst, std::abs((s.points[v] - o.end).dot(o.axis)));
      best = std::min(best, worst);
    }
    EXPECT_LT(best, 1e-9);
  }
}

// The open family's truth is its holes and the ends left closed: seed 4's flared tree has two
// round ends among its 65, which open_flat_ends leaves as they are (and the finder finds).
TEST(PhantomFamilies, OpenFamilyTruthKeepsTheEndsLeftClosed) {
  const PhantomParams p = family_params(PhantomFamily::flared_open, 4);
  const PhantomTree t = make_phantom_tree(p);
  std::vector<PhantomTip> openings;
  family_surface(PhantomFamily::flared_open, t, p, &openings);
  const std::vector<PhantomTip> truth = family_truth(PhantomFamily::flared_open, t, openings);
  int round = 0;
  for (const PhantomTip& tip : t.tips) round += !tip.flat;
  EXPECT_EQ(round, 2);
  ASSERT_EQ(truth.size(), openings.size() + 2);
  EXPECT_EQ(truth.size(), t.tips.size());
  for (size_t i = 0; i < openings.size(); ++i) EXPECT_EQ(truth[i].end, openings[i].end);
  for (size_t i = openings.size(); i < truth.size(); ++i) EXPECT_FALSE(truth[i].flat);
  // The other families: the tree's tips.
  EXPECT_EQ(family_truth(PhantomFamily::flared, t, {}).size(), t.tips.size());
}

// Builds every family's surface for seed 1 and prints the figures of the header's table
// (about a minute; run by hand: phantom_tests --gtest_also_run_disabled_tests
// --gtest_filter=*PrintFamilyFigures).
TEST(PhantomFamilies, DISABLED_PrintFamilyFigures) {
  for (PhantomFamily f : {PhantomFamily::stubs, PhantomFamily::flared, PhantomFamily::flared_open,
                          PhantomFamily::thin_ridged, PhantomFamily::coarse}) {
    const PhantomParams p = family_params(f, 1);
    Stopwatch sw;
    const PhantomTree t = make_phantom_tree(p);
    const double t_tree = sw.seconds();
    const ImageGeometry g = phantom_geometry(t, phantom_spacing(p));
    sw.restart();
    const TriMesh s = family_surface(f, t, p);
    const double t_surface = sw.seconds();
    const MeshReport r = check_mesh(s, phantom_family_name(f));
    int n = 0;
    for (const PhantomTip& tip : t.tips) n += of_kind(f, tip);
    std::printf(
        "  %-11s: %zu tips (%d of the kind), grid %lldx%lldx%lld = %.1f M voxels, %d triangles, "
        "%lld border "
        "loops; tree %.2f s, surface %.2f s\n",
        phantom_family_name(f).c_str(), t.tips.size(), n, (long long)g.size[0],
        (long long)g.size[1], (long long)g.size[2], g.num_voxels() / 1e6, r.triangles,
        (long long)boundary_loops(s, build_topology(s)).size(), t_tree, t_surface);
  }
}
