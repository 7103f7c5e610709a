// Truncation, the planar rim of each cut: vertices moved onto the plane or cut triangles
// split, the rim chained and checked, short rim edges merged (part of truncate_surface,
// outlets/truncate.h).
#include <algorithm>
#include <cmath>

#include "core/plane_geometry.h"
#include "outlets/truncator.h"

namespace arbor::detail {

int Truncator::fragments(int32_t k, int32_t i, std::array<int32_t, 6>& out) const {
  const int32_t t = loop_tris_[i];
  const int32_t m = static_cast<int32_t>(loop_tris_.size());
  const int32_t ein = (i + m - 1) % m, eout = i;
  const Tri& f = mesh_.triangles[t];
  int32_t poly[4];
  int np = 0;
  bool any_kept = false, any_removed = false;
  for (int a = 0; a < 3; ++a) {
    const int32_t v = f[a], w = f[(a + 1) % 3];
    const char cv = vertex_class(v, k), cw = vertex_class(w, k);
    any_kept |= cv == kKept;
    any_removed |= cv == kRemoved;
    if (cv != kRemoved) poly[np++] = v;
    if ((cv == kKept && cw == kRemoved) || (cv == kRemoved && cw == kKept)) {
      const int32_t kv = cv == kKept ? v : w, rv = cv == kKept ? w : v;
      int32_t j = -1;
      if (loop_kept_ends_[ein] == kv && loop_removed_ends_[ein] == rv) j = ein;
      if (loop_kept_ends_[eout] == kv && loop_removed_ends_[eout] == rv) j = eout;
      if (j < 0) return -1;  // cannot happen for a loop triangle
      poly[np++] = -(j + 1);
    }
  }
  if (!any_kept) return 0;
  if (!any_removed) {
    out[0] = f[0], out[1] = f[1], out[2] = f[2];
    return 1;
  }
  if (np == 3) {
    out[0] = poly[0], out[1] = poly[1], out[2] = poly[2];
    return 1;
  }
  // Quad: the diagonal that gives the larger smallest angle.
  const Vec3 q0 = ref_pos(poly[0]), q1 = ref_pos(poly[1]), q2 = ref_pos(poly[2]),
             q3 = ref_pos(poly[3]);
  const double a = std::min(min_angle_deg(q0, q1, q2), min_angle_deg(q0, q2, q3));
  const double b = std::min(min_angle_deg(q1, q2, q3), min_angle_deg(q1, q3, q0));
  if (a >= b)
    out = {poly[0], poly[1], poly[2], poly[0], poly[2], poly[3]};
  else
    out = {poly[1], poly[2], poly[3], poly[1], poly[3], poly[0]};
  return 2;
}

double Truncator::fan_quality(int32_t k, int32_t v) const {
  double q = 180.0;
  for_each_outgoing(mesh_, topo_, v, [&](int32_t h) {
    const int32_t t = he_face(h);
    if (loop_owner_[t] == k) {
      std::array<int32_t, 6> fr;
      const int n = fragments(k, loop_index_[t], fr);
      for (int s = 0; s < n; ++s)
        q = std::min(
            q, min_angle_deg(ref_pos(fr[3 * s]), ref_pos(fr[3 * s + 1]), ref_pos(fr[3 * s + 2])));
      return;
    }
    const Tri& f = mesh_.triangles[t];
    for (int32_t w : f)
      if (vertex_class(w, k) == kRemoved) return;
    q = std::min(q, min_angle_deg(positions_[f[0]], positions_[f[1]], positions_[f[2]]));
  });
  return q;
}

bool Truncator::shape_rim_once(int32_t k, bool allow_moves, std::string& why) {
  const int32_t m = static_cast<int32_t>(loop_tris_.size());
  // Reset the classes and positions of the loop vertices.
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : mesh_.triangles[loop_tris_[i]]) {
      vertex_class_[v] = beyond(v) ? kRemoved : kKept;
      positions_[v] = mesh_.points[v];
      best_move_fraction_[v] = 2.0;
      best_move_crossing_[v] = -1;
    }
  // Ties are broken by position, never by index, so the result does not depend on the
  // order of the input's vertices and triangles.
  auto lex_less = [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  auto consider = [&](int32_t v, double f, int32_t i) {
    if (f < best_move_fraction_[v] ||
        (f == best_move_fraction_[v] &&
         lex_less(crossing_points_[i], crossing_points_[best_move_crossing_[v]])))
      best_move_fraction_[v] = f, best_move_crossing_[v] = i;
  };
  for (int32_t i = 0; i < m; ++i) {
    consider(loop_kept_ends_[i], loop_crossing_t_[i], i);
    consider(loop_removed_ends_[i], 1.0 - loop_crossing_t_[i], i);
  }
  // Candidate moves in order of increasing move length.
  std::vector<std::pair<double, int32_t>> order;
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : {loop_kept_ends_[i], loop_removed_ends_[i]})
      if (best_move_crossing_[v] == i) order.push_back({best_move_fraction_[v], v});
  std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return lex_less(mesh_.points[a.second], mesh_.points[b.second]);
  });
  for (const auto& [f, v] : order) {
    const bool kept = vertex_class_[v] == kKept;
    const bool on_plane = kept && height(v) == 0.0;
    const bool forced = on_plane || (allow_moves && f < params_.always_move);
    if (!forced) {
      if (!allow_moves) continue;
      if (f > (kept ? params_.max_kept_move : params_.max_removed_move)) continue;
    }
    const double before = forced ? 0.0 : fan_quality(k, v);
    const Vec3 old = positions_[v];
    vertex_class_[v] = kOnPlane;
    positions_[v] = crossing_points_[best_move_crossing_[v]];
    if (forced) continue;
    const double after = fan_quality(k, v);
    if (!(after >= std::min(before, params_.good_angle_deg) && after > 1e-3)) {
      vertex_class_[v] = kept ? kKept : kRemoved;
      positions_[v] = old;
    }
  }
  // The kept triangles near the rim: fragments of the loop triangles, and the uncut
  // kept triangles around loop vertices. The rim is made of their edges that lie in the
  // plane and have no kept twin.
  auto on_plane_ref = [&](int32_t r) {
    return r < 0 || (vertex_owner_[r] == k && vertex_class_[r] == kOnPlane);
  };
  near_rim_edges_.clear();
  for (int32_t i = 0; i < m; ++i) {
    std::array<int32_t, 6> fr;
    const int n = fragments(k, i, fr);
    if (n < 0) {
      why = "inconsistent cut triangle";
      return false;
    }
    for (int s = 0; s < n; ++s) {
      const Vec3 a = ref_pos(fr[3 * s]), b = ref_pos(fr[3 * s + 1]), c = ref_pos(fr[3 * s + 2]);
      if ((b - a).cross(c - a).norm() <= 0.0) {
        why = "a cut triangle degenerates near " + format_point(a);
        return false;
      }
      for (int e = 0; e < 3; ++e)
        near_rim_edges_.push_back({fr[3 * s + e], fr[3 * s + (e + 1) % 3]});
    }
  }
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : mesh_.triangles[loop_tris_[i]]) {
      bool flat = false;
      for_each_outgoing(mesh_, topo_, v, [&](int32_t h) {
        const int32_t t = he_face(h);
        if (loop_owner_[t] == k || fan_stamp_[t] == fan_stamp_next_) return;
        fan_stamp_[t] = fan_stamp_next_;
        const Tri& f = mesh_.triangles[t];
        if (beyond(f[0]) || beyond(f[1]) || beyond(f[2])) return;  // the removed region
        if (on_plane_ref(f[0]) && on_plane_ref(f[1]) && on_plane_ref(f[2])) flat = true;
        for (int e = 0; e < 3; ++e) near_rim_edges_.push_back({f[e], f[(e + 1) % 3]});
      });
      if (flat) {
        why = "a kept triangle would lie in the plane near " + format_point(mesh_.points[v]);
        return false;
      }
    }
  ++fan_stamp_next_;
  std::sort(near_rim_edges_.begin(), near_rim_edges_.end());
  rim_edges_.clear();
  for (const auto& e : near_rim_edges_)
    if (on_plane_ref(e[0]) && on_plane_ref(e[1]) &&
        !std::binary_search(near_rim_edges_.begin(), near_rim_edges_.end(),
                            std::array<int32_t, 2>{e[1], e[0]}))
      rim_edges_.push_back(e);
  // Chain the rim edges (sorted by start) into one loop.
  const size_t ne = rim_edges_.size();
  if (ne < 3) {
    why = "the rim has fewer than 3 points";
    return false;
  }
  for (size_t i = 1; i < ne; ++i)
    if (rim_edges_[i][0] == rim_edges_[i - 1][0]) {
      why = "the rim touches itself near " + format_point(ref_pos(rim_edges_[i][0]));
      return false;
    }
  rim_refs_.clear();
  size_t cur = 0;
  for (size_t step = 0; step < ne; ++step) {
    rim_refs_.push_back(rim_edges_[cur][0]);
    const int32_t next = rim_edges_[cur][1];
    auto it = std::lower_bound(rim_edges_.begin(), rim_edges_.end(),
                               std::array<int32_t, 2>{next, INT32_MIN});
    if (it == rim_edges_.end() || (*it)[0] != next) {
      why = "the rim is not closed near " + format_point(ref_pos(next));
      return false;
    }
    cur = static_cast<size_t>(it - rim_edges_.begin());
    if (cur == 0 && step + 1 < ne) {
      why = "the rim splits into several loops near " + format_point(ref_pos(next));
      return false;
    }
  }
  if (cur != 0) {
    why = "the rim does not close";
    return false;
  }
  // Simple polygon in the plane (O(n²) on the rim, which is short).
  Vec3 e1, e2;
  plane_basis(plane_normal_, e1, e2);
  const size_t nr = rim_refs_.size();
  std::vector<Eigen::Vector2d> q(nr);
  for (size_t s = 0; s < nr; ++s) {
    const Vec3 x = ref_pos(rim_refs_[s]) - plane_point_;
    q[s] = Eigen::Vector2d(e1.dot(x), e2.dot(x));
  }
  double area2 = 0.0;
  for (size_t s = 0; s < nr; ++s) {
    const auto& a = q[s];
    const auto& b = q[(s + 1) % nr];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  for (size_t s = 0; s < nr; ++s)
    for (size_t u = s + 2; u < nr; ++u) {
      if (s == 0 && u == nr - 1) continue;
      if (segments_meet(q[s], q[(s + 1) % nr], q[u], q[(u + 1) % nr])) {
        why = "the rim is not a simple polygon in the plane near " +
              format_point(ref_pos(rim_refs_[s]));
        return false;
      }
    }
  if (area2 < 0.0) std::reverse(rim_refs_.begin(), rim_refs_.end());
  return true;
}

