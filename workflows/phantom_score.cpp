#include "workflows/phantom_score.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace arbor {

PhantomScore score_against_truth(const std::vector<PhantomTip>& truth,
                                 const std::vector<FoundPlane>& found, double scale,
                                 double radius_factor, double max_angle_deg) {
  PhantomScore s;
  s.truth = static_cast<int32_t>(truth.size());
  s.found = static_cast<int32_t>(found.size());
  s.truth_of_found.assign(found.size(), -1);
  s.found_of_truth.assign(truth.size(), -1);
  const double cos_max = std::cos(max_angle_deg * M_PI / 180.0);
  std::vector<std::tuple<double, int32_t, int32_t>> pairs;  // (distance from the end, found, truth)
  for (size_t t = 0; t < truth.size(); ++t) {
    const PhantomTip& tip = truth[t];
    const Vec3 base = scale * tip.base, end = scale * tip.end;
    const Vec3 ax = end - base;
    const double len2 = ax.squaredNorm();
    const double r = scale * tip.radius * radius_factor;
    for (size_t f = 0; f < found.size(); ++f) {
      const Vec3 d = found[f].point - base;
      const double u = len2 > 0 ? d.dot(ax) / len2 : 0.0;
      if (u < -0.1 || u > 1.05) continue;
      if ((d - u * ax).norm() > r) continue;
      if (found[f].normal.normalized().dot(tip.axis) < cos_max) continue;
      pairs.emplace_back((found[f].point - end).norm(), static_cast<int32_t>(f), static_cast<int32_t>(t));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [dist, f, t] : pairs) {
    if (s.truth_of_found[f] >= 0 || s.found_of_truth[t] >= 0) continue;
    s.truth_of_found[f] = t;
    s.found_of_truth[t] = f;
    ++s.matched;
  }
  return s;
}

}  // namespace arbor
