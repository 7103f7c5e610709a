// The local operations of the band remesher: collapse, flip, move and rim-edge split,
// each checked (topology, orientation, angles, the rim's simplicity) before it is made.
#include <cmath>

#include "core/plane_geometry.h"
#include "outlets/band_remesher.h"

namespace arbor::detail {

void BandRemesher::build_fans() {
  const size_t nv = band_.points.size();
  fan_start_.assign(nv + 1, 0);
  for (size_t t = 0; t < band_.triangles.size(); ++t)
    if (!band_.triangle_removed[t])
      for (int32_t v : band_.triangles[t]) ++fan_start_[v + 1];
  for (size_t v = 0; v < nv; ++v) fan_start_[v + 1] += fan_start_[v];
  fan_tris_.resize(fan_start_[nv]);
  fan_fill_.assign(fan_start_.begin(), fan_start_.end() - 1);
  for (size_t t = 0; t < band_.triangles.size(); ++t)
    if (!band_.triangle_removed[t])
      for (int32_t v : band_.triangles[t]) fan_tris_[fan_fill_[v]++] = static_cast<int32_t>(t);
  ++fan_round_;
}

// The live triangle other than t holding the half-edge b → a, or -1.
int32_t BandRemesher::twin(int32_t t, int32_t a, int32_t b) const {
  for (int32_t s = fan_start_[a]; s < fan_start_[a + 1]; ++s) {
    const int32_t u = fan_tris_[s];
    if (u == t || band_.triangle_removed[u]) continue;
    const Tri& f = band_.triangles[u];
    for (int i = 0; i < 3; ++i)
      if (f[i] == b && f[(i + 1) % 3] == a) return u;
  }
  return -1;
}

bool BandRemesher::edge_exists(int32_t a, int32_t b) const {
  for (int32_t s = fan_start_[a]; s < fan_start_[a + 1]; ++s) {
    const int32_t u = fan_tris_[s];
    if (band_.triangle_removed[u]) continue;
    const Tri& f = band_.triangles[u];
    if (f[0] == b || f[1] == b || f[2] == b) return true;
  }
  return false;
}

double BandRemesher::quality(int32_t t) const {
  const Tri& f = band_.triangles[t];
  return fast_min_angle_deg(band_.points[f[0]], band_.points[f[1]], band_.points[f[2]]);
}

Vec3 BandRemesher::normal(int32_t t) const {
  const Tri& f = band_.triangles[t];
  const auto& x = band_.points;
  return (x[f[1]] - x[f[0]]).cross(x[f[2]] - x[f[0]]);
}

// Whether the rim stays a simple polygon when rim vertex x leaves it (y != -1: x merges
// into its rim neighbour y) and y (or x itself when y == -1) moves to p.
bool BandRemesher::rim_simple_after(int32_t x, int32_t y, const Vec3& p) const {
  const int32_t nr = static_cast<int32_t>(band_.rim.size());
  Vec3 e1, e2;
  plane_basis(band_.plane_normal, e1, e2);
  auto q = [&](int32_t v, bool moved) {
    const Vec3 d = (moved ? p : band_.points[v]) - band_.plane_point;
    return Eigen::Vector2d(e1.dot(d), e2.dot(d));
  };
  const int32_t moved = y >= 0 ? y : x;
  // The new ring: skip x when it merges; the moved vertex at p.
  std::vector<Eigen::Vector2d> ring;
  std::vector<char> changed;
  ring.reserve(nr);
  for (int32_t s = 0; s < nr; ++s) {
    const int32_t v = band_.rim[s];
    if (y >= 0 && v == x) continue;
    ring.push_back(q(v, v == moved));
    changed.push_back(v == moved);
  }
  const int32_t m = static_cast<int32_t>(ring.size());
  for (int32_t s = 0; s < m; ++s) {
    // Only the segments next to the moved vertex are new.
    const int32_t s1 = (s + 1) % m;
    if (!changed[s] && !changed[s1]) continue;
    for (int32_t u = 0; u < m; ++u) {
      const int32_t u1 = (u + 1) % m;
      if (u == s || u1 == s || u == s1) continue;
      if (segments_meet(ring[s], ring[s1], ring[u], ring[u1])) return false;
    }
  }
  return true;
}

// Collapse of edge x–y: x disappears, y (at p) takes its triangles.
bool BandRemesher::try_collapse(int32_t x, int32_t y, const Vec3& p) {
  auto& pts = band_.points;
  auto& tris = band_.triangles;
  const auto& removed = band_.triangle_removed;
  if (band_.frozen[x] || band_.vertex_removed[x] || band_.vertex_removed[y]) return false;
  const bool moves_y = p != pts[y];
  if (moves_y && band_.frozen[y]) return false;
  if (touched_[x] == fan_round_ || touched_[y] == fan_round_) return false;
  if (on_rim_[x] && !on_rim_[y]) return false;  // a rim vertex stays on the rim
  const bool rim_edge = on_rim_[x] && on_rim_[y];
  if (rim_edge) {
    const int32_t nr = static_cast<int32_t>(band_.rim.size());
    if (nr <= 8) return false;
    const int32_t px = rim_pos_[x], py = rim_pos_[y];
    if ((px + 1) % nr != py && (py + 1) % nr != px) return false;  // a chord: would pinch
  }
  // Neighbours of x (marked), and the triangles on the edge x–y.
  ++mark_value_;
  int32_t lab = INT32_MIN;
  for (int32_t s = fan_start_[x]; s < fan_start_[x + 1]; ++s) {
    const int32_t t = fan_tris_[s];
    if (removed[t]) continue;
    if (lab == INT32_MIN) lab = band_.labels[t];
    if (band_.labels[t] != lab) return false;
    for (int32_t w : tris[t])
      if (w != x) neighbour_mark_[w] = mark_value_;
  }
  if (neighbour_mark_[y] != mark_value_) return false;
  // Link condition: the common neighbours of x and y are the apexes of the edge's
  // triangles (one on the rim, two inside).
  int32_t shared = 0, apex[2] = {-1, -1};
  for (int32_t s = fan_start_[x]; s < fan_start_[x + 1]; ++s) {
    const int32_t t = fan_tris_[s];
    if (removed[t]) continue;
    const Tri& f = tris[t];
    if (f[0] != y && f[1] != y && f[2] != y) continue;
    if (shared == 2) return false;
    for (int32_t w : f)
      if (w != x && w != y) apex[shared] = w;
    ++shared;
  }
  if (shared != (rim_edge ? 1 : 2)) return false;
  int32_t common = 0;
  for (int32_t s = fan_start_[y]; s < fan_start_[y + 1]; ++s) {
    const int32_t t = fan_tris_[s];
    if (removed[t]) continue;
    if (band_.labels[t] != lab) return false;
    for (int32_t w : tris[t]) {
      if (w == x || w == y || neighbour_mark_[w] != mark_value_) continue;
      if (w != apex[0] && w != apex[1]) return false;
      neighbour_mark_[w] = mark_value_ - 1;  // counted once
      ++common;
    }
  }
  if (common != shared) return false;
  // No chord and no triangle between rim vertices (x's other rim neighbour becomes y's
  // rim neighbour); inner vertices stay off the plane.
  int32_t x_prev = -1, x_next = -1;
  if (rim_edge) {
    const int32_t nr = static_cast<int32_t>(band_.rim.size());
    x_prev = band_.rim[(rim_pos_[x] + nr - 1) % nr];
    x_next = band_.rim[(rim_pos_[x] + 1) % nr];
  }
  if (on_any_rim(y))
    for (int32_t s = fan_start_[x]; s < fan_start_[x + 1]; ++s) {
      const int32_t t = fan_tris_[s];
      if (removed[t]) continue;
      for (int32_t w : tris[t]) {
        if (w == x || w == y || w == apex[0] || w == apex[1] || w == x_prev || w == x_next)
          continue;
        if (on_any_rim(w)) return false;
      }
    }
  if (!on_rim_[y]) {
    const double dp = height(p);
    if (dp > -0.05 * rim_edge_mean_ && dp > height(pts[y]) && dp > height(pts[x])) return false;
  }
  // Geometry: no triangle turns over or degenerates; the smallest angle does not drop
  // below min(before, good).
  const double cmax = std::cos(p_.normal_change_deg * M_PI / 180.0);
  double before = 180.0, after = 180.0;
  auto check_fan = [&](int32_t v) {
    for (int32_t s = fan_start_[v]; s < fan_start_[v + 1]; ++s) {
      const int32_t t = fan_tris_[s];
      if (removed[t]) continue;
      const Tri& f = tris[t];
      const bool has_x = f[0] == x || f[1] == x || f[2] == x;
      const bool has_y = f[0] == y || f[1] == y || f[2] == y;
      if (v == y && has_x) continue;  // seen from x
      before = std::min(before, quality(t));
      if (has_x && has_y) continue;  // disappears
      Vec3 q[3];
      for (int c = 0; c < 3; ++c) q[c] = (f[c] == x || f[c] == y) ? p : pts[f[c]];
      const Vec3 n_old = normal(t), n_new = (q[1] - q[0]).cross(q[2] - q[0]);
      const double nn = n_old.norm() * n_new.norm();
      if (!(nn > 0.0) || n_old.dot(n_new) < cmax * nn) return false;
      after = std::min(after, fast_min_angle_deg(q[0], q[1], q[2]));
    }
    return true;
  };
  if (!check_fan(x)) return false;
  if (moves_y && !check_fan(y)) return false;
  if (!(after >= std::min(before, p_.good_angle_deg))) return false;
  if (rim_edge) {
    // The merged rim edges stay shorter than the split bound (no collapse–split cycle).
    const Vec3& far = pts[x_prev == y ? x_next : x_prev];
    const int32_t nr = static_cast<int32_t>(band_.rim.size());
    const int32_t y_other = band_.rim[(rim_pos_[y] + (x_prev == y ? nr - 1 : 1)) % nr];
    if ((far - p).norm() > p_.long_rim_edge * rim_edge_mean_ ||
        (moves_y && (pts[y_other] - p).norm() > p_.long_rim_edge * rim_edge_mean_))
      return false;
  }
  if (on_rim_[x] && !rim_simple_after(x, y, p)) return false;
  // Apply.
  for (int32_t v : {x, y})
    for (int32_t s = fan_start_[v]; s < fan_start_[v + 1]; ++s) {
      const int32_t t = fan_tris_[s];
      if (removed[t]) continue;
      for (int32_t w : tris[t]) touched_[w] = fan_round_;
    }
  for (int32_t s = fan_start_[x]; s < fan_start_[x + 1]; ++s) {
    const int32_t t = fan_tris_[s];
    if (removed[t]) continue;
    Tri& f = tris[t];
    if (f[0] == y || f[1] == y || f[2] == y) {
      band_.triangle_removed[t] = 1;
      continue;
    }
    for (int32_t& w : f)
      if (w == x) w = y;
    band_.triangle_changed[t] = 1;
  }
  if (moves_y) band_.vertex_moved[y] = 1;
  pts[y] = p;
  band_.vertex_removed[x] = 1;
  if (on_rim_[x]) {
    band_.rim.erase(band_.rim.begin() + rim_pos_[x]);
    rim_pos_[x] = -1;
    renumber_rim();
  }
  ++ops_;
  return true;
}

// Flip of the edge t[i] – t[i+1] between t and its twin.
bool BandRemesher::try_flip(int32_t t, int i) {
  if (band_.triangle_removed[t]) return false;
  const auto& x = band_.points;
  const Tri f = band_.triangles[t];
  const int32_t a = f[i], b = f[(i + 1) % 3], c = f[(i + 2) % 3];
  for (int32_t v : f)
    if (touched_[v] == fan_round_) return false;
  const int32_t u = twin(t, a, b);
  if (u < 0 || band_.labels[u] != band_.labels[t]) return false;
  int32_t d = -1;
  for (int32_t w : band_.triangles[u])
    if (w != a && w != b) d = w;
  if (d < 0 || d == c || touched_[d] == fan_round_) return false;
  if (on_any_rim(c) && on_any_rim(d)) return false;  // a chord between rim vertices
  if (edge_exists(c, d)) return false;
  // An inner vertex keeps at least three triangles.
  for (int32_t v : {a, b}) {
    int32_t val = 0;
    for (int32_t s = fan_start_[v]; s < fan_start_[v + 1]; ++s)
      val += !band_.triangle_removed[fan_tris_[s]];
    if (!on_rim_[v] && !band_.frozen[v] && val <= 3) return false;
  }
  const Vec3 nt = normal(t), nu = normal(u);
  const double cmax = std::cos(p_.flip_normal_deg * M_PI / 180.0);
  if (nt.dot(nu) < cmax * nt.norm() * nu.norm()) return false;
  const Vec3 n1 = (x[d] - x[a]).cross(x[c] - x[a]);
  const Vec3 n2 = (x[b] - x[d]).cross(x[c] - x[d]);
  for (const Vec3* nn : {&n1, &n2})
    for (const Vec3* no : {&nt, &nu}) {
      const double l = nn->norm() * no->norm();
      if (!(l > 0.0) || nn->dot(*no) < cmax * l) return false;
    }
  const double before = std::min(quality(t), quality(u));
  const double after =
      std::min(fast_min_angle_deg(x[a], x[d], x[c]), fast_min_angle_deg(x[d], x[b], x[c]));
  if (!(after > before + 0.1)) return false;
  band_.triangles[t] = {a, d, c};
  band_.triangles[u] = {d, b, c};
  band_.triangle_changed[t] = band_.triangle_changed[u] = 1;
  for (int32_t v : {a, b, c, d}) touched_[v] = fan_round_;
  ++ops_;
  return true;
}

// Move of vertex v to p (inner vertices anywhere off the plane, rim vertices in it).
bool BandRemesher::try_move(int32_t v, const Vec3& p) {
  if (band_.frozen[v] || band_.vertex_removed[v]) return false;
  auto& pts = band_.points;
  if (!on_rim_[v]) {
    const double dp = height(p);
    if (dp > -0.05 * rim_edge_mean_ && dp > height(pts[v])) return false;
  }
  const double cmax = std::cos(p_.normal_change_deg * M_PI / 180.0);
  double before = 180.0, after = 180.0;
  for (int32_t s = fan_start_[v]; s < fan_start_[v + 1]; ++s) {
    const int32_t t = fan_tris_[s];
    if (band_.triangle_removed[t]) continue;
    const Tri& f = band_.triangles[t];
    before = std::min(before, quality(t));
    Vec3 q[3];
    for (int c = 0; c < 3; ++c) q[c] = f[c] == v ? p : pts[f[c]];
    const Vec3 n_old = normal(t), n_new = (q[1] - q[0]).cross(q[2] - q[0]);
    const double nn = n_old.norm() * n_new.norm();
    if (!(nn > 0.0) || n_old.dot(n_new) < cmax * nn) return false;
    after = std::min(after, fast_min_angle_deg(q[0], q[1], q[2]));
  }
  if (!(after > before + 1e-9)) return false;
  if (on_rim_[v] && !rim_simple_after(v, -1, p)) return false;
  pts[v] = p;
  band_.vertex_moved[v] = 1;
  ++ops_;
  return true;
}

// Split of the long rim edge x → y (consecutive in the rim) at its midpoint, which lies
// in the plane: the wall triangle on it becomes two.
bool BandRemesher::try_split_rim_edge(int32_t x, int32_t y) {
  if (touched_[x] == fan_round_ || touched_[y] == fan_round_) return false;
  auto& pts = band_.points;
  int32_t t = -1;
  for (int32_t s = fan_start_[x]; s < fan_start_[x + 1]; ++s) {
    const int32_t u = fan_tris_[s];
    if (band_.triangle_removed[u]) continue;
    const Tri& f = band_.triangles[u];
    if (f[0] == y || f[1] == y || f[2] == y) {
      if (t >= 0) return false;  // not a border edge
      t = u;
    }
  }
  if (t < 0) return false;
  const Tri f = band_.triangles[t];
  int i = 0;
  while (!((f[i] == x && f[(i + 1) % 3] == y) || (f[i] == y && f[(i + 1) % 3] == x))) ++i;
  const int32_t a = f[i], b = f[(i + 1) % 3], v = f[(i + 2) % 3];
  if (touched_[v] == fan_round_) return false;
  const Vec3 m = 0.5 * (pts[a] + pts[b]);
  const double before = quality(t);
  const double after =
      std::min(fast_min_angle_deg(pts[a], m, pts[v]), fast_min_angle_deg(m, pts[b], pts[v]));
  if (!(after >= std::min(before, p_.good_angle_deg))) return false;
  const int32_t nm = static_cast<int32_t>(pts.size());
  pts.push_back(m);
  on_rim_.push_back(1);
  band_.frozen.push_back(0);
  band_.vertex_removed.push_back(0);
  neighbour_mark_.push_back(0);
  band_.vertex_moved.push_back(1);
  touched_.push_back(fan_round_);
  rim_pos_.push_back(-1);
  band_.triangles[t] = {a, nm, v};
  band_.triangle_changed[t] = 1;
  band_.triangles.push_back({nm, b, v});
  band_.labels.push_back(band_.labels[t]);
  band_.triangle_removed.push_back(0);
  band_.triangle_changed.push_back(1);
  // Into the ring between x and y.
  const int32_t nr = static_cast<int32_t>(band_.rim.size());
  const int32_t px = rim_pos_[x], py = rim_pos_[y];
  const int32_t at = (px + 1) % nr == py ? px + 1 : py + 1;
  band_.rim.insert(band_.rim.begin() + at, nm);
  renumber_rim();
  for (int32_t w : {x, y, v}) touched_[w] = fan_round_;
  ++ops_;
  return true;
}

}  // namespace arbor::detail