void Truncator::merge_short_rim_edges(int32_t k) {
  // rim_fragments_ entries: three refs and the original triangle whose label they carry.
  rim_fragments_.clear();
  taken_fan_tris_.clear();
  const int32_t m = static_cast<int32_t>(loop_tris_.size());
  for (int32_t i = 0; i < m; ++i) {
    std::array<int32_t, 6> fr;
    const int n = fragments(k, i, fr);
    for (int s = 0; s < n; ++s)
      rim_fragments_.push_back({fr[3 * s], fr[3 * s + 1], fr[3 * s + 2], loop_tris_[i]});
  }
  if (!(params_.min_rim_edge > 0.0)) return;
  double perim = 0.0;
  const size_t n0 = rim_refs_.size();
  for (size_t s = 0; s < n0; ++s)
    perim += (ref_pos(rim_refs_[s]) - ref_pos(rim_refs_[(s + 1) % n0])).norm();
  const double lmin = params_.min_rim_edge * perim / static_cast<double>(n0);
  auto has = [](const std::array<int32_t, 4>& f, int32_t v) {
    return f[0] == v || f[1] == v || f[2] == v;
  };
  auto normal_of = [&](const std::array<int32_t, 4>& f) {
    return (ref_pos(f[1]) - ref_pos(f[0])).cross(ref_pos(f[2]) - ref_pos(f[0]));
  };
  // Brings the kept, not yet copied, uncut triangles around original vertex v into rim_fragments_
  // (they are replaced by their copies), so a collapse can rewrite them.
  auto take_fan = [&](int32_t v) {
    if (v < 0) return;
    for_each_outgoing(mesh_, topo_, v, [&](int32_t h) {
      const int32_t t = he_face(h);
      if (loop_owner_[t] == k || fan_taken_by_[t] == k) return;
      const Tri& f = mesh_.triangles[t];
      if (beyond(f[0]) || beyond(f[1]) || beyond(f[2])) return;
      fan_taken_by_[t] = k;
      taken_fan_tris_.push_back(t);
      rim_fragments_.push_back({f[0], f[1], f[2], t});
    });
  };
  std::vector<int32_t> nx, ny;
  auto neighbours = [&](int32_t v, std::vector<int32_t>& out) {
    out.clear();
    for (const auto& f : rim_fragments_)
      if (has(f, v))
        for (int c = 0; c < 3; ++c)
          if (f[c] != v) out.push_back(f[c]);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  };
  // Collapse a short rim edge x → y (x leaves the rim and the mesh): the triangle on the
  // edge goes, the others around x use y. Kept when the link condition holds (x and y
  // share only that triangle's apex), no triangle flips, and the smallest angle around x
  // does not drop below good_angle_deg unless it improves.
  for (size_t s = 0; rim_refs_.size() > 3 && s < rim_refs_.size();) {
    const size_t nr = rim_refs_.size();
    const int32_t a = rim_refs_[s], b = rim_refs_[(s + 1) % nr];
    if ((ref_pos(a) - ref_pos(b)).norm() >= lmin) {
      ++s;
      continue;
    }
    take_fan(a);
    take_fan(b);
    bool merged = false;
    // Prefer removing a new point (its fan is two cut triangles), then b, then a.
    const int32_t order[2][2] = {{b < 0 || a >= 0 ? b : a, b < 0 || a >= 0 ? a : b},
                                 {b < 0 || a >= 0 ? a : b, b < 0 || a >= 0 ? b : a}};
    for (int attempt = 0; attempt < 2 && !merged; ++attempt) {
      const int32_t x = order[attempt][0], y = order[attempt][1];
      neighbours(x, nx);
      neighbours(y, ny);
      int common = 0;
      for (int32_t v : nx)
        if (std::binary_search(ny.begin(), ny.end(), v)) ++common;
      if (common != 1) continue;
      double before = 180.0, after = 180.0;
      bool ok = true;
      for (const auto& f : rim_fragments_) {
        if (!has(f, x)) continue;
        before = std::min(before, min_angle_deg(ref_pos(f[0]), ref_pos(f[1]), ref_pos(f[2])));
        if (has(f, y)) continue;
        std::array<int32_t, 4> g = f;
        for (int c = 0; c < 3; ++c)
          if (g[c] == x) g[c] = y;
        if (!(normal_of(f).dot(normal_of(g)) > 0.0)) ok = false;
        after = std::min(after, min_angle_deg(ref_pos(g[0]), ref_pos(g[1]), ref_pos(g[2])));
      }
      if (!ok || !(after >= std::min(before, params_.good_angle_deg))) continue;
      size_t w = 0;
      for (size_t r = 0; r < rim_fragments_.size(); ++r) {
        std::array<int32_t, 4> f = rim_fragments_[r];
        if (has(f, x) && has(f, y)) continue;
        for (int c = 0; c < 3; ++c)
          if (f[c] == x) f[c] = y;
        rim_fragments_[w++] = f;
      }
      rim_fragments_.resize(w);
      rim_refs_.erase(rim_refs_.begin() + static_cast<std::ptrdiff_t>(x == a ? s : (s + 1) % nr));
      merged = true;
    }
    if (!merged) ++s;
  }
}

