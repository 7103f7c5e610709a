// Truncation (truncate_surface, outlets/truncate.h): the loop of each cut and the tip
// beyond it, the planar rim, the band next to each rim handed to remesh_band, and the
// compaction of the result into a new mesh.
#include "outlets/truncate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/plane_geometry.h"
#include "core/vertex_grid.h"
#include "outlets/band_remesh.h"

namespace arbor {

BandRemeshParams band_remesh_params(const TruncateParams& p) {
  BandRemeshParams b;
  b.passes = p.band_passes;
  b.rim_edge = p.band_rim_edge;
  b.long_rim_edge = p.band_long_rim_edge;
  b.short_edge = p.band_short_edge;
  b.good_angle_deg = p.band_good_angle_deg;
  b.work_below_deg = p.band_work_below_deg;
  b.flip_normal_deg = p.band_flip_normal_deg;
  b.normal_change_deg = p.band_normal_change_deg;
  return b;
}

namespace detail {

inline std::string format_point(const Vec3& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

/// Where a vertex of a loop triangle ends up: kept, moved onto the plane, or removed.
enum VertexClass : char { kKept = 0, kOnPlane = 1, kRemoved = 2 };

/// All per-cut work, with scratch arrays sized once for the whole mesh. Vertex ids of the
/// "combined" mesh are the input's vertices, then the new points (new_points_) after them.
class Truncator {
 public:
  Truncator(const TriMesh& m, const Topology& topo, const TruncateParams& p);
  CutResult run(const std::vector<CutPlane>& cuts_in);

 private:
  // --- the current cut's plane
  Vec3 plane_point_, plane_normal_;
  /// Signed distance of input vertex v from the plane (> 0: beyond, on the tip's side).
  double height(int32_t v) const { return plane_normal_.dot(mesh_.points[v] - plane_point_); }
  bool beyond(int32_t v) const { return height(v) > 0.0; }
  /// The half-edge of triangle t that crosses the plane from the kept side out, or -1.
  int32_t exit_half_edge(int32_t t) const {
    for (int i = 0; i < 3; ++i) {
      const int32_t h = 3 * t + i;
      if (!beyond(he_origin(mesh_, h)) && beyond(he_target(mesh_, h))) return h;
    }
    return -1;
  }
  /// Where half-edge h crosses the plane (projected onto it).
  Vec3 crossing_point(int32_t h) const {
    const int32_t a = he_origin(mesh_, h), b = he_target(mesh_, h);
    const double da = height(a), db = height(b);
    const double t = da / (da - db);
    Vec3 x = mesh_.points[a] + t * (mesh_.points[b] - mesh_.points[a]);
    return x - plane_normal_ * plane_normal_.dot(x - plane_point_);
  }
  /// The fraction of half-edge h, from its origin, at which it crosses the plane.
  double crossing_fraction(int32_t h) const {
    const double da = height(he_origin(mesh_, h)), db = height(he_target(mesh_, h));
    return da / (da - db);
  }

  // --- loop finding and the removed tip (truncate_loop.cpp)
  bool find_loop(int32_t k, const CutPlane& cut, std::string& why);
  bool flood(int32_t k, double radius, std::string& why);

  // --- the planar rim (truncate_rim.cpp)
  bool shape_rim(int32_t k, std::string& why);
  bool shape_rim_once(int32_t k, bool allow_moves, std::string& why);
  void merge_short_rim_edges(int32_t k);
  char vertex_class(int32_t v, int32_t k) const {
    return vertex_owner_[v] == k ? vertex_class_[v]
                                 : static_cast<char>(beyond(v) ? kRemoved : kKept);
  }
  // Fragments of loop triangle t (index i in the loop): point refs >= 0 are vertices,
  // < 0 are crossing points -(j+1) of loop edge j. Returns the count of triangles.
  int fragments(int32_t k, int32_t i, std::array<int32_t, 6>& out) const;
  Vec3 ref_pos(int32_t r) const { return r >= 0 ? positions_[r] : crossing_points_[-r - 1]; }
  /// The smallest angle of the kept triangles around vertex v as the rim stands.
  double fan_quality(int32_t k, int32_t v) const;

  // --- the bands next to the rims (truncate.cpp; the remeshing is remesh_band's)
  void improve_bands(const std::vector<CutPlane>& cuts);
  bool improve_band(int32_t a, const CutPlane& cut);
  Vec3 combined_position(int32_t g) const {
    return g < mesh_.num_vertices() ? positions_[g] : new_points_[g - mesh_.num_vertices()];
  }
  int32_t band_local(int32_t g);
  void band_add_triangle(const Tri& f, int32_t label, int32_t source);
  CutResult compact();

  const TriMesh& mesh_;
  const Topology& topo_;
  TruncateParams params_;
  VertexGrid vertex_grid_;
  double slab_half_width_ = 0.0;  // the longest edge: loop seeds lie this near the plane

  // Per input triangle.
  std::vector<int32_t> trace_stamp_;   // the last cut whose loop tracing visited it
  std::vector<int32_t> loop_owner_;    // the cut whose loop crosses it, or -1
  std::vector<int32_t> loop_index_;    // its index in that loop
  std::vector<int32_t> flood_stamp_;   // 2k: removed side of cut k reached it; 2k+1: kept side
  std::vector<int32_t> fan_stamp_;     // visited by the fan_stamp_next_-th rim edge gathering
  int32_t fan_stamp_next_ = 0;
  std::vector<int32_t> fan_taken_by_;  // cut k whose rim merge copied it into rim_fragments_
  std::vector<int32_t> taken_fan_tris_;  // the current cut's such triangles
  std::vector<char> removed_;            // dropped from the result (cut, tip, or replaced)
  // Per input vertex.
  std::vector<int32_t> vertex_owner_;     // the cut whose loop triangle holds it, or -1
  std::vector<char> vertex_class_;        // VertexClass, for vertices of loop triangles
  std::vector<double> best_move_fraction_;  // shortest move onto the plane (edge fraction)
  std::vector<int32_t> best_move_crossing_;  // the loop crossing it moves to
  std::vector<Vec3> positions_;              // input positions, moved ones on the plane

  // Loops of all cuts, flat: exit half-edges (kept → removed) of the loop triangles, in order.
  std::vector<int32_t> loop_half_edges_, loop_begin_, loop_end_;
  std::vector<int32_t> candidate_half_edges_;
  std::vector<int32_t> removed_queue_, kept_queue_;
  std::vector<int32_t> removed_region_;  // the tip of the current cut

  // The current cut's loop (index i = crossing edge i = exit of loop triangle i).
  std::vector<int32_t> loop_tris_, loop_kept_ends_, loop_removed_ends_;
  std::vector<double> loop_crossing_t_;  // crossing fraction from the kept end
  std::vector<Vec3> crossing_points_;    // exactly on the plane
  std::vector<int32_t> rim_refs_;        // the rim, as point refs (see fragments)
  // Kept triangles near the rim: 3 refs and the input triangle whose label they carry.
  std::vector<std::array<int32_t, 4>> rim_fragments_;
  std::vector<std::array<int32_t, 2>> near_rim_edges_, rim_edges_;

  // The bands.
  std::vector<int32_t> band_local_id_;  // combined vertex id → band-local id, or -1
  std::vector<int32_t> rim_owner_;      // combined vertex id → the rim holding it, or -1
  std::vector<int32_t> band_stamp_;     // input triangle → the last band that took it
  BandRemeshParams band_params_;
  BandMesh band_;
  std::vector<int32_t> band_global_;  // band-local → combined vertex id (-1: new)
  std::vector<int32_t> band_source_;  // band triangle → input triangle t, or -1 − new triangle

  // Output accumulation.
  std::vector<Vec3> new_points_;
  std::vector<Tri> new_tris_;
  std::vector<int32_t> new_labels_;
  std::vector<char> new_dead_;
  std::vector<int32_t> rim_tris_begin_, rim_tris_end_;  // per rim: its range in new_tris_
  std::vector<std::vector<int32_t>> rims_;              // combined vertex ids
  std::vector<int32_t> accepted_;
  std::vector<std::string> rejected_;
  std::vector<int32_t> rejected_index_;
  std::vector<std::string> rejected_reason_;
};

bool Truncator::find_loop(int32_t k, const CutPlane& cut, std::string& why) {
  const double rs = params_.loop_radius_factor * cut.radius + vertex_grid_.cell;
  const double rl = std::max(params_.trace_radius_factor, params_.loop_radius_factor) * cut.radius;
  const double slab = std::min(slab_half_width_, rs);
  const VertexGrid& g = vertex_grid_;
  const int64_t i0 = g.cell_of(plane_point_.x() - rs, g.origin.x(), g.nx),
                i1 = g.cell_of(plane_point_.x() + rs, g.origin.x(), g.nx);
  const int64_t j0 = g.cell_of(plane_point_.y() - rs, g.origin.y(), g.ny),
                j1 = g.cell_of(plane_point_.y() + rs, g.origin.y(), g.ny);
  const int64_t k0 = g.cell_of(plane_point_.z() - rs, g.origin.z(), g.nz),
                k1 = g.cell_of(plane_point_.z() + rs, g.origin.z(), g.nz);
  const double half_diag = 0.8661 * g.cell;
  candidate_half_edges_.clear();
  std::vector<std::array<int32_t, 2>> cands;  // [begin, end) in candidate_half_edges_
  int seeds = 0;
  for (int64_t kk = k0; kk <= k1; ++kk)
    for (int64_t jj = j0; jj <= j1; ++jj)
      for (int64_t ii = i0; ii <= i1; ++ii) {
        const Vec3 cc = g.origin + g.cell * Vec3(ii + 0.5, jj + 0.5, kk + 0.5);
        if (std::abs(plane_normal_.dot(cc - plane_point_)) > half_diag + slab) continue;
        if ((cc - plane_point_).norm() > half_diag + rs) continue;
        const int64_t cell = ii + g.nx * (jj + g.ny * kk);
        for (int32_t s = g.start[cell]; s < g.start[cell + 1]; ++s) {
          const int32_t v = g.items[s];
          if (topo_.vertex_out[v] < 0) continue;
          const double dv = height(v);
          if (std::abs(dv) > slab || (mesh_.points[v] - plane_point_).norm() > rs) continue;
          for_each_outgoing(mesh_, topo_, v, [&](int32_t h) {
            if (beyond(he_target(mesh_, h)) == (dv > 0.0)) return;
            const int32_t t0 = he_face(h);
            if (trace_stamp_[t0] == k) return;
            ++seeds;
            // Trace the loop through t0; stop beyond rl or on a triangle an aborted
            // trace of this cut already visited.
            const int32_t begin = static_cast<int32_t>(candidate_half_edges_.size());
            int32_t t = t0;
            bool ok = false;
            for (;;) {
              if (trace_stamp_[t] == k) break;
              trace_stamp_[t] = k;
              const int32_t e = exit_half_edge(t);
              if (e < 0) break;
              if ((crossing_point(e) - plane_point_).norm() > rl) break;
              candidate_half_edges_.push_back(e);
              const int32_t o = topo_.opposite[e];
              if (o < 0) break;
              t = he_face(o);
              if (t == t0) {
                ok = true;
                break;
              }
            }
            if (ok)
              cands.push_back({begin, static_cast<int32_t>(candidate_half_edges_.size())});
            else
              candidate_half_edges_.resize(begin);
          });
        }
      }
  if (seeds == 0) {
    why = "the plane does not meet the surface within " + std::to_string(rs) + " of the point";
    return false;
  }
  Vec3 e1, e2;
  plane_basis(plane_normal_, e1, e2);
  int best = -1;
  double best_max = 1e300;
  for (size_t ci = 0; ci < cands.size(); ++ci) {
    const auto [b, e] = cands[ci];
    double wind = 0.0, dmin = 1e300, dsum = 0.0;
    Eigen::Vector2d prev;
    for (int32_t q = b; q <= e; ++q) {
      const Vec3 x = crossing_point(candidate_half_edges_[q == e ? b : q]) - plane_point_;
      const Eigen::Vector2d cur(e1.dot(x), e2.dot(x));
      if (q > b) wind += std::atan2(prev.x() * cur.y() - prev.y() * cur.x(), prev.dot(cur));
      prev = cur;
      dmin = std::min(dmin, x.norm());
      if (q > b) dsum += x.norm();
    }
    if (std::abs(wind) < M_PI || dmin > params_.loop_radius_factor * cut.radius) continue;
    // Of the loops around the point, the one whose mean distance is nearest the radius.
    const double score = std::abs(dsum / (e - b) - cut.radius);
    if (score < best_max) best_max = score, best = static_cast<int>(ci);
  }
  if (best < 0) {
    why = "no loop of the plane with the surface encircles the point within " +
          std::to_string(params_.loop_radius_factor) + " radii (" + std::to_string(cands.size()) +
          " closed loops nearby)";
    return false;
  }
  loop_begin_[k] = static_cast<int32_t>(loop_half_edges_.size());
  loop_half_edges_.insert(loop_half_edges_.end(), candidate_half_edges_.begin() + cands[best][0],
                  candidate_half_edges_.begin() + cands[best][1]);
  loop_end_[k] = static_cast<int32_t>(loop_half_edges_.size());
  return true;
}

bool Truncator::flood(int32_t k, double radius, std::string& why) {
  const int32_t sr = 2 * k, sk = 2 * k + 1;  // stamps of the removed and kept floods
  removed_queue_.clear();
  kept_queue_.clear();
  auto visit = [&](int32_t nb, bool removed_side) -> int {
    if (loop_owner_[nb] == k) return 0;
    const int32_t mine = removed_side ? sr : sk, other = removed_side ? sk : sr;
    if (flood_stamp_[nb] == mine) return 0;
    if (flood_stamp_[nb] == other) return 1;  // both sides meet: the loop does not separate
    if (removed_side && loop_owner_[nb] >= 0) return 2 + loop_owner_[nb];
    flood_stamp_[nb] = mine;
    (removed_side ? removed_queue_ : kept_queue_).push_back(nb);
    return 0;
  };
  auto fail = [&](int code) {
    if (code == 1)
      why = "the loop does not separate the surface (a handle or a second crossing of the tube)";
    else
      why = "the part beyond the plane contains cut " + std::to_string(code - 2);
    return false;
  };
  for (int32_t q = loop_begin_[k]; q < loop_end_[k]; ++q) {
    const int32_t t = he_face(loop_half_edges_[q]);
    for (int i = 0; i < 3; ++i) {
      const int32_t h = 3 * t + i;
      const bool sa = beyond(he_origin(mesh_, h)), sb = beyond(he_target(mesh_, h));
      if (sa != sb) continue;
      const int32_t o = topo_.opposite[h];
      if (o < 0) continue;
      if (const int code = visit(he_face(o), sa)) return fail(code);
    }
  }
  // A tip is at most a hemisphere-capped tube of max_tip_length radii: its area bounds
  // the removed part (and the cost of a plane that would cut off a whole branch).
  const double max_area = (2.0 + 2.0 * params_.max_tip_length) * M_PI * radius * radius;
  double area = 0.0;
  size_t hr = 0, hk = 0;
  for (;;) {
    if (hr == removed_queue_.size()) break;
    if (params_.max_tip_length > 0.0 && area > max_area) {
      std::ostringstream os;
      os << "the part beyond the plane is larger than a tip (area above " << max_area
         << ", a tube of " << params_.max_tip_length << " radii: a junction or a whole branch?)";
      why = os.str();
      return false;
    }
    area += triangle_area(mesh_, removed_queue_[hr]);
    if (hk == kept_queue_.size()) {
      why =
          "the part beyond the plane is larger than the part kept (normal pointing the wrong way?)";
      return false;
    }
    for (int side_i = 0; side_i < 2; ++side_i) {
      const bool rem = side_i == 0;
      const int32_t t = rem ? removed_queue_[hr++] : kept_queue_[hk++];
      for (int i = 0; i < 3; ++i) {
        const int32_t o = topo_.opposite[3 * t + i];
        if (o < 0) continue;
        if (const int code = visit(he_face(o), rem)) return fail(code);
      }
    }
  }
  // Caps of an earlier run (labels >= 2) are outlets already: never cut or removed.
  if (mesh_.has_labels()) {
    for (int32_t q = loop_begin_[k]; q < loop_end_[k]; ++q)
      if (mesh_.face_labels[he_face(loop_half_edges_[q])] >= 2) {
        why = "the plane cuts the cap labelled " +
              std::to_string(mesh_.face_labels[he_face(loop_half_edges_[q])]) + " of the input";
        return false;
      }
    for (int32_t t : removed_queue_)
      if (mesh_.face_labels[t] >= 2) {
        why = "the part beyond the plane holds the cap labelled " +
              std::to_string(mesh_.face_labels[t]) + " of the input";
        return false;
      }
  }
  removed_region_ = removed_queue_;
  return true;
}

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
    if (f < best_move_fraction_[v] || (f == best_move_fraction_[v] && lex_less(crossing_points_[i], crossing_points_[best_move_crossing_[v]])))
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
  auto on_plane_ref = [&](int32_t r) { return r < 0 || (vertex_owner_[r] == k && vertex_class_[r] == kOnPlane); };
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
      for (int e = 0; e < 3; ++e) near_rim_edges_.push_back({fr[3 * s + e], fr[3 * s + (e + 1) % 3]});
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
        !std::binary_search(near_rim_edges_.begin(), near_rim_edges_.end(), std::array<int32_t, 2>{e[1], e[0]}))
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
        why =
            "the rim is not a simple polygon in the plane near " + format_point(ref_pos(rim_refs_[s]));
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
    for (int s = 0; s < n; ++s) rim_fragments_.push_back({fr[3 * s], fr[3 * s + 1], fr[3 * s + 2], loop_tris_[i]});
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
  loop_tris_.resize(m), loop_kept_ends_.resize(m), loop_removed_ends_.resize(m), loop_crossing_t_.resize(m), crossing_points_.resize(m);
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
    for (int32_t v : mesh_.triangles[loop_tris_[i]]) positions_[v] = mesh_.points[v], vertex_class_[v] = kKept;
  return false;
}

Truncator::Truncator(const TriMesh& m, const Topology& topo, const TruncateParams& p)
    : mesh_(m), topo_(topo), params_(p) {
  const int32_t nt = m.num_triangles(), nv = m.num_vertices();
  trace_stamp_.assign(nt, -1);
  loop_owner_.assign(nt, -1);
  flood_stamp_.assign(nt, -1);
  loop_index_.assign(nt, -1);
  fan_stamp_.assign(nt, -1);
  fan_taken_by_.assign(nt, -1);
  removed_.assign(nt, 0);
  vertex_owner_.assign(nv, -1);
  vertex_class_.assign(nv, kKept);
  best_move_fraction_.assign(nv, 0.0);
  best_move_crossing_.assign(nv, -1);
  positions_ = m.points;
}

// ---------------------------------------------------------------------------------------
// Bands. Each rim's band (its cut triangles plus band_rings rings of the kept wall) is
// copied into band_ (local numbering), remeshed there by remesh_band, and written back:
// the band's changed triangles are dropped and their new versions appended before the
// compaction. Vertices of the band with a triangle outside it are frozen by remesh_band,
// so nothing outside the band changes.

int32_t Truncator::band_local(int32_t g) {
  if (band_local_id_[g] < 0) {
    band_local_id_[g] = static_cast<int32_t>(band_global_.size());
    band_global_.push_back(g);
    band_.points.push_back(combined_position(g));
  }
  return band_local_id_[g];
}

void Truncator::band_add_triangle(const Tri& f, int32_t label, int32_t source) {
  band_.triangles.push_back({band_local(f[0]), band_local(f[1]), band_local(f[2])});
  band_.labels.push_back(label);
  band_source_.push_back(source);
}

bool Truncator::improve_band(int32_t a, const CutPlane& cut) {
  band_.plane_point = cut.point;
  band_.plane_normal = cut.normal;
  band_global_.clear(), band_.points.clear(), band_.triangles.clear(), band_.labels.clear();
  band_source_.clear();
  const int32_t nv = mesh_.num_vertices();
  for (int32_t g : rims_[a]) band_local(g);
  for (int32_t q = rim_tris_begin_[a]; q < rim_tris_end_[a]; ++q)
    if (!new_dead_[q]) band_add_triangle(new_tris_[q], new_labels_[q], -1 - q);
  // Rings of kept input triangles around the band's input vertices.
  size_t f0 = 0;
  for (int ring = 0; ring < params_.band_rings; ++ring) {
    const size_t f1 = band_global_.size();
    for (size_t v = f0; v < f1; ++v) {
      const int32_t g = band_global_[v];
      if (g >= nv) continue;
      for_each_outgoing(mesh_, topo_, g, [&](int32_t h) {
        const int32_t t = he_face(h);
        if (removed_[t] || band_stamp_[t] == a) return;
        band_stamp_[t] = a;
        band_add_triangle(mesh_.triangles[t], mesh_.has_labels() ? mesh_.face_labels[t] : 1, t);
      });
    }
    f0 = f1;
  }
  const size_t n_in = band_global_.size();
  band_.on_other_rim.assign(n_in, 0);
  for (size_t v = 0; v < n_in; ++v)
    if (rim_owner_[band_global_[v]] >= 0 && rim_owner_[band_global_[v]] != a)
      band_.on_other_rim[v] = 1;
  band_.rim.clear();
  for (int32_t g : rims_[a]) band_.rim.push_back(band_local_id_[g]);
  const bool changed = remesh_band(band_, band_params_) > 0;
  if (changed) {
    // Only the triangles that changed (rewritten, or a vertex moved) are replaced: the
    // others stay where they are in the mesh (memory order for the later passes).
    for (size_t t = 0; t < band_source_.size(); ++t) {
      if (!band_.triangle_changed[t]) continue;
      if (band_source_[t] >= 0)
        removed_[band_source_[t]] = 1;
      else
        new_dead_[-1 - band_source_[t]] = 1;
    }
    band_global_.resize(band_.points.size(), -1);
    for (size_t v = 0; v < band_global_.size(); ++v)
      if (band_global_[v] < 0 && !band_.vertex_removed[v]) {
        band_global_[v] = nv + static_cast<int32_t>(new_points_.size());
        new_points_.push_back(band_.points[v]);
      }
    for (size_t t = 0; t < band_.triangles.size(); ++t) {
      if (band_.triangle_removed[t] || !band_.triangle_changed[t]) continue;
      const Tri& f = band_.triangles[t];
      new_tris_.push_back({band_global_[f[0]], band_global_[f[1]], band_global_[f[2]]});
      new_labels_.push_back(band_.labels[t]);
      new_dead_.push_back(0);
    }
    for (size_t v = 0; v < band_global_.size(); ++v) {
      if (band_.vertex_removed[v] || band_.frozen[v]) continue;
      const int32_t g = band_global_[v];
      if (g < nv)
        positions_[g] = band_.points[v];
      else
        new_points_[g - nv] = band_.points[v];
    }
    rims_[a].clear();
    for (int32_t v : band_.rim) rims_[a].push_back(band_global_[v]);
  }
  for (int32_t g : band_global_)
    if (g >= 0 && static_cast<size_t>(g) < band_local_id_.size()) band_local_id_[g] = -1;
  return changed;
}

void Truncator::improve_bands(const std::vector<CutPlane>& cuts) {
  if (params_.band_passes <= 0 || rims_.empty()) return;
  const int32_t nall = mesh_.num_vertices() + static_cast<int32_t>(new_points_.size());
  band_local_id_.assign(nall, -1);
  rim_owner_.assign(nall, -1);
  for (size_t a = 0; a < rims_.size(); ++a)
    for (int32_t g : rims_[a]) rim_owner_[g] = static_cast<int32_t>(a);
  band_stamp_.assign(mesh_.num_triangles(), -1);
  band_params_ = band_remesh_params(params_);
  for (size_t a = 0; a < rims_.size(); ++a)
    if (cuts[accepted_[a]].improve_band) improve_band(static_cast<int32_t>(a), cuts[accepted_[a]]);
}

CutResult Truncator::run(const std::vector<CutPlane>& cuts_in) {
  const int32_t nc = static_cast<int32_t>(cuts_in.size());
  std::vector<CutPlane> cuts = cuts_in;
  for (int32_t k = 0; k < nc; ++k) {
    CutPlane& c = cuts[k];
    const std::string where = "truncate_surface: cut " + std::to_string(k);
    if (!c.point.allFinite()) throw InvalidInput(where + ": the point is not finite");
    if (!c.normal.allFinite() || c.normal.norm() == 0.0)
      throw InvalidInput(where + ": the normal is zero or not finite");
    if (!(c.radius > 0.0) || !std::isfinite(c.radius))
      throw InvalidInput(where + ": the radius must be positive, got " + std::to_string(c.radius));
    c.normal.normalize();
  }
  // One pass over the mesh shared by all cuts: edge lengths and the vertex grid.
  double sum = 0.0, lmax = 0.0;
  for (const Tri& f : mesh_.triangles)
    for (int i = 0; i < 3; ++i) {
      const double l = (mesh_.points[f[i]] - mesh_.points[f[(i + 1) % 3]]).norm();
      sum += l;
      lmax = std::max(lmax, l);
    }
  const double mean_edge = sum / std::max<size_t>(1, 3 * mesh_.triangles.size());
  double cell = 1.5 * mean_edge;
  if (nc > 0) {
    std::vector<double> r(nc);
    for (int32_t k = 0; k < nc; ++k) r[k] = cuts[k].radius;
    std::nth_element(r.begin(), r.begin() + nc / 2, r.end());
    cell = std::max(cell, 0.5 * r[nc / 2]);
  }
  if (!(cell > 0.0)) cell = 1.0;
  vertex_grid_ = build_vertex_grid(mesh_, cell);
  slab_half_width_ = lmax;

  loop_begin_.assign(nc, 0);
  loop_end_.assign(nc, 0);
  std::vector<char> status(nc, 0);  // 1 = loop found and free of conflicts
  auto reject = [&](int32_t k, const std::string& why) {
    rejected_.push_back("cut " + std::to_string(k) + " at " + format_point(cuts[k].point) + ": " +
                        why);
    rejected_index_.push_back(k);
    rejected_reason_.push_back(why);
  };
  std::vector<std::string> reasons(nc);
  // Phase 1: the loop of every cut, and conflicts between loops.
  for (int32_t k = 0; k < nc; ++k) {
    plane_point_ = cuts[k].point, plane_normal_ = cuts[k].normal;
    std::string why;
    if (!find_loop(k, cuts[k], why)) {
      reasons[k] = why;
      continue;
    }
    int32_t other = -1;
    for (int32_t q = loop_begin_[k]; q < loop_end_[k] && other < 0; ++q) {
      const int32_t t = he_face(loop_half_edges_[q]);
      if (loop_owner_[t] >= 0) other = loop_owner_[t];
      for (int32_t v : mesh_.triangles[t])
        if (vertex_owner_[v] >= 0) other = vertex_owner_[v];
    }
    if (other >= 0) {
      reasons[k] = "its loop is too close to (shares triangles or vertices with) cut " +
                   std::to_string(other);
      continue;
    }
    for (int32_t q = loop_begin_[k]; q < loop_end_[k]; ++q) {
      const int32_t t = he_face(loop_half_edges_[q]);
      loop_owner_[t] = k;
      for (int32_t v : mesh_.triangles[t]) vertex_owner_[v] = k;
    }
    status[k] = 1;
  }
  // Phase 2: per cut, the removed region, then the planar rim.
  for (int32_t k = 0; k < nc; ++k) {
    if (!status[k]) continue;
    plane_point_ = cuts[k].point, plane_normal_ = cuts[k].normal;
    std::string why;
    if (!flood(k, cuts[k].radius, why) || !shape_rim(k, why)) {
      reasons[k] = why;
      status[k] = 0;
      continue;
    }
    // Commit: loop vertices' positions are in positions_ already; record new points, fragments.
    const int32_t m = static_cast<int32_t>(loop_tris_.size());
    std::vector<int32_t> xid(m, -1);
    auto ref_id = [&](int32_t r) {
      if (r >= 0) return r;
      const int32_t j = -r - 1;
      if (xid[j] < 0) {
        xid[j] = mesh_.num_vertices() + static_cast<int32_t>(new_points_.size());
        new_points_.push_back(crossing_points_[j]);
      }
      return xid[j];
    };
    rim_tris_begin_.push_back(static_cast<int32_t>(new_tris_.size()));
    for (const auto& f : rim_fragments_) {
      new_tris_.push_back({ref_id(f[0]), ref_id(f[1]), ref_id(f[2])});
      new_labels_.push_back(mesh_.has_labels() ? mesh_.face_labels[f[3]] : 1);
      new_dead_.push_back(0);
    }
    rim_tris_end_.push_back(static_cast<int32_t>(new_tris_.size()));
    for (int32_t i = 0; i < m; ++i) removed_[loop_tris_[i]] = 1;
    for (int32_t t : taken_fan_tris_) removed_[t] = 1;
    std::vector<int32_t> rim;
    rim.reserve(rim_refs_.size());
    for (int32_t r : rim_refs_) rim.push_back(ref_id(r));
    rims_.push_back(std::move(rim));
    accepted_.push_back(k);
    for (int32_t t : removed_region_) removed_[t] = 1;
  }
  for (int32_t k = 0; k < nc; ++k)
    if (!status[k]) reject(k, reasons[k]);
  improve_bands(cuts);
  return compact();
}

CutResult Truncator::compact() {
  // Build the result as a new mesh: kept triangles, then the fragments; vertices
  // compacted in their original order, new points after them.
  const int32_t nv = mesh_.num_vertices(), nt = mesh_.num_triangles();
  const int32_t nall = nv + static_cast<int32_t>(new_points_.size());
  std::vector<int32_t> map(nall, -1);
  for (int32_t t = 0; t < nt; ++t)
    if (!removed_[t])
      for (int32_t v : mesh_.triangles[t]) map[v] = 0;
  for (size_t i = 0; i < new_tris_.size(); ++i)
    if (!new_dead_[i])
      for (int32_t v : new_tris_[i]) map[v] = 0;
  CutResult res;
  int32_t next = 0;
  for (int32_t v = 0; v < nall; ++v)
    if (map[v] == 0) map[v] = next++;
  res.mesh.points.resize(next);
  for (int32_t v = 0; v < nall; ++v)
    if (map[v] >= 0) res.mesh.points[map[v]] = v < nv ? positions_[v] : new_points_[v - nv];
  res.mesh.triangles.reserve(nt + new_tris_.size());
  res.mesh.face_labels.reserve(nt + new_tris_.size());
  for (int32_t t = 0; t < nt; ++t) {
    if (removed_[t]) continue;
    const Tri& f = mesh_.triangles[t];
    res.mesh.triangles.push_back({map[f[0]], map[f[1]], map[f[2]]});
    res.mesh.face_labels.push_back(mesh_.has_labels() ? mesh_.face_labels[t] : 1);
  }
  for (size_t i = 0; i < new_tris_.size(); ++i) {
    if (new_dead_[i]) continue;
    const Tri& f = new_tris_[i];
    res.mesh.triangles.push_back({map[f[0]], map[f[1]], map[f[2]]});
    res.mesh.face_labels.push_back(new_labels_[i]);
  }
  for (auto& rim : rims_)
    for (int32_t& v : rim) v = map[v];
  res.rims = std::move(rims_);
  res.accepted = std::move(accepted_);
  res.rejected = std::move(rejected_);
  res.rejected_index = std::move(rejected_index_);
  res.rejected_reason = std::move(rejected_reason_);
  return res;
}

}  // namespace detail

