#include "phantoms/phantom_fov.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.h"
#include "phantoms/phantom_detail.h"

namespace arbor {

using phantom_detail::Vec;

namespace {

// The face each border end has in a label of the view: the 4-connected piece of the last
// layer's voxels inside the tree (signed distance < 0, as rasterize_mask has them) that
// holds the voxel nearest the end, or else the nearest inside voxel within the end's
// radius. Sets the ends' opening, opening_radius and opening_normal. O(the faces' voxels
// and the rings searched, each a signed distance).
void find_openings(const PhantomTree& tree, FieldOfView& fov) {
  const ImageGeometry& g = fov.geometry;
  const int axis = fov.axis, ua = (axis + 1) % 3, va = (axis + 2) % 3;
  const int64_t layer = fov.keeps_low ? g.size[axis] - 1 : 0, nu = g.size[ua], nv = g.size[va];
  std::vector<int8_t> state(static_cast<size_t>(nu * nv), -1);  // -1 unknown, 0 out, 1 in
  auto centre = [&](int64_t i, int64_t j) {
    Vec x = g.origin;
    x[axis] += g.spacing[axis] * static_cast<double>(layer);
    x[ua] += g.spacing[ua] * static_cast<double>(i);
    x[va] += g.spacing[va] * static_cast<double>(j);
    return x;
  };
  auto inside = [&](int64_t i, int64_t j) {
    int8_t& st = state[static_cast<size_t>(i * nv + j)];
    if (st < 0) st = tree.signed_distance(centre(i, j)) < 0 ? 1 : 0;
    return st == 1;
  };
  std::vector<int64_t> mark(state.size(), -1), queue;
  for (size_t k = 0; k < fov.tips.size(); ++k) {
    PhantomTip& tip = fov.tips[k];
    if (tip.kind != "border") continue;
    const double fi = (tip.end[ua] - g.origin[ua]) / g.spacing[ua];
    const double fj = (tip.end[va] - g.origin[va]) / g.spacing[va];
    const int64_t reach = static_cast<int64_t>(
        std::ceil(tip.radius / std::min(g.spacing[ua], g.spacing[va])));
    int64_t si = -1, sj = -1;
    double best = 1e300;
    for (int64_t i = static_cast<int64_t>(std::floor(fi)) - reach;
         i <= static_cast<int64_t>(std::ceil(fi)) + reach; ++i)
      for (int64_t j = static_cast<int64_t>(std::floor(fj)) - reach;
           j <= static_cast<int64_t>(std::ceil(fj)) + reach; ++j) {
        if (i < 0 || j < 0 || i >= nu || j >= nv) continue;
        const double du = (static_cast<double>(i) - fi) * g.spacing[ua],
                     dv = (static_cast<double>(j) - fj) * g.spacing[va];
        const double d2 = du * du + dv * dv;
        if (d2 <= tip.radius * tip.radius && d2 < best && inside(i, j)) best = d2, si = i, sj = j;
      }
    if (si < 0) continue;
    queue.assign(1, si * nv + sj);
    mark[static_cast<size_t>(queue[0])] = static_cast<int64_t>(k);
    Vec sum = Vec::Zero();
    for (size_t q = 0; q < queue.size(); ++q) {
      const int64_t i = queue[q] / nv, j = queue[q] % nv;
      sum += centre(i, j);
      const int64_t ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, j - 1, j + 1};
      for (int e = 0; e < 4; ++e) {
        if (ni[e] < 0 || nj[e] < 0 || ni[e] >= nu || nj[e] >= nv) continue;
        const int64_t id = ni[e] * nv + nj[e];
        if (mark[static_cast<size_t>(id)] == static_cast<int64_t>(k) || !inside(ni[e], nj[e]))
          continue;
        mark[static_cast<size_t>(id)] = static_cast<int64_t>(k);
        queue.push_back(id);
      }
    }
    tip.opening = sum / static_cast<double>(queue.size());
    tip.opening[axis] = fov.border;
    tip.opening_radius =
        std::sqrt(static_cast<double>(queue.size()) * g.spacing[ua] * g.spacing[va] / M_PI);
    tip.opening_normal = Vec::Zero();
    tip.opening_normal[axis] = fov.keeps_low ? 1.0 : -1.0;
  }
}

}  // namespace