bool Truncator::shape_rim(int32_t k, std::string& why) {
  const int32_t m = loop_end_[k] - loop_begin_[k];
  loop_tris_.resize(m), loop_kept_ends_.resize(m), loop_removed_ends_.resize(m),
      loop_crossing_t_.resize(m), crossing_points_.resize(m);
  for (int32_t i = 0; i < m; ++i) {
    const int32_t h = loop_half_edges_[loop_begin_[k] + i];
    loop_tris_[i] = he_face(h);
    loop_kept_ends_[i] = he_origin(mesh_, h);
    loop_removed_ends_[i] = he_target(mesh_, h);
    loop_crossing_t_[i] = crossing_fraction(h);
    crossing_points_[i] = crossing_point(h);
    loop_index_[loop_tris_[i]] = i;
  }
  if (shape_rim_once(k, true, why)) {
    merge_short_rim_edges(k);
    return true;
  }
  // Moving vertices made the rim touch itself or a flat triangle: split everything.
  std::string why2;
  if (shape_rim_once(k, false, why2)) {
    merge_short_rim_edges(k);
    return true;
  }
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : mesh_.triangles[loop_tris_[i]])
      positions_[v] = mesh_.points[v], vertex_class_[v] = kKept;
  return false;
}

}  // namespace arbor::detail
