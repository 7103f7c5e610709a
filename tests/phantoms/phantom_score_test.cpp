// Scoring found planes against a phantom's truth (phantoms/phantom_score.h): an end on an
// image border also takes a plane in its face, the opening the vessel leaves through.
#include "phantoms/phantom_score.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace arbor;

namespace {

// A vessel of radius 1 leaving the image (the border z = 0, the image above it) 60° aslant
// along +x: its terminal tube from the base (0, 0, 4) to the border at (2.31, 0, 0), its
// face there an ellipse of semi-axes 1 and 2 (equivalent radius √2).
PhantomTip leaving_aslant() {
  PhantomTip t;
  const Vec3 dir = Vec3(std::sin(M_PI / 3), 0, -std::cos(M_PI / 3)).normalized();
  t.base = Vec3(0, 0, 4);
  t.end = t.base + (4 / std::cos(M_PI / 3)) * dir;
  t.axis = dir;
  t.radius = 1;
  t.kind = "border";
  t.flat = true;
  t.path = {t.base, t.end};
  t.opening = t.end;
  t.opening_normal = Vec3(0, 0, -1);
  t.opening_radius = std::sqrt(2.0);
  return t;
}

FoundPlane plane(const Vec3& p, const Vec3& n) { return {p, n.normalized()}; }

}  // namespace

TEST(PhantomScore, APlaneInABorderFaceMatchesItsEnd) {
  const PhantomTip t = leaving_aslant();
  // Just inside the face, in its plane, half a radius off its centre along its long axis.
  const PhantomScore s =
      score_against_truth({t}, {plane(t.end + Vec3(0.5, 0, 0.1), Vec3(0, 0, -1))});
  EXPECT_EQ(s.matched, 1);
  EXPECT_EQ(s.matched_on_opening, 1);
  EXPECT_EQ(s.truth_on_opening[0], 1);
}

TEST(PhantomScore, APlaneOrthogonalToTheTubeMatchesAsBefore) {
  const PhantomTip t = leaving_aslant();
  const PhantomScore s = score_against_truth({t}, {plane(t.end - 2.0 * t.axis, t.axis)});
  EXPECT_EQ(s.matched, 1);
  EXPECT_EQ(s.matched_on_opening, 0);
}

TEST(PhantomScore, PlanesBesideTheFaceOrTiltedDoNotMatch) {
  const PhantomTip t = leaving_aslant();
  // Tilted 15° from the border's plane (and 45° off the tube: neither rule).
  const Vec3 tilted(std::sin(M_PI / 12), 0, -std::cos(M_PI / 12));
  EXPECT_EQ(score_against_truth({t}, {plane(t.end + Vec3(0, 0, 0.1), tilted)}).matched, 0);
  // In the border's plane, 1.5 opening radii off the face's centre.
  EXPECT_EQ(
      score_against_truth({t}, {plane(t.end + Vec3(0, 1.5 * std::sqrt(2.0), 0.1), Vec3(0, 0, -1))})
          .matched,
      0);
  // The same end without its opening (a round end's truth): the plane in the face is 60°
  // off the tube, so it matches nothing.
  PhantomTip round = t;
  round.opening_radius = 0;
  EXPECT_EQ(
      score_against_truth({round}, {plane(t.end + Vec3(0.5, 0, 0.1), Vec3(0, 0, -1))}).matched, 0);
}

TEST(PhantomScore, OnePlanePerEnd) {
  // Two planes in one face: one matches, the other is a false plane.
  const PhantomTip t = leaving_aslant();
  const PhantomScore s =
      score_against_truth({t}, {plane(t.end + Vec3(0.2, 0, 0.1), Vec3(0, 0, -1)),
                                plane(t.end + Vec3(-0.4, 0, 0.1), Vec3(0, 0, -1))});
  EXPECT_EQ(s.matched, 1);
  EXPECT_EQ(s.truth_of_found[0], 0);  // the nearer the end
  EXPECT_EQ(s.truth_of_found[1], -1);
}
