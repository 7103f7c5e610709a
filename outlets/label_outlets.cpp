#include "outlets/label_outlets.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/geometry.h"

namespace arbor {

std::vector<OutletInfo> order_and_label(TriMesh& capped, const std::vector<int32_t>& cap_labels,
                                        std::optional<Vec3> inlet) {
  const std::string where = "order_and_label";
  if (capped.face_labels.size() != capped.triangles.size())
    throw InvalidInput(where + ": the surface has " + std::to_string(capped.face_labels.size()) +
                       " labels for " + std::to_string(capped.triangles.size()) + " triangles");
  const size_t n = cap_labels.size();
  // Cap index per label: labels are few, so sort (label, k) pairs and binary-search.
  std::vector<std::pair<int32_t, int32_t>> lut(n);
  for (size_t k = 0; k < n; ++k) {
    if (cap_labels[k] == 1)
      throw InvalidInput(where + ": cap " + std::to_string(k) + " has the wall label 1");
    lut[k] = {cap_labels[k], static_cast<int32_t>(k)};
  }
  std::sort(lut.begin(), lut.end());
  for (size_t k = 1; k < n; ++k)
    if (lut[k].first == lut[k - 1].first)
      throw InvalidInput(where + ": caps " + std::to_string(lut[k - 1].second) + " and " +
                         std::to_string(lut[k].second) + " share label " +
                         std::to_string(lut[k].first));
  std::vector<int32_t> cap_of(capped.triangles.size(), -1);
  std::vector<double> area(n, 0.0);
  std::vector<Vec3> moment(n, Vec3::Zero()), normal(n, Vec3::Zero());
  std::vector<int64_t> count(n, 0);
  for (int32_t t = 0; t < capped.num_triangles(); ++t) {
    const int32_t lab = capped.face_labels[t];
    auto it = std::lower_bound(lut.begin(), lut.end(), std::make_pair(lab, INT32_MIN));
    if (it == lut.end() || it->first != lab) continue;
    const int32_t k = it->second;
    cap_of[t] = k;
    const Tri& f = capped.triangles[t];
    const Vec3 n2 = triangle_normal2(capped, t);
    const double a = 0.5 * n2.norm();
    area[k] += a;
    moment[k] += a * (capped.points[f[0]] + capped.points[f[1]] + capped.points[f[2]]) / 3.0;
    normal[k] += n2;
    ++count[k];
  }
  for (size_t k = 0; k < n; ++k)
    if (count[k] == 0)
      throw InvalidInput(where + ": no triangle has cap label " + std::to_string(cap_labels[k]));
  // Perimeter: cap edges without a twin inside the same cap, counted by sorting the
  // directed edges of cap triangles (a border edge of a cap appears once).
  std::vector<double> perimeter(n, 0.0);
  {
    struct E {
      int32_t a, b, k;
    };
    std::vector<E> edges;
    for (int32_t t = 0; t < capped.num_triangles(); ++t) {
      if (cap_of[t] < 0) continue;
      const Tri& f = capped.triangles[t];
      for (int i = 0; i < 3; ++i) edges.push_back({f[i], f[(i + 1) % 3], cap_of[t]});
    }
    auto key = [](const E& e) {
      return std::make_tuple(e.k, std::min(e.a, e.b), std::max(e.a, e.b));
    };
    std::sort(edges.begin(), edges.end(), [&](const E& x, const E& y) { return key(x) < key(y); });
    for (size_t i = 0; i < edges.size();) {
      size_t j = i + 1;
      while (j < edges.size() && key(edges[j]) == key(edges[i])) ++j;
      if (j - i == 1)
        perimeter[edges[i].k] += (capped.points[edges[i].a] - capped.points[edges[i].b]).norm();
      i = j;
    }
  }
  const double quantum = 1e-6 * std::max(bounding_box(capped).diagonal(), 1e-300);
  double amax = 0.0;
  for (double a : area) amax = std::max(amax, a);
  std::vector<OutletInfo> info(n);
  std::vector<std::array<int64_t, 3>> ckey(n);
  for (size_t k = 0; k < n; ++k) {
    OutletInfo& o = info[k];
    o.area = area[k];
    o.center = moment[k] / area[k];
    o.normal = normal[k].normalized();
    o.radius = std::sqrt(area[k] / M_PI);
    o.perimeter = perimeter[k];
    for (int i = 0; i < 3; ++i) ckey[k][i] = std::llround(o.center[i] / quantum);
  }
  std::vector<int32_t> order(n);
  for (size_t k = 0; k < n; ++k) order[k] = static_cast<int32_t>(k);
  // Quantised keys keep the order a strict weak ordering and immune to rounding noise.
  std::vector<int64_t> akey(n);
  for (size_t k = 0; k < n; ++k) akey[k] = std::llround(area[k] / (1e-9 * amax));
  std::sort(order.begin(), order.end(), [&](int32_t x, int32_t y) {
    if (akey[x] != akey[y]) return akey[x] > akey[y];
    return ckey[x] < ckey[y];
  });
  std::vector<int32_t> new_id(n);
  for (size_t r = 0; r < n; ++r) new_id[order[r]] = static_cast<int32_t>(r) + 2;
  for (int32_t t = 0; t < capped.num_triangles(); ++t)
    capped.face_labels[t] = cap_of[t] >= 0 ? new_id[cap_of[t]] : 1;
  std::vector<OutletInfo> out(n);
  for (size_t k = 0; k < n; ++k) {
    info[k].id = new_id[k];
    info[k].role = "outlet";
    out[new_id[k] - 2] = info[k];
  }
  if (n > 0) {
    size_t in = 0;
    if (inlet) {
      double best = 1e300;
      for (size_t r = 0; r < n; ++r) {
        const double dist = (out[r].center - *inlet).norm();
        if (dist < best) best = dist, in = r;
      }
    }
    out[in].role = "inlet";
  }
  return out;
}

}  // namespace arbor