FieldOfView crop_field_of_view(const PhantomTree& tree, const ImageGeometry& g, int axis,
                               double keep) {
  auto require = [](bool ok, const std::string& msg) {
    if (!ok) throw InvalidInput("phantom field of view: " + msg);
  };
  require(axis >= 0 && axis <= 2, "axis " + std::to_string(axis) + " is not 0, 1 or 2");
  require(std::isfinite(keep) && keep > 0 && keep <= 1,
          "the share kept (" + phantom_detail::num(keep) + ") must be in (0, 1]");
  require(g.direction.isApprox(Eigen::Matrix3d::Identity(), 1e-12),
          "the grid's direction must be the identity");
  require(!tree.segments.empty(), "the tree has no segment");
  FieldOfView fov;
  fov.axis = axis;
  fov.geometry = g;
  const int64_t kept =
      std::max<int64_t>(1, static_cast<int64_t>(std::floor(keep * g.size[axis] + 1e-9)));
  // The side of the root's start: the low end of the grid when it lies in the share kept
  // from there, else the high end.
  const PhantomSegment& root = tree.segments[0];
  const double at = (root.axis.front()[axis] - g.origin[axis]) / g.spacing[axis];
  fov.keeps_low = at < static_cast<double>(kept) - 0.5;
  fov.geometry.size[axis] = kept;
  const int64_t first = fov.keeps_low ? 0 : g.size[axis] - kept;
  fov.geometry.origin[axis] += g.spacing[axis] * static_cast<double>(first);
  fov.border = fov.geometry.origin[axis] +
               g.spacing[axis] * (fov.keeps_low ? static_cast<double>(kept) - 0.5 : -0.5);
  auto inside = [&](const Vec& x) {
    return fov.keeps_low ? x[axis] < fov.border : x[axis] > fov.border;
  };
  require(inside(root.axis.front()) && inside(tree.tips.front().end),
          "the root's start lies beyond the border at " + phantom_detail::num(fov.border) +
              " mm on axis " + std::to_string(axis) + " whichever end is kept");

  const int32_t n = static_cast<int32_t>(tree.segments.size());
  std::vector<std::vector<int32_t>> kids(n);
  for (int32_t i = 1; i < n; ++i) {
    const int32_t p = tree.segments[i].parent;
    require(p >= 0 && p < i, "segment " + std::to_string(i) + " comes before its parent");
    kids[p].push_back(i);
  }
  // Where each segment leaves the image: where its axis last crosses the border (between
  // its points k and k + 1, at parameter t) before the first axis point whose whole section
  // lies beyond it (but for a sliver under a voxel); k = -1 when there is none (a vessel
  // grazing the border, its axis out by less than the tube's extent across it, stays one
  // piece). `early`: before
  // the base it would have as a leaf
  // (the border passes through its junction); `short_tube`: less than the tube's radius
  // beyond that base, too short for an orthogonal cut between the base and a face aslant.
  struct Exit {
    int64_t k = -1;
    double t = 0;
    bool early = false, short_tube = false;
  };
  std::vector<Exit> exits(n);
  for (int32_t i = 0; i < n; ++i) {
    const PhantomSegment& s = tree.segments[i];
    const std::vector<double> r = phantom_detail::point_radii(s);
    const double out = fov.keeps_low ? 1.0 : -1.0;
    size_t gone = 1;
    for (; gone < s.axis.size(); ++gone) {
      const Vec d = (s.axis[gone] - s.axis[gone - 1]).normalized();
      const double extent = r[gone] * std::sqrt(std::max(0.0, 1.0 - d[axis] * d[axis]));
      // A sliver thinner than a voxel does not hold the vessel together in a label.
      if (out * (s.axis[gone][axis] - fov.border) >= extent - g.spacing[axis]) break;
    }
    if (gone == s.axis.size()) continue;
    size_t k = gone - 1;
    while (k > 0 && !inside(s.axis[k])) --k;
    Exit& e = exits[i];
    e.k = static_cast<int64_t>(k);
    const Vec a = s.axis[k], b = s.axis[k + 1];
    e.t = std::clamp((fov.border - a[axis]) / (b[axis] - a[axis]), 0.0, 1.0);
    if (i == 0) continue;
    double base_arc = 0, cross_arc = e.t * (b - a).norm();
    for (size_t j = 0; j < k; ++j) cross_arc += (s.axis[j + 1] - s.axis[j]).norm();
    phantom_detail::clear_base(tree, i, phantom_detail::junction_others(tree, i),
                               tree.blend_radius, &base_arc);
    e.early = base_arc >= cross_arc;
    e.short_tube = base_arc + r[k] + e.t * (r[k + 1] - r[k]) >= cross_arc;
  }
  auto leaf_base = [&](int32_t i) {
    return i == 0 ? tree.segments[0].axis.front()
                  : phantom_detail::clear_base(tree, i, phantom_detail::junction_others(tree, i),
                                               tree.blend_radius);
  };
  auto border_end = [&](int32_t i, const Vec& end, const Vec& dir, double radius, size_t points) {
    const PhantomSegment& s = tree.segments[i];
    PhantomTip o;
    o.end = end;
    o.end[axis] = fov.border;
    o.axis = dir;
    o.radius = radius;
    o.base = exits[i].short_tube ? s.axis.front() : leaf_base(i);
    o.kind = "border";
    o.flat = true;
    o.path.assign(s.axis.begin(), s.axis.begin() + static_cast<std::ptrdiff_t>(points));
    o.path.push_back(o.end);
    fov.tips.push_back(o);
  };
  // through[i]: the whole of segment i's axis lies in the image and is connected to the
  // root through it, so its children are too.
  std::vector<bool> through(n, false);
  size_t next_tip = 1;  // tree.tips: the root end, then every leaf in segment order
  fov.tips.push_back(tree.tips.front());
  for (int32_t i = 0; i < n; ++i) {
    const PhantomSegment& s = tree.segments[i];
    const bool leaf = kids[i].empty();
    const size_t tip = leaf ? next_tip++ : 0;  // a lone tube's far end is its second tip
    if (!(i == 0 || through[s.parent])) {
      if (leaf) ++fov.left_out_tips;
      continue;
    }
    const Exit& e = exits[i];
    if (e.k < 0) {
      // A junction the border passes through, every child leaving the image there: one
      // face, the end of this segment.
      const bool all_early = !leaf && std::all_of(kids[i].begin(), kids[i].end(),
                                                  [&](int32_t c) { return exits[c].early; });
      if (all_early) {
        const Vec q = s.axis.back(), d = phantom_detail::end_direction(s);
        const double r_end = phantom_detail::point_radii(s).back();
        // Along the end direction to the border, unless that runs far along it.
        const double along = (fov.border - q[axis]) / d[axis];
        const Vec end = std::abs(along) <= 2 * r_end ? Vec(q + along * d) : q;
        border_end(i, end, d, r_end, s.axis.size());
        continue;
      }
      through[i] = true;
      if (leaf) fov.tips.push_back(tree.tips[tip]);
      continue;
    }
    const size_t k = static_cast<size_t>(e.k);
    const Vec a = s.axis[k], b = s.axis[k + 1];
    const std::vector<double> r = phantom_detail::point_radii(s);
    border_end(i, a + e.t * (b - a), (b - a).normalized(), r[k] + e.t * (r[k + 1] - r[k]), k + 1);
    if (leaf) ++fov.left_out_tips;
  }
  find_openings(tree, fov);
  return fov;
}

}  // namespace arbor
