// Aneurysms: a saccular bulge on a vessel's side or at a bifurcation's apex is wall, the
// very thing a CFD study of a cerebral tree simulates, and never an outlet
// (outlets/aneurysm_dome.h). The growing sphere meets a dome in a circle as it meets a
// tube: on the side of a vessel, from a label, a dome was cut at its equator.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "outlets/outlet_stage.h"
#include "phantoms/phantom.h"
#include "phantoms/phantom_score.h"
#include "surface/extract.h"
#include "workflows/phantom_families.h"

namespace arbor {
namespace {

// A saccular aneurysm on segment 0 of `tree`: a neck of radius `neck` from `base` (on the
// parent's axis) out along `dir` to 0.3 beyond the parent's wall (`parent_radius`), widening
// into a dome of radius `dome` whose centre lies 0.8 dome radii beyond the neck.
void add_aneurysm(PhantomTree& tree, const Vec3& base, const Vec3& dir, double parent_radius,
                  double neck, double dome) {
  PhantomSegment s;
  const Vec3 d = dir.normalized();
  const Vec3 neck_end = base + (parent_radius + 0.3) * d;
  s.axis = {base, neck_end, neck_end + 0.8 * dome * d};
  s.radii = {neck, neck, dome};
  s.radius_start = neck;
  s.radius_end = dome;
  s.parent = 0;
  s.generation = 1;
  tree.segments.push_back(s);
}

// The outlets found on the tree's surface (marching cubes of its distance, or of its label
// smoothed as `run` smooths it), scored against the tree's own ends.
PhantomScore outlets_on(const PhantomTree& tree, bool label, const std::string& name,
                        const OutletParams& find = {}) {
  const TriMesh surf =
      label ? family_surface(PhantomFamily::stubs, tree, family_params(PhantomFamily::stubs, 1))
            : extract_isosurface(signed_distance_field(tree, phantom_geometry(tree, 0.125)), 0.0);
  OutletStageParams sp;
  sp.find = find;
  sp.tips_only = true;
  const OutletStageResult r = find_and_cap_outlets(surf, sp, name);
  std::vector<FoundPlane> found;
  for (const CutPlane& c : r.plan.cuts) found.push_back({c.point, c.normal});
  const PhantomScore s = score_against_truth(tree.tips, found);
  std::printf("[aneurysm] %s: %d outlets, %d of %d ends matched\n", name.c_str(), s.found,
              s.matched, s.truth);
  return s;
}

// Domes 1–3 times the parent's radius on necks 0.5–1 of it (dome over neck 1.5–6), each
// from the exact distance and from a label.
struct Shape {
  double dome, neck;
};
const Shape kShapes[] = {{1.0, 0.5}, {1.5, 0.5}, {1.5, 1.0}, {2.0, 0.8}, {3.0, 0.8}};

// The Y with a dome at its bifurcation (terminal) or on its trunk's side, leaning 17
// degrees towards the trunk's end; `name` receives the case's name.
PhantomTree y_with_dome(bool terminal, const Shape& a, bool label, std::string* name) {
  PhantomTree tree = make_y_bifurcation(1.0, 35.0);
  if (terminal)
    add_aneurysm(tree, Vec3(0, 0, -7), Vec3(0, 0, -1), 1.0, a.neck, a.dome);
  else
    add_aneurysm(tree, Vec3(0, 0, -3.5), Vec3(1, 0, 0.3), 1.0, a.neck, a.dome);
  char text[96];
  std::snprintf(text, sizeof text, "%s dome %.1f on neck %.1f, %s",
                terminal ? "terminal" : "sidewall", a.dome, a.neck, label ? "label" : "distance");
  *name = text;
  return tree;
}

TEST(Aneurysms, DomesAtABifurcationAreWall) {
  for (const Shape& a : kShapes)
    for (bool label : {false, true}) {
      std::string name;
      const PhantomTree tree = y_with_dome(true, a, label, &name);
      const PhantomScore s = outlets_on(tree, label, name);
      EXPECT_EQ(s.found, 3) << name;
      EXPECT_EQ(s.matched, 3) << name;
    }
}

// From a label, every dome on the trunk's side was cut at its equator before the dome rule,
// and from the distance the dome 1.5 on its neck 1.0; without the rule (dome_neck_ratio 0)
// they are again.
TEST(Aneurysms, DomesOnAVesselsSideAreWall) {
  OutletParams off;
  off.dome_neck_ratio = 0;
  int cut_without = 0;
  for (const Shape& a : kShapes)
    for (bool label : {false, true}) {
      std::string name;
      const PhantomTree tree = y_with_dome(false, a, label, &name);
      const PhantomScore s = outlets_on(tree, label, name);
      EXPECT_EQ(s.found, 3) << name;
      EXPECT_EQ(s.matched, 3) << name;
      const PhantomScore w = outlets_on(tree, label, name + ", no dome rule", off);
      EXPECT_EQ(w.matched, 3) << name;
      cut_without += w.found - 3;
    }
  EXPECT_GE(cut_without, 6);
}

}  // namespace
}  // namespace arbor
