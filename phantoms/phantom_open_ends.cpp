#include "phantoms/phantom_open_ends.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/boundary_loops.h"
#include "core/errors.h"
#include "core/mesh_check.h"
#include "core/select.h"
#include "core/topology.h"

namespace arbor {
namespace {

std::string where(size_t k, const Vec3& c) {
  std::ostringstream os;
  os << "open_flat_ends: flat tip " << k << " at (" << c.x() << ", " << c.y() << ", " << c.z()
     << ")";
  return os.str();
}

Vec3 perpendicular(const Vec3& v) {
  const Vec3 t = std::abs(v.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (t - v * v.dot(t)).normalized();
}

// The tree's radius in the plane through q orthogonal to n (bisection on its signed
// distance along one direction of the plane, to round-off).
double section_radius(const PhantomTree& tree, const Vec3& q, const Vec3& n, double guess) {
  const Vec3 e = perpendicular(n);
  double lo = 0.0, hi = 3.0 * guess;
  if (!(tree.signed_distance(q) < 0.0)) return 0.0;
  while (tree.signed_distance(q + hi * e) < 0.0) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tree.signed_distance(q + mid * e) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TriMesh open_flat_ends(const TriMesh& surface, const PhantomTree& tree, const OpenEndsParams& p,
                       std::vector<PhantomTip>* openings) {
  if (!(p.cut_depth >= 0) || !std::isfinite(p.cut_depth))
    throw InvalidInput("open_flat_ends: cut_depth must be ≥ 0");
  if (!(p.max_normal_angle_deg > 0 && p.max_normal_angle_deg < 90))
    throw InvalidInput("open_flat_ends: max_normal_angle_deg must be in (0, 90)");
  if (!(p.reach >= 1)) throw InvalidInput("open_flat_ends: reach must be ≥ 1");
  if (!(p.depth_scale > 0) || !std::isfinite(p.depth_scale))
    throw InvalidInput("open_flat_ends: depth_scale must be > 0");
  const Topology topo = require_closed_manifold(surface, "open_flat_ends");
  if (openings) openings->clear();
  const int32_t T = surface.num_triangles();
  double edge = 0;
  {
    std::vector<double> len;
    len.reserve(static_cast<size_t>(T));
    for (const Tri& t : surface.triangles)
      len.push_back((surface.points[t[0]] - surface.points[t[1]]).norm());
    std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
    edge = len[len.size() / 2];
  }
  const double snap = 0.05 * edge;
  const double cos_max = std::cos(p.max_normal_angle_deg * 3.14159265358979323846 / 180.0);

  TriMesh out = surface;  // points move (snapping) and grow; triangles are rebuilt below
  std::vector<char> dead(T, 0);
  std::vector<Tri> added;
  std::vector<int32_t> added_label;
  auto centroid = [&](int32_t t) {
    const Tri& v = surface.triangles[t];
    return Vec3((out.points[v[0]] + out.points[v[1]] + out.points[v[2]]) / 3.0);
  };
  int32_t opened = 0;
  std::vector<std::pair<Vec3, Vec3>> planes;  // (point, normal) of each opened end's cut
  std::vector<int32_t> region, stack;
  std::vector<char> in_region(T, 0);
  for (size_t k = 0; k < tree.tips.size(); ++k) {
    const PhantomTip& tip = tree.tips[k];
    if (!tip.flat) continue;
    const Vec3 c = tip.end, n = tip.axis;
    const double R = tip.radius;
    const double depth =
        p.cut_depth > 0 ? p.cut_depth : p.depth_scale * std::min(2.0 * edge, 0.5 * R);
    const Vec3 q = c - depth * n;
    auto s_of = [&](int32_t v) { return (out.points[v] - q).dot(n); };
    // The face triangle nearest the centre.
    int32_t seed = -1;
    double best = R;
    for (int32_t t = 0; t < T; ++t) {
      if (dead[t]) continue;
      const Vec3 g = centroid(t);
      const double d = (g - c).norm();
      if (d >= best) continue;
      const Tri& v = surface.triangles[t];
      const Vec3 nn =
          (out.points[v[1]] - out.points[v[0]]).cross(out.points[v[2]] - out.points[v[0]]);
      if (nn.norm() > 0 && nn.normalized().dot(n) >= cos_max) best = d, seed = t;
    }
    if (seed < 0)
      throw StageError(where(k, c) + ": no triangle within one radius (" + std::to_string(R) +
                       ") of its centre faces along its axis");
    // The triangles connected to it that reach beyond the plane, near the end.
    auto beyond = [&](int32_t t) {
      const Tri& v = surface.triangles[t];
      return std::max({s_of(v[0]), s_of(v[1]), s_of(v[2])}) > 0.0;
    };
    region.clear();
    if (!beyond(seed))
      throw StageError(where(k, c) + ": its face lies behind the cut plane (cut_depth too small?)");
    in_region[seed] = 1, stack.push_back(seed);
    while (!stack.empty()) {
      const int32_t t = stack.back();
      stack.pop_back();
      region.push_back(t);
      for (int e = 0; e < 3; ++e) {
        const int32_t u = he_face(topo.opposite[3 * t + e]);
        if (in_region[u] || (centroid(u) - c).norm() > p.reach * R || !beyond(u)) continue;
        if (dead[u]) throw StageError(where(k, c) + ": its cut meets the cut of another flat end");
        in_region[u] = 1, stack.push_back(u);
      }
    }
    // Vertices next to the plane go onto it (no slivers); their side is then exactly 0
    // (recomputing it from the moved point would leave a round-off sign).
    std::unordered_map<int32_t, double> side;
    for (int32_t t : region)
      for (int32_t v : surface.triangles[t]) {
        if (side.count(v)) continue;
        const double s = s_of(v);
        if (std::abs(s) < snap) {
          out.points[v] -= s * n;
          side.emplace(v, 0.0);
        } else {
          side.emplace(v, s);
        }
      }
    // Split what crosses, drop what lies beyond.
    std::unordered_map<uint64_t, int32_t> cut_point;
    auto point_on = [&](int32_t a, int32_t b) {
      const uint64_t key =
          (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
      auto it = cut_point.find(key);
      if (it != cut_point.end()) return it->second;
      const double sa = side.at(a), sb = side.at(b);
      Vec3 x = out.points[a] + (out.points[b] - out.points[a]) * (sa / (sa - sb));
      x -= (x - q).dot(n) * n;  // exactly on the plane
      out.points.push_back(x);
      const int32_t id = out.num_vertices() - 1;
      cut_point.emplace(key, id);
      return id;
    };
    for (int32_t t : region) {
      in_region[t] = 0;
      dead[t] = 1;
      const Tri& v = surface.triangles[t];
      const double s[3] = {side.at(v[0]), side.at(v[1]), side.at(v[2])};
      if (s[0] == 0 && s[1] == 0 && s[2] == 0) continue;  // in the plane: a flap of the cut
      if (s[0] <= 0 && s[1] <= 0 && s[2] <= 0) {
        dead[t] = 0;  // nothing beyond after snapping
        continue;
      }
      int32_t poly[4];
      int m = 0;
      for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3;
        if (s[i] <= 0) poly[m++] = v[i];
        if ((s[i] < 0 && s[j] > 0) || (s[i] > 0 && s[j] < 0)) poly[m++] = point_on(v[i], v[j]);
      }
      if (m < 3) continue;  // wholly beyond (or only touching the plane)
      const int32_t label = surface.has_labels() ? surface.face_labels[t] : 0;
      if (m == 3) {
        added.push_back({poly[0], poly[1], poly[2]}), added_label.push_back(label);
      } else {
        // A quad: split along its shorter diagonal.
        const bool d02 = (out.points[poly[0]] - out.points[poly[2]]).squaredNorm() <=
                         (out.points[poly[1]] - out.points[poly[3]]).squaredNorm();
        if (d02) {
          added.push_back({poly[0], poly[1], poly[2]}),
              added.push_back({poly[0], poly[2], poly[3]});
        } else {
          added.push_back({poly[0], poly[1], poly[3]}),
              added.push_back({poly[1], poly[2], poly[3]});
        }
        added_label.push_back(label), added_label.push_back(label);
      }
    }
    if (openings) {
      PhantomTip o = tip;
      o.end = q;
      o.radius = section_radius(tree, q, n, R);
      openings->push_back(o);
    }
    planes.emplace_back(q, n);
    ++opened;
  }
  if (opened == 0) return surface;
  TriMesh cut;
  cut.points = std::move(out.points);
  for (int32_t t = 0; t < T; ++t) {
    if (dead[t]) continue;
    cut.triangles.push_back(surface.triangles[t]);
    if (surface.has_labels()) cut.face_labels.push_back(surface.face_labels[t]);
  }
  for (size_t i = 0; i < added.size(); ++i) {
    cut.triangles.push_back(added[i]);
    if (surface.has_labels()) cut.face_labels.push_back(added_label[i]);
  }
  cut = compact_vertices(cut);
  Topology ct;
  try {
    ct = build_topology(cut);
  } catch (const TopologyError& e) {
    throw StageError(std::string("open_flat_ends: the opened surface is not manifold: ") +
                     e.what());
  }
  const auto loops = boundary_loops(cut, ct);
  if (loops.size() != static_cast<size_t>(opened))
    throw StageError("open_flat_ends: " + std::to_string(opened) + " flat ends opened gave " +
                     std::to_string(loops.size()) + " border loops");
  // Every loop lies on one cut plane (a triangle beyond the plane but outside the cut
  // region, reach × R from the centre, would leave the rim off it).
  for (const auto& loop : loops) {
    bool on_a_plane = false;
    for (const auto& [q, n] : planes) {
      bool all = true;
      for (int32_t v : loop) all = all && std::abs((cut.points[v] - q).dot(n)) <= 1e-6 * edge;
      on_a_plane = on_a_plane || all;
    }
    if (!on_a_plane) {
      const Vec3& x = cut.points[loop.front()];
      std::ostringstream os;
      os << "open_flat_ends: the border loop through (" << x.x() << ", " << x.y() << ", "
         << x.z() << ") does not lie on a cut plane";
      throw StageError(os.str());
    }
  }
  return cut;
}

}  // namespace arbor