CutResult truncate_surface(const TriMesh& closed, const Topology& topo,
                           const std::vector<CutPlane>& cuts, const TruncateParams& p) {
  validate_mesh(closed, "truncate_surface");
  if (topo.opposite.size() != 3 * closed.triangles.size() ||
      topo.vertex_out.size() != closed.points.size())
    throw InvalidInput("truncate_surface: the topology does not belong to the surface (" +
                       std::to_string(topo.opposite.size()) + " half-edges for " +
                       std::to_string(closed.triangles.size()) + " triangles)");
  for (size_t h = 0; h < topo.opposite.size(); ++h)
    if (topo.opposite[h] < 0) {
      const int32_t v = he_origin(closed, static_cast<int32_t>(h));
      throw InvalidInput("truncate_surface: the surface is open at vertex " + std::to_string(v) +
                         " " + detail::format_point(closed.points[v]));
    }
  if (p.band_rings < 0 || p.band_passes < 0)
    throw InvalidInput("truncate_surface: band_rings and band_passes must be >= 0, got " +
                       std::to_string(p.band_rings) + " and " + std::to_string(p.band_passes));
  if (!(p.band_rim_edge >= 0.0) || !(p.band_short_edge >= 0.0) ||
      !(p.band_long_rim_edge > 2.0 * p.band_rim_edge))
    throw InvalidInput(
        "truncate_surface: band edge bounds must satisfy band_rim_edge >= 0, band_short_edge >= 0 "
        "and band_long_rim_edge > 2 band_rim_edge (got " +
        std::to_string(p.band_rim_edge) + ", " + std::to_string(p.band_short_edge) + ", " +
        std::to_string(p.band_long_rim_edge) + ")");
  for (const double deg : {p.band_good_angle_deg, p.band_work_below_deg, p.band_flip_normal_deg,
                           p.band_normal_change_deg})
    if (!(deg > 0.0 && deg <= 90.0))
      throw InvalidInput("truncate_surface: band angles must be in (0, 90] degrees, got " +
                         std::to_string(deg));
  detail::Truncator tr(closed, topo, p);
  return tr.run(cuts);
}

}  // namespace arbor