#include "phantoms/phantom_score.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace arbor {

AxisPlace place_on_tip(const PhantomTip& tip, const Vec3& x, double scale) {
  AxisPlace best;
  if (tip.path.size() < 2) {
    const Vec3 base = scale * tip.base, ax = scale * (tip.end - tip.base);
    const double len2 = ax.squaredNorm();
    best.u = len2 > 0 ? (x - base).dot(ax) / len2 : 0.0;
    best.off = ((x - base) - best.u * ax).norm();
    best.dir = tip.axis;
    return best;
  }
  // Arc length of the closest point of the path to p, and to the base.
  auto closest = [&](const Vec3& p, double* arc, double* dist, Vec3* dir) {
    double s0 = 0, bd = 1e300;
    for (size_t i = 0; i + 1 < tip.path.size(); ++i) {
      const Vec3 a = scale * tip.path[i], b = scale * tip.path[i + 1];
      const Vec3 ab = b - a;
      const double l2 = ab.squaredNorm(), l = std::sqrt(l2);
      const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
      const double d = (p - (a + t * ab)).norm();
      if (d < bd) {
        bd = d;
        *arc = s0 + t * l;
        if (dir && l > 0) *dir = ab / l;
      }
      s0 += l;
    }
    *dist = bd;
    return s0;
  };
  double s_base = 0, s_x = 0, d_base = 0, d_x = 0;
  const double total = closest(scale * tip.base, &s_base, &d_base, nullptr);
  closest(x, &s_x, &d_x, &best.dir);
  const double span = total - s_base;
  best.u = span > 0 ? (s_x - s_base) / span : 0.0;
  best.off = d_x;
  return best;
}

PhantomScore score_against_truth(const std::vector<PhantomTip>& truth,
                                 const std::vector<FoundPlane>& found, double scale,
                                 double radius_factor, double max_angle_deg,
                                 double opening_angle_deg) {
  PhantomScore s;
  s.truth = static_cast<int32_t>(truth.size());
  s.found = static_cast<int32_t>(found.size());
  s.truth_of_found.assign(found.size(), -1);
  s.found_of_truth.assign(truth.size(), -1);
  s.truth_on_opening.assign(truth.size(), 0);
  const double cos_max = std::cos(max_angle_deg * M_PI / 180.0);
  const double cos_opening = std::cos(opening_angle_deg * M_PI / 180.0);
  // (distance from the end, found, truth, on the opening only)
  std::vector<std::tuple<double, int32_t, int32_t, bool>> pairs;
  for (size_t t = 0; t < truth.size(); ++t) {
    const PhantomTip& tip = truth[t];
    const Vec3 end = scale * tip.end;
    const double r = scale * tip.radius * radius_factor;
    for (size_t f = 0; f < found.size(); ++f) {
      const Vec3 n = found[f].normal.normalized();
      // In the border's face: within the opening's radius (or the tube's, if larger) of its
      // centroid, in its plane.
      const bool on_opening =
          tip.opening_radius > 0 && n.dot(tip.opening_normal) >= cos_opening &&
          (found[f].point - scale * tip.opening).norm() <=
              std::max(r, scale * tip.opening_radius * radius_factor);
      bool on_tube = (found[f].point - end).norm() <= (scale * (tip.end - tip.base)).norm() + 2 * r;
      if (on_tube) {
        const AxisPlace at = place_on_tip(tip, found[f].point, scale);
        on_tube = at.u >= -0.1 && at.u <= 1.05 && at.off <= r && n.dot(at.dir) >= cos_max;
      }
      if (on_tube || on_opening)
        pairs.emplace_back((found[f].point - end).norm(), static_cast<int32_t>(f),
                           static_cast<int32_t>(t), !on_tube);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [dist, f, t, opening_only] : pairs) {
    if (s.truth_of_found[f] >= 0 || s.found_of_truth[t] >= 0) continue;
    s.truth_of_found[f] = t;
    s.found_of_truth[t] = f;
    ++s.matched;
    if (opening_only) ++s.matched_on_opening, s.truth_on_opening[t] = 1;
  }
  return s;
}

}  // namespace arbor
