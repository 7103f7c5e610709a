// The passes of the band remesher (outlets/band_remesh.h) over one band.
#include "outlets/band_remesh.h"

#include <algorithm>
#include <cmath>

#include "outlets/band_remesher.h"

namespace arbor {
namespace detail {

// Short rim edges, shortest first; the merged vertex at the midpoint (in the plane), else
// at one end.
void BandRemesher::collapse_short_rim_edges() {
  const auto& x = band_.points;
  cands_.clear();
  const int32_t nr = static_cast<int32_t>(band_.rim.size());
  for (int32_t s = 0; s < nr; ++s) {
    const int32_t a = band_.rim[s], b = band_.rim[(s + 1) % nr];
    const double l = (x[a] - x[b]).norm();
    if (l < p_.rim_edge * rim_edge_mean_) cands_.push_back({l, 0.5 * (x[a] + x[b]), a, b});
  }
  sort_candidates();
  for (const Candidate& c : cands_) {
    if (band_.vertex_removed[c.x] || band_.vertex_removed[c.y] || rim_pos_[c.x] < 0 ||
        rim_pos_[c.y] < 0)
      continue;
    const Vec3 mid = 0.5 * (x[c.x] + x[c.y]);
    if (try_collapse(c.x, c.y, mid) || try_collapse(c.y, c.x, mid)) continue;
    if (lex_less(x[c.x], x[c.y])) {
      if (try_collapse(c.x, c.y, x[c.y]) || try_collapse(c.y, c.x, x[c.x])) continue;
    } else {
      if (try_collapse(c.y, c.x, x[c.x]) || try_collapse(c.x, c.y, x[c.y])) continue;
    }
  }
}

// Long rim edges, longest first, split at their midpoint.
void BandRemesher::split_long_rim_edges() {
  const auto& x = band_.points;
  cands_.clear();
  for (int32_t s = 0, m = static_cast<int32_t>(band_.rim.size()); s < m; ++s) {
    const int32_t a = band_.rim[s], b = band_.rim[(s + 1) % m];
    const double l = (x[a] - x[b]).norm();
    if (l > p_.long_rim_edge * rim_edge_mean_) cands_.push_back({-l, 0.5 * (x[a] + x[b]), a, b});
  }
  sort_candidates();
  for (const Candidate& c : cands_) try_split_rim_edge(c.x, c.y);
}

// Short inner edges: into the rim vertex when one end is on the rim, else to the
// midpoint (or into a frozen end).
void BandRemesher::collapse_short_inner_edges() {
  const auto& pts = band_.points;
  cands_.clear();
  for (size_t t = 0; t < band_.triangles.size(); ++t) {
    if (band_.triangle_removed[t]) continue;
    const Tri& f = band_.triangles[t];
    for (int i = 0; i < 3; ++i) {
      const int32_t x = f[i], y = f[(i + 1) % 3];
      if (x > y && twin(static_cast<int32_t>(t), x, y) >= 0) continue;  // once per edge
      if (on_rim_[x] && on_rim_[y]) continue;
      const double l = (pts[x] - pts[y]).norm();
      if (l < p_.short_edge * rim_edge_mean_) cands_.push_back({l, 0.5 * (pts[x] + pts[y]), x, y});
    }
  }
  sort_candidates();
  for (const Candidate& c : cands_) {
    int32_t x = c.x, y = c.y;
    if (band_.vertex_removed[x] || band_.vertex_removed[y]) continue;
    if (on_rim_[x] || (band_.frozen[x] && !band_.frozen[y])) std::swap(x, y);  // y stays
    if (on_rim_[y] || band_.frozen[y]) {
      try_collapse(x, y, pts[y]);
      continue;
    }
    const Vec3 mid = 0.5 * (pts[x] + pts[y]);
    if (!try_collapse(x, y, mid) && !try_collapse(y, x, mid)) {
      if (lex_less(pts[x], pts[y])) std::swap(x, y);
      if (!try_collapse(x, y, pts[y])) try_collapse(y, x, pts[x]);
    }
  }
}

// Flips at bad triangles, worst first.
void BandRemesher::flip_edges() {
  const auto& pts = band_.points;
  cands_.clear();
  quality_.resize(band_.triangles.size());
  for (size_t t = 0; t < band_.triangles.size(); ++t)
    quality_[t] = band_.triangle_removed[t] ? 180.0 : quality(static_cast<int32_t>(t));
  for (size_t t = 0; t < band_.triangles.size(); ++t) {
    if (band_.triangle_removed[t]) continue;
    const double q = quality_[t];
    if (q >= p_.work_below_deg) continue;
    const Tri& f = band_.triangles[t];
    for (int i = 0; i < 3; ++i) {
      const int32_t x = f[i], y = f[(i + 1) % 3];
      if (on_rim_[x] && on_rim_[y]) continue;
      cands_.push_back({q, 0.5 * (pts[x] + pts[y]), static_cast<int32_t>(t), i});
    }
  }
  sort_candidates();
  for (const Candidate& c : cands_) try_flip(c.x, c.y);
}

// Relaxation at bad triangles: inner vertices towards the centroid of their neighbours in
// their tangent plane; rim vertices along the rim towards the middle of their rim edges.
void BandRemesher::relax_vertices() {
  auto& pts = band_.points;
  cands_.clear();
  for (size_t v = 0; v < pts.size(); ++v) {
    if (band_.vertex_removed[v] || band_.frozen[v]) continue;
    // (Qualities from before the flips: a flipped pair only got better.)
    double q = 180.0;
    for (int32_t s = fan_start_[v]; s < fan_start_[v + 1]; ++s)
      q = std::min(q, quality_[fan_tris_[s]]);
    if (q < p_.work_below_deg) cands_.push_back({0.0, pts[v], static_cast<int32_t>(v), 0});
  }
  sort_candidates();
  for (const Candidate& c : cands_) {
    const int32_t v = c.x;
    if (on_rim_[v]) {
      const int32_t m = static_cast<int32_t>(band_.rim.size());
      const int32_t s = rim_pos_[v];
      const Vec3 &pv = pts[band_.rim[(s + m - 1) % m]], &nx = pts[band_.rim[(s + 1) % m]];
      const double l1 = (pts[v] - pv).norm(), l2 = (nx - pts[v]).norm();
      const double target = 0.25 * (l2 - l1);
      // Move by half the way towards the arc-length middle, along the rim polygon.
      Vec3 p;
      if (target < 0.0)
        p = pts[v] + (pv - pts[v]) * (-target / l1);
      else
        p = pts[v] + (nx - pts[v]) * (target / l2);
      if (std::abs(target) > 1e-3 * rim_edge_mean_) try_move(v, p);
      continue;
    }
    Vec3 centroid = Vec3::Zero(), n = Vec3::Zero();
    int32_t cnt = 0;
    for (int32_t s = fan_start_[v]; s < fan_start_[v + 1]; ++s) {
      const int32_t t = fan_tris_[s];
      if (band_.triangle_removed[t]) continue;
      n += normal(t);
      for (int32_t w : band_.triangles[t])
        if (w != v) centroid += pts[w], ++cnt;
    }
    if (cnt == 0 || !(n.norm() > 0.0)) continue;
    centroid /= cnt;  // each neighbour counted twice: the mean is unchanged
    n.normalize();
    Vec3 delta = centroid - pts[v];
    delta -= n * n.dot(delta);
    if (delta.norm() < 1e-3 * rim_edge_mean_) continue;
    if (!try_move(v, pts[v] + delta)) try_move(v, pts[v] + 0.5 * delta);
  }
}

int64_t BandRemesher::run() {
  const size_t nv = band_.points.size(), nt = band_.triangles.size();
  on_rim_.assign(nv, 0);
  band_.frozen.assign(nv, 0);
  band_.vertex_removed.assign(nv, 0);
  band_.vertex_moved.assign(nv, 0);
  band_.triangle_removed.assign(nt, 0);
  band_.triangle_changed.assign(nt, 0);
  neighbour_mark_.assign(nv, 0);
  touched_.assign(nv, -1);
  mark_value_ = 0;
  fan_round_ = 0;
  rim_pos_.assign(nv, -1);
  for (int32_t v : band_.rim) on_rim_[v] = 1;
  renumber_rim();
  const auto& pts = band_.points;
  double perim = 0.0;
  for (size_t s = 0; s < band_.rim.size(); ++s)
    perim += (pts[band_.rim[s]] - pts[band_.rim[(s + 1) % band_.rim.size()]]).norm();
  rim_edge_mean_ = perim / static_cast<double>(band_.rim.size());
  build_fans();
  // Frozen: on the band's outer border (a border edge that is not a rim edge), on another
  // rim, or between triangles of different labels.
  for (size_t t = 0; t < nt; ++t) {
    const Tri& f = band_.triangles[t];
    for (int i = 0; i < 3; ++i) {
      const int32_t x = f[i], y = f[(i + 1) % 3];
      if (twin(static_cast<int32_t>(t), x, y) >= 0) continue;
      if (on_rim_[x] && on_rim_[y]) continue;
      band_.frozen[x] = band_.frozen[y] = 1;
    }
  }
  for (size_t v = 0; v < nv; ++v) {
    if (band_.on_other_rim[v]) band_.frozen[v] = 1;
    for (int32_t s = fan_start_[v]; s + 1 < fan_start_[v + 1]; ++s)
      if (band_.labels[fan_tris_[s]] != band_.labels[fan_tris_[s + 1]]) band_.frozen[v] = 1;
  }
  ops_ = 0;
  for (int round = 0; round < p_.passes; ++round) {
    const int64_t ops_before = ops_;
    collapse_short_rim_edges();
    build_fans();
    split_long_rim_edges();
    build_fans();
    collapse_short_inner_edges();
    build_fans();
    flip_edges();
    build_fans();
    relax_vertices();
    if (ops_ == ops_before) break;
  }
  // A triangle with a moved vertex has changed too.
  for (size_t t = 0; t < band_.triangles.size(); ++t) {
    const Tri& f = band_.triangles[t];
    if (band_.triangle_removed[t] || band_.vertex_moved[f[0]] || band_.vertex_moved[f[1]] ||
        band_.vertex_moved[f[2]])
      band_.triangle_changed[t] = 1;
  }
  return ops_;
}

}  // namespace detail

int64_t remesh_band(BandMesh& band, const BandRemeshParams& p) {
  if (p.passes <= 0 || band.rim.empty()) return 0;
  // On a coarse tube neighbouring wall triangles turn by about 360°/n (n rim vertices):
  // flips and moves are allowed turns of that order there.
  BandRemeshParams q = p;
  if (p.rim_turn_factor > 0) {
    const double turn = p.rim_turn_factor * 360.0 / static_cast<double>(band.rim.size());
    q.flip_normal_deg = std::max(q.flip_normal_deg, std::min(60.0, turn));
    q.normal_change_deg = std::max(q.normal_change_deg, std::min(60.0, turn));
  }
  detail::BandRemesher remesher(band, q);
  return remesher.run();
}

}  // namespace arbor
