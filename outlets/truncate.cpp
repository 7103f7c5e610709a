#include "outlets/truncate.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/plane_geometry.h"
#include "core/vertex_grid.h"

namespace arbor {
namespace {

std::string fmt_point(const Vec3& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

enum : char { kKept = 0, kOnPlane = 1, kRemoved = 2 };

// All per-cut work, with scratch arrays sized once for the whole mesh.
class Truncator {
 public:
  Truncator(const TriMesh& m, const Topology& topo, const TruncateParams& p)
      : m_(m), topo_(topo), p_(p) {
    const int32_t nt = m.num_triangles(), nv = m.num_vertices();
    tstamp_.assign(nt, -1);
    loop_owner_.assign(nt, -1);
    rstamp_.assign(nt, -1);
    loop_index_.assign(nt, -1);
    fstamp_.assign(nt, -1);
    replaced_.assign(nt, -1);
    removed_.assign(nt, 0);
    vowner_.assign(nv, -1);
    vstamp_.assign(nv, -1);
    cls_.assign(nv, kKept);
    best_f_.assign(nv, 0.0);
    best_e_.assign(nv, -1);
    pos_ = m.points;
  }

  CutResult run(const std::vector<CutPlane>& cuts_in);

 private:
  // --- per-cut plane state
  Vec3 c_, n_;
  double d(int32_t v) const { return n_.dot(m_.points[v] - c_); }
  bool side(int32_t v) const { return d(v) > 0.0; }
  int32_t exit_he(int32_t t) const {
    for (int i = 0; i < 3; ++i) {
      const int32_t h = 3 * t + i;
      if (!side(he_origin(m_, h)) && side(he_target(m_, h))) return h;
    }
    return -1;
  }
  Vec3 crossing(int32_t h) const {
    const int32_t a = he_origin(m_, h), b = he_target(m_, h);
    const double da = d(a), db = d(b);
    const double t = da / (da - db);
    Vec3 x = m_.points[a] + t * (m_.points[b] - m_.points[a]);
    return x - n_ * n_.dot(x - c_);
  }
  double crossing_t(int32_t h) const {
    const double da = d(he_origin(m_, h)), db = d(he_target(m_, h));
    return da / (da - db);
  }

  bool find_loop(int32_t k, const CutPlane& cut, std::string& why);
  bool flood(int32_t k, double radius, std::string& why);
  bool shape_rim(int32_t k, std::string& why);
  bool shape_rim_once(int32_t k, bool allow_moves, std::string& why);
  void merge_short_rim_edges(int32_t k);
  char vclass(int32_t v, int32_t k) const {
    return vowner_[v] == k ? cls_[v] : static_cast<char>(side(v) ? kRemoved : kKept);
  }
  // Fragments of loop triangle t (index i in the loop): point refs >= 0 are vertices,
  // < 0 are crossing points -(j+1) of loop edge j. Returns the count of triangles.
  int fragments(int32_t k, int32_t i, std::array<int32_t, 6>& out) const;
  Vec3 ref_pos(int32_t r) const { return r >= 0 ? pos_[r] : xpt_[-r - 1]; }
  double fan_quality(int32_t k, int32_t v) const;

  // --- band improvement next to the rims (after every cut is committed)
  void improve_bands(const std::vector<CutPlane>& cuts);
  bool improve_band(int32_t a, const CutPlane& cut);
  Vec3 gpos(int32_t g) const {
    return g < m_.num_vertices() ? pos_[g] : new_points_[g - m_.num_vertices()];
  }
  int32_t band_local(int32_t g);
  void band_add_tri(const Tri& f, int32_t label, int32_t src);
  void band_build_fans();
  int32_t band_twin(int32_t t, int32_t a, int32_t b) const;
  bool band_edge_exists(int32_t a, int32_t b) const;
  double band_min_angle(int32_t t) const;
  Vec3 band_normal(int32_t t) const;
  bool band_rim_simple_after(int32_t x, int32_t y, const Vec3& p) const;
  bool band_try_collapse(int32_t x, int32_t y, const Vec3& p);
  bool band_try_flip(int32_t t, int i);
  bool band_try_move(int32_t v, const Vec3& p);
  bool band_try_split_rim_edge(int32_t x, int32_t y);
  bool band_on_any_rim(int32_t v) const {
    return brim_[v] || (bg_[v] >= 0 && static_cast<size_t>(bg_[v]) < rim_owner_.size() &&
                        rim_owner_[bg_[v]] >= 0);
  }

  std::vector<int32_t> lid_, rim_owner_, bstamp_;
  std::vector<int32_t> nt_begin_, nt_end_;  // per rim: its range in new_tris_
  std::vector<char> new_dead_;
  // The band of the current rim: local vertices and triangles.
  Vec3 bn_ = Vec3::UnitZ(), bc_ = Vec3::Zero();
  double bh_ = 0.0;          // mean rim edge length of the band's rim
  std::vector<int32_t> bg_;  // local → combined vertex id
  std::vector<Vec3> bx_;
  std::vector<char> brim_, bfrozen_, bvdead_;
  std::vector<int32_t> bvstamp_, btouch_;
  int32_t bvstamp_next_ = 0, btouch_next_ = 0;
  std::vector<Tri> bt_;
  std::vector<int32_t> blab_, bsrc_;
  std::vector<char> bdead_;
  std::vector<int32_t> vt_start_, vt_items_;
  std::vector<int32_t> brimring_, brimpos_;
  std::vector<int32_t> bscratch_;
  std::vector<double> bq_;           // smallest angle per band triangle, refreshed once per pass
  std::vector<char> bmod_, bmoved_;  // triangle rewritten / vertex moved (written back)
  int64_t band_ops_ = 0;

  const TriMesh& m_;
  const Topology& topo_;
  TruncateParams p_;
  VertexGrid grid_;
  double slab_ = 0.0;

  std::vector<int32_t> tstamp_, loop_owner_, loop_index_, rstamp_, vowner_, vstamp_, best_e_;
  std::vector<char> removed_, cls_;
  std::vector<double> best_f_;
  std::vector<Vec3> pos_;

  // Loops of all cuts, flat: exit half-edges (K→R) of the loop triangles, in order.
  std::vector<int32_t> loop_he_, loop_begin_, loop_end_;
  std::vector<int32_t> cand_he_;
  std::vector<int32_t> qr_, qk_;
  std::vector<int32_t> region_tris_;  // removed region of the current cut

  // Current cut's loop geometry (index i = crossing edge i = exit of loop triangle i).
  std::vector<int32_t> lt_, lk_, lr_;  // triangle, kept end, removed end
  std::vector<double> lt_t_;           // parameter of the crossing from kept end
  std::vector<Vec3> xpt_;              // crossing points (exactly on the plane)
  std::vector<int32_t> rim_refs_;
  std::vector<std::array<int32_t, 4>> frag_;  // kept triangles near the rim: 3 refs + label source
  std::vector<int32_t> replaced_, replaced_list_;  // uncut triangles rewritten by rim merges
  std::vector<std::array<int32_t, 2>> edges_, rim_edges_;
  std::vector<int32_t> fstamp_;
  int32_t fstamp_next_ = 0;

  // Output accumulation.
  std::vector<Vec3> new_points_;
  std::vector<Tri> new_tris_;
  std::vector<int32_t> new_labels_;
  std::vector<std::vector<int32_t>> rims_;  // refs into the combined mesh
  std::vector<int32_t> accepted_;
  std::vector<std::string> rejected_;
  std::vector<int32_t> rejected_index_;
  std::vector<std::string> rejected_reason_;
};

bool Truncator::find_loop(int32_t k, const CutPlane& cut, std::string& why) {
  const double rs = p_.loop_radius_factor * cut.radius + grid_.cell;
  const double rl = std::max(p_.trace_radius_factor, p_.loop_radius_factor) * cut.radius;
  const double slab = std::min(slab_, rs);
  const VertexGrid& g = grid_;
  const int64_t i0 = g.cell_of(c_.x() - rs, g.origin.x(), g.nx),
                i1 = g.cell_of(c_.x() + rs, g.origin.x(), g.nx);
  const int64_t j0 = g.cell_of(c_.y() - rs, g.origin.y(), g.ny),
                j1 = g.cell_of(c_.y() + rs, g.origin.y(), g.ny);
  const int64_t k0 = g.cell_of(c_.z() - rs, g.origin.z(), g.nz),
                k1 = g.cell_of(c_.z() + rs, g.origin.z(), g.nz);
  const double half_diag = 0.8661 * g.cell;
  cand_he_.clear();
  std::vector<std::array<int32_t, 2>> cands;  // [begin, end) in cand_he_
  int seeds = 0;
  for (int64_t kk = k0; kk <= k1; ++kk)
    for (int64_t jj = j0; jj <= j1; ++jj)
      for (int64_t ii = i0; ii <= i1; ++ii) {
        const Vec3 cc = g.origin + g.cell * Vec3(ii + 0.5, jj + 0.5, kk + 0.5);
        if (std::abs(n_.dot(cc - c_)) > half_diag + slab) continue;
        if ((cc - c_).norm() > half_diag + rs) continue;
        const int64_t cell = ii + g.nx * (jj + g.ny * kk);
        for (int32_t s = g.start[cell]; s < g.start[cell + 1]; ++s) {
          const int32_t v = g.items[s];
          if (topo_.vertex_out[v] < 0) continue;
          const double dv = d(v);
          if (std::abs(dv) > slab || (m_.points[v] - c_).norm() > rs) continue;
          for_each_outgoing(m_, topo_, v, [&](int32_t h) {
            if (side(he_target(m_, h)) == (dv > 0.0)) return;
            const int32_t t0 = he_face(h);
            if (tstamp_[t0] == k) return;
            ++seeds;
            // Trace the loop through t0; stop beyond rl or on a triangle an aborted
            // trace of this cut already visited.
            const int32_t begin = static_cast<int32_t>(cand_he_.size());
            int32_t t = t0;
            bool ok = false;
            for (;;) {
              if (tstamp_[t] == k) break;
              tstamp_[t] = k;
              const int32_t e = exit_he(t);
              if (e < 0) break;
              if ((crossing(e) - c_).norm() > rl) break;
              cand_he_.push_back(e);
              const int32_t o = topo_.opposite[e];
              if (o < 0) break;
              t = he_face(o);
              if (t == t0) {
                ok = true;
                break;
              }
            }
            if (ok)
              cands.push_back({begin, static_cast<int32_t>(cand_he_.size())});
            else
              cand_he_.resize(begin);
          });
        }
      }
  if (seeds == 0) {
    why = "the plane does not meet the surface within " + std::to_string(rs) + " of the point";
    return false;
  }
  Vec3 e1, e2;
  plane_basis(n_, e1, e2);
  int best = -1;
  double best_max = 1e300;
  for (size_t ci = 0; ci < cands.size(); ++ci) {
    const auto [b, e] = cands[ci];
    double wind = 0.0, dmin = 1e300, dsum = 0.0;
    Eigen::Vector2d prev;
    for (int32_t q = b; q <= e; ++q) {
      const Vec3 x = crossing(cand_he_[q == e ? b : q]) - c_;
      const Eigen::Vector2d cur(e1.dot(x), e2.dot(x));
      if (q > b) wind += std::atan2(prev.x() * cur.y() - prev.y() * cur.x(), prev.dot(cur));
      prev = cur;
      dmin = std::min(dmin, x.norm());
      if (q > b) dsum += x.norm();
    }
    if (std::abs(wind) < M_PI || dmin > p_.loop_radius_factor * cut.radius) continue;
    // Of the loops around the point, the one whose mean distance is nearest the radius.
    const double score = std::abs(dsum / (e - b) - cut.radius);
    if (score < best_max) best_max = score, best = static_cast<int>(ci);
  }
  if (best < 0) {
    why = "no loop of the plane with the surface encircles the point within " +
          std::to_string(p_.loop_radius_factor) + " radii (" + std::to_string(cands.size()) +
          " closed loops nearby)";
    return false;
  }
  loop_begin_[k] = static_cast<int32_t>(loop_he_.size());
  loop_he_.insert(loop_he_.end(), cand_he_.begin() + cands[best][0],
                  cand_he_.begin() + cands[best][1]);
  loop_end_[k] = static_cast<int32_t>(loop_he_.size());
  return true;
}

bool Truncator::flood(int32_t k, double radius, std::string& why) {
  const int32_t sr = 2 * k, sk = 2 * k + 1;  // stamps of the removed and kept floods
  qr_.clear();
  qk_.clear();
  auto visit = [&](int32_t nb, bool removed_side) -> int {
    if (loop_owner_[nb] == k) return 0;
    const int32_t mine = removed_side ? sr : sk, other = removed_side ? sk : sr;
    if (rstamp_[nb] == mine) return 0;
    if (rstamp_[nb] == other) return 1;  // both sides meet: the loop does not separate
    if (removed_side && loop_owner_[nb] >= 0) return 2 + loop_owner_[nb];
    rstamp_[nb] = mine;
    (removed_side ? qr_ : qk_).push_back(nb);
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
    const int32_t t = he_face(loop_he_[q]);
    for (int i = 0; i < 3; ++i) {
      const int32_t h = 3 * t + i;
      const bool sa = side(he_origin(m_, h)), sb = side(he_target(m_, h));
      if (sa != sb) continue;
      const int32_t o = topo_.opposite[h];
      if (o < 0) continue;
      if (const int code = visit(he_face(o), sa)) return fail(code);
    }
  }
  // A tip is at most a hemisphere-capped tube of max_tip_length radii: its area bounds
  // the removed part (and the cost of a plane that would cut off a whole branch).
  const double max_area = (2.0 + 2.0 * p_.max_tip_length) * M_PI * radius * radius;
  double area = 0.0;
  size_t hr = 0, hk = 0;
  for (;;) {
    if (hr == qr_.size()) break;
    if (p_.max_tip_length > 0.0 && area > max_area) {
      std::ostringstream os;
      os << "the part beyond the plane is larger than a tip (area above " << max_area
         << ", a tube of " << p_.max_tip_length << " radii: a junction or a whole branch?)";
      why = os.str();
      return false;
    }
    area += triangle_area(m_, qr_[hr]);
    if (hk == qk_.size()) {
      why =
          "the part beyond the plane is larger than the part kept (normal pointing the wrong way?)";
      return false;
    }
    for (int side_i = 0; side_i < 2; ++side_i) {
      const bool rem = side_i == 0;
      const int32_t t = rem ? qr_[hr++] : qk_[hk++];
      for (int i = 0; i < 3; ++i) {
        const int32_t o = topo_.opposite[3 * t + i];
        if (o < 0) continue;
        if (const int code = visit(he_face(o), rem)) return fail(code);
      }
    }
  }
  // Caps of an earlier run (labels >= 2) are outlets already: never cut or removed.
  if (m_.has_labels()) {
    for (int32_t q = loop_begin_[k]; q < loop_end_[k]; ++q)
      if (m_.face_labels[he_face(loop_he_[q])] >= 2) {
        why = "the plane cuts the cap labelled " +
              std::to_string(m_.face_labels[he_face(loop_he_[q])]) + " of the input";
        return false;
      }
    for (int32_t t : qr_)
      if (m_.face_labels[t] >= 2) {
        why = "the part beyond the plane holds the cap labelled " +
              std::to_string(m_.face_labels[t]) + " of the input";
        return false;
      }
  }
  region_tris_ = qr_;
  return true;
}

int Truncator::fragments(int32_t k, int32_t i, std::array<int32_t, 6>& out) const {
  const int32_t t = lt_[i];
  const int32_t m = static_cast<int32_t>(lt_.size());
  const int32_t ein = (i + m - 1) % m, eout = i;
  const Tri& f = m_.triangles[t];
  int32_t poly[4];
  int np = 0;
  bool any_kept = false, any_removed = false;
  for (int a = 0; a < 3; ++a) {
    const int32_t v = f[a], w = f[(a + 1) % 3];
    const char cv = vclass(v, k), cw = vclass(w, k);
    any_kept |= cv == kKept;
    any_removed |= cv == kRemoved;
    if (cv != kRemoved) poly[np++] = v;
    if ((cv == kKept && cw == kRemoved) || (cv == kRemoved && cw == kKept)) {
      const int32_t kv = cv == kKept ? v : w, rv = cv == kKept ? w : v;
      int32_t j = -1;
      if (lk_[ein] == kv && lr_[ein] == rv) j = ein;
      if (lk_[eout] == kv && lr_[eout] == rv) j = eout;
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
  for_each_outgoing(m_, topo_, v, [&](int32_t h) {
    const int32_t t = he_face(h);
    if (loop_owner_[t] == k) {
      std::array<int32_t, 6> fr;
      const int n = fragments(k, loop_index_[t], fr);
      for (int s = 0; s < n; ++s)
        q = std::min(
            q, min_angle_deg(ref_pos(fr[3 * s]), ref_pos(fr[3 * s + 1]), ref_pos(fr[3 * s + 2])));
      return;
    }
    const Tri& f = m_.triangles[t];
    for (int32_t w : f)
      if (vclass(w, k) == kRemoved) return;
    q = std::min(q, min_angle_deg(pos_[f[0]], pos_[f[1]], pos_[f[2]]));
  });
  return q;
}

bool Truncator::shape_rim_once(int32_t k, bool allow_moves, std::string& why) {
  const int32_t m = static_cast<int32_t>(lt_.size());
  // Reset the classes and positions of the loop vertices.
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : m_.triangles[lt_[i]]) {
      cls_[v] = side(v) ? kRemoved : kKept;
      pos_[v] = m_.points[v];
      best_f_[v] = 2.0;
      best_e_[v] = -1;
    }
  // Ties are broken by position, never by index, so the result does not depend on the
  // order of the input's vertices and triangles.
  auto lex_less = [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  auto consider = [&](int32_t v, double f, int32_t i) {
    if (f < best_f_[v] || (f == best_f_[v] && lex_less(xpt_[i], xpt_[best_e_[v]])))
      best_f_[v] = f, best_e_[v] = i;
  };
  for (int32_t i = 0; i < m; ++i) {
    consider(lk_[i], lt_t_[i], i);
    consider(lr_[i], 1.0 - lt_t_[i], i);
  }
  // Candidate moves in order of increasing move length.
  std::vector<std::pair<double, int32_t>> order;
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : {lk_[i], lr_[i]})
      if (best_e_[v] == i) order.push_back({best_f_[v], v});
  std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return lex_less(m_.points[a.second], m_.points[b.second]);
  });
  for (const auto& [f, v] : order) {
    const bool kept = cls_[v] == kKept;
    const bool on_plane = kept && d(v) == 0.0;
    const bool forced = on_plane || (allow_moves && f < p_.always_move);
    if (!forced) {
      if (!allow_moves) continue;
      if (f > (kept ? p_.max_kept_move : p_.max_removed_move)) continue;
    }
    const double before = forced ? 0.0 : fan_quality(k, v);
    const Vec3 old = pos_[v];
    cls_[v] = kOnPlane;
    pos_[v] = xpt_[best_e_[v]];
    if (forced) continue;
    const double after = fan_quality(k, v);
    if (!(after >= std::min(before, p_.good_angle_deg) && after > 1e-3)) {
      cls_[v] = kept ? kKept : kRemoved;
      pos_[v] = old;
    }
  }
  // The kept triangles near the rim: fragments of the loop triangles, and the uncut
  // kept triangles around loop vertices. The rim is made of their edges that lie in the
  // plane and have no kept twin.
  auto on_plane_ref = [&](int32_t r) { return r < 0 || (vowner_[r] == k && cls_[r] == kOnPlane); };
  edges_.clear();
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
        why = "a cut triangle degenerates near " + fmt_point(a);
        return false;
      }
      for (int e = 0; e < 3; ++e) edges_.push_back({fr[3 * s + e], fr[3 * s + (e + 1) % 3]});
    }
  }
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : m_.triangles[lt_[i]]) {
      bool flat = false;
      for_each_outgoing(m_, topo_, v, [&](int32_t h) {
        const int32_t t = he_face(h);
        if (loop_owner_[t] == k || fstamp_[t] == fstamp_next_) return;
        fstamp_[t] = fstamp_next_;
        const Tri& f = m_.triangles[t];
        if (side(f[0]) || side(f[1]) || side(f[2])) return;  // the removed region
        if (on_plane_ref(f[0]) && on_plane_ref(f[1]) && on_plane_ref(f[2])) flat = true;
        for (int e = 0; e < 3; ++e) edges_.push_back({f[e], f[(e + 1) % 3]});
      });
      if (flat) {
        why = "a kept triangle would lie in the plane near " + fmt_point(m_.points[v]);
        return false;
      }
    }
  ++fstamp_next_;
  std::sort(edges_.begin(), edges_.end());
  rim_edges_.clear();
  for (const auto& e : edges_)
    if (on_plane_ref(e[0]) && on_plane_ref(e[1]) &&
        !std::binary_search(edges_.begin(), edges_.end(), std::array<int32_t, 2>{e[1], e[0]}))
      rim_edges_.push_back(e);
  // Chain the rim edges (sorted by start) into one loop.
  const size_t ne = rim_edges_.size();
  if (ne < 3) {
    why = "the rim has fewer than 3 points";
    return false;
  }
  for (size_t i = 1; i < ne; ++i)
    if (rim_edges_[i][0] == rim_edges_[i - 1][0]) {
      why = "the rim touches itself near " + fmt_point(ref_pos(rim_edges_[i][0]));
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
      why = "the rim is not closed near " + fmt_point(ref_pos(next));
      return false;
    }
    cur = static_cast<size_t>(it - rim_edges_.begin());
    if (cur == 0 && step + 1 < ne) {
      why = "the rim splits into several loops near " + fmt_point(ref_pos(next));
      return false;
    }
  }
  if (cur != 0) {
    why = "the rim does not close";
    return false;
  }
  // Simple polygon in the plane (O(n²) on the rim, which is short).
  Vec3 e1, e2;
  plane_basis(n_, e1, e2);
  const size_t nr = rim_refs_.size();
  std::vector<Eigen::Vector2d> q(nr);
  for (size_t s = 0; s < nr; ++s) {
    const Vec3 x = ref_pos(rim_refs_[s]) - c_;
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
            "the rim is not a simple polygon in the plane near " + fmt_point(ref_pos(rim_refs_[s]));
        return false;
      }
    }
  if (area2 < 0.0) std::reverse(rim_refs_.begin(), rim_refs_.end());
  return true;
}

void Truncator::merge_short_rim_edges(int32_t k) {
  // frag_ entries: three refs and the original triangle whose label they carry.
  frag_.clear();
  replaced_list_.clear();
  const int32_t m = static_cast<int32_t>(lt_.size());
  for (int32_t i = 0; i < m; ++i) {
    std::array<int32_t, 6> fr;
    const int n = fragments(k, i, fr);
    for (int s = 0; s < n; ++s) frag_.push_back({fr[3 * s], fr[3 * s + 1], fr[3 * s + 2], lt_[i]});
  }
  if (!(p_.min_rim_edge > 0.0)) return;
  double perim = 0.0;
  const size_t n0 = rim_refs_.size();
  for (size_t s = 0; s < n0; ++s)
    perim += (ref_pos(rim_refs_[s]) - ref_pos(rim_refs_[(s + 1) % n0])).norm();
  const double lmin = p_.min_rim_edge * perim / static_cast<double>(n0);
  auto has = [](const std::array<int32_t, 4>& f, int32_t v) {
    return f[0] == v || f[1] == v || f[2] == v;
  };
  auto normal_of = [&](const std::array<int32_t, 4>& f) {
    return (ref_pos(f[1]) - ref_pos(f[0])).cross(ref_pos(f[2]) - ref_pos(f[0]));
  };
  // Brings the kept, not yet copied, uncut triangles around original vertex v into frag_
  // (they are replaced by their copies), so a collapse can rewrite them.
  auto take_fan = [&](int32_t v) {
    if (v < 0) return;
    for_each_outgoing(m_, topo_, v, [&](int32_t h) {
      const int32_t t = he_face(h);
      if (loop_owner_[t] == k || replaced_[t] == k) return;
      const Tri& f = m_.triangles[t];
      if (side(f[0]) || side(f[1]) || side(f[2])) return;
      replaced_[t] = k;
      replaced_list_.push_back(t);
      frag_.push_back({f[0], f[1], f[2], t});
    });
  };
  std::vector<int32_t> nx, ny;
  auto neighbours = [&](int32_t v, std::vector<int32_t>& out) {
    out.clear();
    for (const auto& f : frag_)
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
      for (const auto& f : frag_) {
        if (!has(f, x)) continue;
        before = std::min(before, min_angle_deg(ref_pos(f[0]), ref_pos(f[1]), ref_pos(f[2])));
        if (has(f, y)) continue;
        std::array<int32_t, 4> g = f;
        for (int c = 0; c < 3; ++c)
          if (g[c] == x) g[c] = y;
        if (!(normal_of(f).dot(normal_of(g)) > 0.0)) ok = false;
        after = std::min(after, min_angle_deg(ref_pos(g[0]), ref_pos(g[1]), ref_pos(g[2])));
      }
      if (!ok || !(after >= std::min(before, p_.good_angle_deg))) continue;
      size_t w = 0;
      for (size_t r = 0; r < frag_.size(); ++r) {
        std::array<int32_t, 4> f = frag_[r];
        if (has(f, x) && has(f, y)) continue;
        for (int c = 0; c < 3; ++c)
          if (f[c] == x) f[c] = y;
        frag_[w++] = f;
      }
      frag_.resize(w);
      rim_refs_.erase(rim_refs_.begin() + static_cast<std::ptrdiff_t>(x == a ? s : (s + 1) % nr));
      merged = true;
    }
    if (!merged) ++s;
  }
}

bool Truncator::shape_rim(int32_t k, std::string& why) {
  const int32_t m = loop_end_[k] - loop_begin_[k];
  lt_.resize(m), lk_.resize(m), lr_.resize(m), lt_t_.resize(m), xpt_.resize(m);
  for (int32_t i = 0; i < m; ++i) {
    const int32_t h = loop_he_[loop_begin_[k] + i];
    lt_[i] = he_face(h);
    lk_[i] = he_origin(m_, h);
    lr_[i] = he_target(m_, h);
    lt_t_[i] = crossing_t(h);
    xpt_[i] = crossing(h);
    loop_index_[lt_[i]] = i;
  }
  if (shape_rim_once(k, true, why)) {
    merge_short_rim_edges(k);
    return true;
  }
  // Moving vertices made the rim touch itself or a flat triangle: split everything.
  std::string why2;
  const int32_t stamp_shift = -2 - k;  // unique value to clear the rim stamps
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : m_.triangles[lt_[i]]) vstamp_[v] = stamp_shift;
  if (shape_rim_once(k, false, why2)) {
    merge_short_rim_edges(k);
    return true;
  }
  for (int32_t i = 0; i < m; ++i)
    for (int32_t v : m_.triangles[lt_[i]]) pos_[v] = m_.points[v], cls_[v] = kKept;
  return false;
}

// ---------------------------------------------------------------------------------------
// Band improvement. Each rim's band (its cut triangles plus band_rings rings of the kept
// wall) is copied into small local arrays, improved there, and written back: the band's
// old triangles are dropped and its new ones appended before the final compaction. A
// band vertex with a triangle outside the band (on the band's outer border, or shared
// with another rim's band) is frozen: it neither moves nor disappears, so nothing outside
// the band changes.

int32_t Truncator::band_local(int32_t g) {
  if (lid_[g] < 0) {
    lid_[g] = static_cast<int32_t>(bg_.size());
    bg_.push_back(g);
    bx_.push_back(gpos(g));
  }
  return lid_[g];
}

void Truncator::band_add_tri(const Tri& f, int32_t label, int32_t src) {
  bt_.push_back({band_local(f[0]), band_local(f[1]), band_local(f[2])});
  blab_.push_back(label);
  bsrc_.push_back(src);
  bdead_.push_back(0);
  bmod_.push_back(0);
}

void Truncator::band_build_fans() {
  const size_t nvl = bg_.size();
  vt_start_.assign(nvl + 1, 0);
  for (size_t t = 0; t < bt_.size(); ++t)
    if (!bdead_[t])
      for (int32_t v : bt_[t]) ++vt_start_[v + 1];
  for (size_t v = 0; v < nvl; ++v) vt_start_[v + 1] += vt_start_[v];
  vt_items_.resize(vt_start_[nvl]);
  bscratch_.assign(vt_start_.begin(), vt_start_.end() - 1);
  for (size_t t = 0; t < bt_.size(); ++t)
    if (!bdead_[t])
      for (int32_t v : bt_[t]) vt_items_[bscratch_[v]++] = static_cast<int32_t>(t);
  ++btouch_next_;
}

// The live triangle other than t holding the half-edge b → a, or -1.
int32_t Truncator::band_twin(int32_t t, int32_t a, int32_t b) const {
  for (int32_t s = vt_start_[a]; s < vt_start_[a + 1]; ++s) {
    const int32_t u = vt_items_[s];
    if (u == t || bdead_[u]) continue;
    const Tri& f = bt_[u];
    for (int i = 0; i < 3; ++i)
      if (f[i] == b && f[(i + 1) % 3] == a) return u;
  }
  return -1;
}

bool Truncator::band_edge_exists(int32_t a, int32_t b) const {
  for (int32_t s = vt_start_[a]; s < vt_start_[a + 1]; ++s) {
    const int32_t u = vt_items_[s];
    if (bdead_[u]) continue;
    const Tri& f = bt_[u];
    if (f[0] == b || f[1] == b || f[2] == b) return true;
  }
  return false;
}

double Truncator::band_min_angle(int32_t t) const {
  const Tri& f = bt_[t];
  return fast_min_angle_deg(bx_[f[0]], bx_[f[1]], bx_[f[2]]);
}

Vec3 Truncator::band_normal(int32_t t) const {
  const Tri& f = bt_[t];
  return (bx_[f[1]] - bx_[f[0]]).cross(bx_[f[2]] - bx_[f[0]]);
}

// Whether the rim stays a simple polygon when rim vertex x leaves it (y != -1: x merges
// into its rim neighbour y) and y (or x itself when y == -1) moves to p.
bool Truncator::band_rim_simple_after(int32_t x, int32_t y, const Vec3& p) const {
  const int32_t nr = static_cast<int32_t>(brimring_.size());
  Vec3 e1, e2;
  plane_basis(bn_, e1, e2);
  auto q = [&](int32_t v, bool moved) {
    const Vec3 d = (moved ? p : bx_[v]) - bc_;
    return Eigen::Vector2d(e1.dot(d), e2.dot(d));
  };
  const int32_t moved = y >= 0 ? y : x;
  // The new ring: skip x when it merges; the moved vertex at p.
  std::vector<Eigen::Vector2d> ring;
  std::vector<char> changed;
  ring.reserve(nr);
  for (int32_t s = 0; s < nr; ++s) {
    const int32_t v = brimring_[s];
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
bool Truncator::band_try_collapse(int32_t x, int32_t y, const Vec3& p) {
  if (bfrozen_[x] || bvdead_[x] || bvdead_[y]) return false;
  const bool moves_y = p != bx_[y];
  if (moves_y && bfrozen_[y]) return false;
  if (btouch_[x] == btouch_next_ || btouch_[y] == btouch_next_) return false;
  if (brim_[x] && !brim_[y]) return false;  // a rim vertex stays on the rim
  const bool rim_edge = brim_[x] && brim_[y];
  if (rim_edge) {
    const int32_t nr = static_cast<int32_t>(brimring_.size());
    if (nr <= 8) return false;
    const int32_t px = brimpos_[x], py = brimpos_[y];
    if ((px + 1) % nr != py && (py + 1) % nr != px) return false;  // a chord: would pinch
  }
  // Neighbours of x (stamped), and the triangles on the edge x–y.
  ++bvstamp_next_;
  int32_t lab = INT32_MIN;
  for (int32_t s = vt_start_[x]; s < vt_start_[x + 1]; ++s) {
    const int32_t t = vt_items_[s];
    if (bdead_[t]) continue;
    if (lab == INT32_MIN) lab = blab_[t];
    if (blab_[t] != lab) return false;
    for (int32_t w : bt_[t])
      if (w != x) bvstamp_[w] = bvstamp_next_;
  }
  if (bvstamp_[y] != bvstamp_next_) return false;
  // Link condition: the common neighbours of x and y are the apexes of the edge's
  // triangles (one on the rim, two inside).
  int32_t shared = 0, apex[2] = {-1, -1};
  for (int32_t s = vt_start_[x]; s < vt_start_[x + 1]; ++s) {
    const int32_t t = vt_items_[s];
    if (bdead_[t]) continue;
    const Tri& f = bt_[t];
    if (f[0] != y && f[1] != y && f[2] != y) continue;
    if (shared == 2) return false;
    for (int32_t w : f)
      if (w != x && w != y) apex[shared] = w;
    ++shared;
  }
  if (shared != (rim_edge ? 1 : 2)) return false;
  int32_t common = 0;
  for (int32_t s = vt_start_[y]; s < vt_start_[y + 1]; ++s) {
    const int32_t t = vt_items_[s];
    if (bdead_[t]) continue;
    if (blab_[t] != lab) return false;
    for (int32_t w : bt_[t]) {
      if (w == x || w == y || bvstamp_[w] != bvstamp_next_) continue;
      if (w != apex[0] && w != apex[1]) return false;
      bvstamp_[w] = bvstamp_next_ - 1;  // counted once
      ++common;
    }
  }
  if (common != shared) return false;
  // No chord and no triangle between rim vertices (x's other rim neighbour becomes y's
  // rim neighbour); inner vertices stay off the plane.
  int32_t x_prev = -1, x_next = -1;
  if (rim_edge) {
    const int32_t nr = static_cast<int32_t>(brimring_.size());
    x_prev = brimring_[(brimpos_[x] + nr - 1) % nr];
    x_next = brimring_[(brimpos_[x] + 1) % nr];
  }
  if (band_on_any_rim(y))
    for (int32_t s = vt_start_[x]; s < vt_start_[x + 1]; ++s) {
      const int32_t t = vt_items_[s];
      if (bdead_[t]) continue;
      for (int32_t w : bt_[t]) {
        if (w == x || w == y || w == apex[0] || w == apex[1] || w == x_prev || w == x_next)
          continue;
        if (band_on_any_rim(w)) return false;
      }
    }
  if (!brim_[y]) {
    const double dp = bn_.dot(p - bc_);
    if (dp > -0.05 * bh_ && dp > bn_.dot(bx_[y] - bc_) && dp > bn_.dot(bx_[x] - bc_)) return false;
  }
  // Geometry: no triangle turns over or degenerates; the smallest angle does not drop
  // below min(before, good).
  const double cmax = std::cos(p_.band_normal_change_deg * M_PI / 180.0);
  double before = 180.0, after = 180.0;
  auto check_fan = [&](int32_t v) {
    for (int32_t s = vt_start_[v]; s < vt_start_[v + 1]; ++s) {
      const int32_t t = vt_items_[s];
      if (bdead_[t]) continue;
      const Tri& f = bt_[t];
      const bool has_x = f[0] == x || f[1] == x || f[2] == x;
      const bool has_y = f[0] == y || f[1] == y || f[2] == y;
      if (v == y && has_x) continue;  // seen from x
      before = std::min(before, band_min_angle(t));
      if (has_x && has_y) continue;  // disappears
      Vec3 q[3];
      for (int c = 0; c < 3; ++c) q[c] = (f[c] == x || f[c] == y) ? p : bx_[f[c]];
      const Vec3 n_old = band_normal(t), n_new = (q[1] - q[0]).cross(q[2] - q[0]);
      const double nn = n_old.norm() * n_new.norm();
      if (!(nn > 0.0) || n_old.dot(n_new) < cmax * nn) return false;
      after = std::min(after, fast_min_angle_deg(q[0], q[1], q[2]));
    }
    return true;
  };
  if (!check_fan(x)) return false;
  if (moves_y && !check_fan(y)) return false;
  if (!(after >= std::min(before, p_.band_good_angle_deg))) return false;
  if (rim_edge) {
    // The merged rim edges stay shorter than the split bound (no collapse–split cycle).
    const Vec3& far = bx_[x_prev == y ? x_next : x_prev];
    const int32_t nr = static_cast<int32_t>(brimring_.size());
    const int32_t y_other = brimring_[(brimpos_[y] + (x_prev == y ? nr - 1 : 1)) % nr];
    if ((far - p).norm() > p_.band_long_rim_edge * bh_ ||
        (moves_y && (bx_[y_other] - p).norm() > p_.band_long_rim_edge * bh_))
      return false;
  }
  if (brim_[x] && !band_rim_simple_after(x, y, p)) return false;
  // Apply.
  for (int32_t v : {x, y})
    for (int32_t s = vt_start_[v]; s < vt_start_[v + 1]; ++s) {
      const int32_t t = vt_items_[s];
      if (bdead_[t]) continue;
      for (int32_t w : bt_[t]) btouch_[w] = btouch_next_;
    }
  for (int32_t s = vt_start_[x]; s < vt_start_[x + 1]; ++s) {
    const int32_t t = vt_items_[s];
    if (bdead_[t]) continue;
    Tri& f = bt_[t];
    if (f[0] == y || f[1] == y || f[2] == y) {
      bdead_[t] = 1;
      continue;
    }
    for (int32_t& w : f)
      if (w == x) w = y;
    bmod_[t] = 1;
  }
  if (moves_y) bmoved_[y] = 1;
  bx_[y] = p;
  bvdead_[x] = 1;
  if (brim_[x]) {
    brimring_.erase(brimring_.begin() + brimpos_[x]);
    brimpos_[x] = -1;
    for (size_t s = 0; s < brimring_.size(); ++s) brimpos_[brimring_[s]] = static_cast<int32_t>(s);
  }
  ++band_ops_;
  return true;
}

// Flip of the edge t[i] – t[i+1] between t and its twin.
bool Truncator::band_try_flip(int32_t t, int i) {
  if (bdead_[t]) return false;
  const Tri f = bt_[t];
  const int32_t a = f[i], b = f[(i + 1) % 3], c = f[(i + 2) % 3];
  for (int32_t v : f)
    if (btouch_[v] == btouch_next_) return false;
  const int32_t u = band_twin(t, a, b);
  if (u < 0 || blab_[u] != blab_[t]) return false;
  int32_t d = -1;
  for (int32_t w : bt_[u])
    if (w != a && w != b) d = w;
  if (d < 0 || d == c || btouch_[d] == btouch_next_) return false;
  if (band_on_any_rim(c) && band_on_any_rim(d)) return false;  // a chord between rim vertices
  if (band_edge_exists(c, d)) return false;
  // An inner vertex keeps at least three triangles.
  for (int32_t v : {a, b}) {
    int32_t val = 0;
    for (int32_t s = vt_start_[v]; s < vt_start_[v + 1]; ++s) val += !bdead_[vt_items_[s]];
    if (!brim_[v] && !bfrozen_[v] && val <= 3) return false;
  }
  const Vec3 nt = band_normal(t), nu = band_normal(u);
  const double cmax = std::cos(p_.band_flip_normal_deg * M_PI / 180.0);
  if (nt.dot(nu) < cmax * nt.norm() * nu.norm()) return false;
  const Vec3 n1 = (bx_[d] - bx_[a]).cross(bx_[c] - bx_[a]);
  const Vec3 n2 = (bx_[b] - bx_[d]).cross(bx_[c] - bx_[d]);
  for (const Vec3* nn : {&n1, &n2})
    for (const Vec3* no : {&nt, &nu}) {
      const double l = nn->norm() * no->norm();
      if (!(l > 0.0) || nn->dot(*no) < cmax * l) return false;
    }
  const double before = std::min(band_min_angle(t), band_min_angle(u));
  const double after = std::min(fast_min_angle_deg(bx_[a], bx_[d], bx_[c]),
                                fast_min_angle_deg(bx_[d], bx_[b], bx_[c]));
  if (!(after > before + 0.1)) return false;
  bt_[t] = {a, d, c};
  bt_[u] = {d, b, c};
  bmod_[t] = bmod_[u] = 1;
  for (int32_t v : {a, b, c, d}) btouch_[v] = btouch_next_;
  ++band_ops_;
  return true;
}

// Move of band vertex v to p (inner vertices anywhere off the plane, rim vertices in it).
bool Truncator::band_try_move(int32_t v, const Vec3& p) {
  if (bfrozen_[v] || bvdead_[v]) return false;
  if (!brim_[v]) {
    const double dp = bn_.dot(p - bc_);
    if (dp > -0.05 * bh_ && dp > bn_.dot(bx_[v] - bc_)) return false;
  }
  const double cmax = std::cos(p_.band_normal_change_deg * M_PI / 180.0);
  double before = 180.0, after = 180.0;
  for (int32_t s = vt_start_[v]; s < vt_start_[v + 1]; ++s) {
    const int32_t t = vt_items_[s];
    if (bdead_[t]) continue;
    const Tri& f = bt_[t];
    before = std::min(before, band_min_angle(t));
    Vec3 q[3];
    for (int c = 0; c < 3; ++c) q[c] = f[c] == v ? p : bx_[f[c]];
    const Vec3 n_old = band_normal(t), n_new = (q[1] - q[0]).cross(q[2] - q[0]);
    const double nn = n_old.norm() * n_new.norm();
    if (!(nn > 0.0) || n_old.dot(n_new) < cmax * nn) return false;
    after = std::min(after, fast_min_angle_deg(q[0], q[1], q[2]));
  }
  if (!(after > before + 1e-9)) return false;
  if (brim_[v] && !band_rim_simple_after(v, -1, p)) return false;
  bx_[v] = p;
  bmoved_[v] = 1;
  ++band_ops_;
  return true;
}

// Split of the long rim edge x → y (consecutive in the rim ring) at its midpoint, which
// lies in the plane: the wall triangle on it becomes two.
bool Truncator::band_try_split_rim_edge(int32_t x, int32_t y) {
  if (btouch_[x] == btouch_next_ || btouch_[y] == btouch_next_) return false;
  int32_t t = -1;
  for (int32_t s = vt_start_[x]; s < vt_start_[x + 1]; ++s) {
    const int32_t u = vt_items_[s];
    if (bdead_[u]) continue;
    const Tri& f = bt_[u];
    if (f[0] == y || f[1] == y || f[2] == y) {
      if (t >= 0) return false;  // not a border edge
      t = u;
    }
  }
  if (t < 0) return false;
  const Tri f = bt_[t];
  int i = 0;
  while (!((f[i] == x && f[(i + 1) % 3] == y) || (f[i] == y && f[(i + 1) % 3] == x))) ++i;
  const int32_t a = f[i], b = f[(i + 1) % 3], v = f[(i + 2) % 3];
  if (btouch_[v] == btouch_next_) return false;
  const Vec3 m = 0.5 * (bx_[a] + bx_[b]);
  const double before = band_min_angle(t);
  const double after =
      std::min(fast_min_angle_deg(bx_[a], m, bx_[v]), fast_min_angle_deg(m, bx_[b], bx_[v]));
  if (!(after >= std::min(before, p_.band_good_angle_deg))) return false;
  const int32_t nm = static_cast<int32_t>(bg_.size());
  bg_.push_back(-1);
  bx_.push_back(m);
  brim_.push_back(1);
  bfrozen_.push_back(0);
  bvdead_.push_back(0);
  bvstamp_.push_back(0);
  bmoved_.push_back(1);
  btouch_.push_back(btouch_next_);
  brimpos_.push_back(-1);
  bt_[t] = {a, nm, v};
  bmod_[t] = 1;
  bt_.push_back({nm, b, v});
  blab_.push_back(blab_[t]);
  bsrc_.push_back(INT32_MIN);  // new: nothing to drop on write-back
  bdead_.push_back(0);
  bmod_.push_back(1);
  // Into the ring between x and y.
  const int32_t nr = static_cast<int32_t>(brimring_.size());
  const int32_t px = brimpos_[x], py = brimpos_[y];
  const int32_t at = (px + 1) % nr == py ? px + 1 : py + 1;
  brimring_.insert(brimring_.begin() + at, nm);
  for (size_t s = 0; s < brimring_.size(); ++s) brimpos_[brimring_[s]] = static_cast<int32_t>(s);
  for (int32_t w : {x, y, v}) btouch_[w] = btouch_next_;
  ++band_ops_;
  return true;
}

bool Truncator::improve_band(int32_t a, const CutPlane& cut) {
  bc_ = cut.point;
  bn_ = cut.normal;
  bg_.clear(), bx_.clear(), bt_.clear(), blab_.clear(), bsrc_.clear(), bdead_.clear();
  bmod_.clear();
  const int32_t nv = m_.num_vertices();
  for (int32_t g : rims_[a]) band_local(g);
  for (int32_t q = nt_begin_[a]; q < nt_end_[a]; ++q)
    if (!new_dead_[q]) band_add_tri(new_tris_[q], new_labels_[q], -1 - q);
  // Rings of kept original triangles around the band's original vertices.
  size_t f0 = 0;
  for (int ring = 0; ring < p_.band_rings; ++ring) {
    const size_t f1 = bg_.size();
    for (size_t v = f0; v < f1; ++v) {
      const int32_t g = bg_[v];
      if (g >= nv) continue;
      for_each_outgoing(m_, topo_, g, [&](int32_t h) {
        const int32_t t = he_face(h);
        if (removed_[t] || bstamp_[t] == a) return;
        bstamp_[t] = a;
        band_add_tri(m_.triangles[t], m_.has_labels() ? m_.face_labels[t] : 1, t);
      });
    }
    f0 = f1;
  }
  const size_t nvl = bg_.size();
  brim_.assign(nvl, 0);
  bfrozen_.assign(nvl, 0);
  bvdead_.assign(nvl, 0);
  bvstamp_.assign(nvl, 0);
  btouch_.assign(nvl, -1);
  bmoved_.assign(nvl, 0);
  bvstamp_next_ = 0;
  btouch_next_ = 0;
  brimring_.clear();
  brimpos_.assign(nvl, -1);
  for (int32_t g : rims_[a]) {
    brim_[lid_[g]] = 1;
    brimpos_[lid_[g]] = static_cast<int32_t>(brimring_.size());
    brimring_.push_back(lid_[g]);
  }
  double perim = 0.0;
  for (size_t s = 0; s < brimring_.size(); ++s)
    perim += (bx_[brimring_[s]] - bx_[brimring_[(s + 1) % brimring_.size()]]).norm();
  bh_ = perim / static_cast<double>(brimring_.size());
  band_build_fans();
  // Frozen: on the band's outer border (a border edge that is not a rim edge), on another
  // rim, or between triangles of different labels.
  for (size_t t = 0; t < bt_.size(); ++t) {
    const Tri& f = bt_[t];
    for (int i = 0; i < 3; ++i) {
      const int32_t x = f[i], y = f[(i + 1) % 3];
      if (band_twin(static_cast<int32_t>(t), x, y) >= 0) continue;
      if (brim_[x] && brim_[y]) continue;
      bfrozen_[x] = bfrozen_[y] = 1;
    }
  }
  for (size_t v = 0; v < nvl; ++v) {
    if (rim_owner_[bg_[v]] >= 0 && rim_owner_[bg_[v]] != a) bfrozen_[v] = 1;
    for (int32_t s = vt_start_[v]; s + 1 < vt_start_[v + 1]; ++s)
      if (blab_[vt_items_[s]] != blab_[vt_items_[s + 1]]) bfrozen_[v] = 1;
  }
  const int64_t ops0 = band_ops_;
  auto lex_less = [](const Vec3& p, const Vec3& q) {
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
  };
  struct Cand {
    double key;
    Vec3 where;
    int32_t x, y;
  };
  std::vector<Cand> cands;
  auto sort_cands = [&] {
    std::sort(cands.begin(), cands.end(), [&](const Cand& p, const Cand& q) {
      if (p.key != q.key) return p.key < q.key;
      return lex_less(p.where, q.where);
    });
  };
  for (int pass = 0; pass < p_.band_passes; ++pass) {
    const int64_t pass_ops = band_ops_;
    // 1. Short rim edges, shortest first; the merged vertex at the midpoint (on the plane),
    // else at one end.
    cands.clear();
    const int32_t nr = static_cast<int32_t>(brimring_.size());
    for (int32_t s = 0; s < nr; ++s) {
      const int32_t x = brimring_[s], y = brimring_[(s + 1) % nr];
      const double l = (bx_[x] - bx_[y]).norm();
      if (l < p_.band_rim_edge * bh_) cands.push_back({l, 0.5 * (bx_[x] + bx_[y]), x, y});
    }
    sort_cands();
    for (const Cand& c : cands) {
      if (bvdead_[c.x] || bvdead_[c.y] || brimpos_[c.x] < 0 || brimpos_[c.y] < 0) continue;
      const Vec3 mid = 0.5 * (bx_[c.x] + bx_[c.y]);
      if (band_try_collapse(c.x, c.y, mid) || band_try_collapse(c.y, c.x, mid)) continue;
      if (lex_less(bx_[c.x], bx_[c.y])) {
        if (band_try_collapse(c.x, c.y, bx_[c.y]) || band_try_collapse(c.y, c.x, bx_[c.x]))
          continue;
      } else {
        if (band_try_collapse(c.y, c.x, bx_[c.x]) || band_try_collapse(c.x, c.y, bx_[c.y]))
          continue;
      }
    }
    band_build_fans();
    // 1b. Long rim edges, longest first, split at their midpoint.
    cands.clear();
    for (int32_t s = 0, m = static_cast<int32_t>(brimring_.size()); s < m; ++s) {
      const int32_t x = brimring_[s], y = brimring_[(s + 1) % m];
      const double l = (bx_[x] - bx_[y]).norm();
      if (l > p_.band_long_rim_edge * bh_) cands.push_back({-l, 0.5 * (bx_[x] + bx_[y]), x, y});
    }
    sort_cands();
    for (const Cand& c : cands) band_try_split_rim_edge(c.x, c.y);
    band_build_fans();
    // 2. Short inner edges: into the rim vertex when one end is on the rim, else to the
    // midpoint (or into a frozen end).
    cands.clear();
    for (size_t t = 0; t < bt_.size(); ++t) {
      if (bdead_[t]) continue;
      const Tri& f = bt_[t];
      for (int i = 0; i < 3; ++i) {
        const int32_t x = f[i], y = f[(i + 1) % 3];
        if (x > y && band_twin(static_cast<int32_t>(t), x, y) >= 0) continue;  // once per edge
        if (brim_[x] && brim_[y]) continue;
        const double l = (bx_[x] - bx_[y]).norm();
        if (l < p_.band_short_edge * bh_) cands.push_back({l, 0.5 * (bx_[x] + bx_[y]), x, y});
      }
    }
    sort_cands();
    for (const Cand& c : cands) {
      int32_t x = c.x, y = c.y;
      if (bvdead_[x] || bvdead_[y]) continue;
      if (brim_[x] || (bfrozen_[x] && !bfrozen_[y])) std::swap(x, y);  // y stays
      if (brim_[y] || bfrozen_[y]) {
        band_try_collapse(x, y, bx_[y]);
        continue;
      }
      const Vec3 mid = 0.5 * (bx_[x] + bx_[y]);
      if (!band_try_collapse(x, y, mid) && !band_try_collapse(y, x, mid)) {
        if (lex_less(bx_[x], bx_[y])) std::swap(x, y);
        if (!band_try_collapse(x, y, bx_[y])) band_try_collapse(y, x, bx_[x]);
      }
    }
    band_build_fans();
    // 3. Flips, worst pairs first.
    cands.clear();
    bq_.resize(bt_.size());
    for (size_t t = 0; t < bt_.size(); ++t)
      bq_[t] = bdead_[t] ? 180.0 : band_min_angle(static_cast<int32_t>(t));
    for (size_t t = 0; t < bt_.size(); ++t) {
      if (bdead_[t]) continue;
      const double q = bq_[t];
      if (q >= p_.band_work_below_deg) continue;
      const Tri& f = bt_[t];
      for (int i = 0; i < 3; ++i) {
        const int32_t x = f[i], y = f[(i + 1) % 3];
        if (brim_[x] && brim_[y]) continue;
        cands.push_back({q, 0.5 * (bx_[x] + bx_[y]), static_cast<int32_t>(t), i});
      }
    }
    sort_cands();
    for (const Cand& c : cands) band_try_flip(c.x, c.y);
    band_build_fans();
    // 4. Relaxation: inner vertices towards the centroid of their neighbours in their
    // tangent plane; rim vertices along the rim to the middle of their two rim edges.
    cands.clear();
    for (size_t v = 0; v < bg_.size(); ++v) {
      if (bvdead_[v] || bfrozen_[v]) continue;
      // (Qualities from before the flips: a flipped pair only got better.)
      double q = 180.0;
      for (int32_t s = vt_start_[v]; s < vt_start_[v + 1]; ++s) q = std::min(q, bq_[vt_items_[s]]);
      if (q < p_.band_work_below_deg) cands.push_back({0.0, bx_[v], static_cast<int32_t>(v), 0});
    }
    sort_cands();
    for (const Cand& c : cands) {
      const int32_t v = c.x;
      if (brim_[v]) {
        const int32_t m = static_cast<int32_t>(brimring_.size());
        const int32_t s = brimpos_[v];
        const Vec3 &pv = bx_[brimring_[(s + m - 1) % m]], &nx = bx_[brimring_[(s + 1) % m]];
        const double l1 = (bx_[v] - pv).norm(), l2 = (nx - bx_[v]).norm();
        const double target = 0.25 * (l2 - l1);
        // Move by half the way towards the arc-length middle, along the rim polygon.
        Vec3 p;
        if (target < 0.0)
          p = bx_[v] + (pv - bx_[v]) * (-target / l1);
        else
          p = bx_[v] + (nx - bx_[v]) * (target / l2);
        if (std::abs(target) > 1e-3 * bh_) band_try_move(v, p);
        continue;
      }
      Vec3 centroid = Vec3::Zero(), normal = Vec3::Zero();
      int32_t cnt = 0;
      for (int32_t s = vt_start_[v]; s < vt_start_[v + 1]; ++s) {
        const int32_t t = vt_items_[s];
        if (bdead_[t]) continue;
        normal += band_normal(t);
        for (int32_t w : bt_[t])
          if (w != v) centroid += bx_[w], ++cnt;
      }
      if (cnt == 0 || !(normal.norm() > 0.0)) continue;
      centroid /= cnt;  // each neighbour counted twice: the mean is unchanged
      normal.normalize();
      Vec3 delta = centroid - bx_[v];
      delta -= normal * normal.dot(delta);
      if (delta.norm() < 1e-3 * bh_) continue;
      if (!band_try_move(v, bx_[v] + delta)) band_try_move(v, bx_[v] + 0.5 * delta);
    }
    if (band_ops_ == pass_ops) break;
  }
  const bool changed = band_ops_ != ops0;
  if (changed) {
    // Only the triangles that changed (rewritten, or a vertex moved) are replaced: the
    // others stay where they are in the mesh (memory order for the later passes).
    for (size_t t = 0; t < bt_.size(); ++t) {
      const Tri& f = bt_[t];
      if (bdead_[t] || bmoved_[f[0]] || bmoved_[f[1]] || bmoved_[f[2]]) bmod_[t] = 1;
      if (!bmod_[t]) continue;
      if (bsrc_[t] >= 0)
        removed_[bsrc_[t]] = 1;
      else if (bsrc_[t] != INT32_MIN)
        new_dead_[-1 - bsrc_[t]] = 1;
    }
    for (size_t v = 0; v < bg_.size(); ++v)
      if (bg_[v] < 0 && !bvdead_[v]) {
        bg_[v] = nv + static_cast<int32_t>(new_points_.size());
        new_points_.push_back(bx_[v]);
      }
    for (size_t t = 0; t < bt_.size(); ++t) {
      if (bdead_[t] || !bmod_[t]) continue;
      const Tri& f = bt_[t];
      new_tris_.push_back({bg_[f[0]], bg_[f[1]], bg_[f[2]]});
      new_labels_.push_back(blab_[t]);
      new_dead_.push_back(0);
    }
    for (size_t v = 0; v < bg_.size(); ++v) {
      if (bvdead_[v] || bfrozen_[v]) continue;
      const int32_t g = bg_[v];
      if (g < nv)
        pos_[g] = bx_[v];
      else
        new_points_[g - nv] = bx_[v];
    }
    rims_[a].clear();
    for (int32_t v : brimring_) rims_[a].push_back(bg_[v]);
  }
  for (int32_t g : bg_)
    if (g >= 0 && static_cast<size_t>(g) < lid_.size()) lid_[g] = -1;
  return changed;
}

void Truncator::improve_bands(const std::vector<CutPlane>& cuts) {
  if (p_.band_passes <= 0 || rims_.empty()) return;
  const int32_t nall = m_.num_vertices() + static_cast<int32_t>(new_points_.size());
  lid_.assign(nall, -1);
  rim_owner_.assign(nall, -1);
  for (size_t a = 0; a < rims_.size(); ++a)
    for (int32_t g : rims_[a]) rim_owner_[g] = static_cast<int32_t>(a);
  bstamp_.assign(m_.num_triangles(), -1);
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
  for (const Tri& f : m_.triangles)
    for (int i = 0; i < 3; ++i) {
      const double l = (m_.points[f[i]] - m_.points[f[(i + 1) % 3]]).norm();
      sum += l;
      lmax = std::max(lmax, l);
    }
  const double mean_edge = sum / std::max<size_t>(1, 3 * m_.triangles.size());
  double cell = 1.5 * mean_edge;
  if (nc > 0) {
    std::vector<double> r(nc);
    for (int32_t k = 0; k < nc; ++k) r[k] = cuts[k].radius;
    std::nth_element(r.begin(), r.begin() + nc / 2, r.end());
    cell = std::max(cell, 0.5 * r[nc / 2]);
  }
  if (!(cell > 0.0)) cell = 1.0;
  grid_ = build_vertex_grid(m_, cell);
  slab_ = lmax;

  loop_begin_.assign(nc, 0);
  loop_end_.assign(nc, 0);
  std::vector<char> status(nc, 0);  // 1 = loop found and free of conflicts
  auto reject = [&](int32_t k, const std::string& why) {
    rejected_.push_back("cut " + std::to_string(k) + " at " + fmt_point(cuts[k].point) + ": " +
                        why);
    rejected_index_.push_back(k);
    rejected_reason_.push_back(why);
  };
  std::vector<std::string> reasons(nc);
  // Phase 1: the loop of every cut, and conflicts between loops.
  for (int32_t k = 0; k < nc; ++k) {
    c_ = cuts[k].point, n_ = cuts[k].normal;
    std::string why;
    if (!find_loop(k, cuts[k], why)) {
      reasons[k] = why;
      continue;
    }
    int32_t other = -1;
    for (int32_t q = loop_begin_[k]; q < loop_end_[k] && other < 0; ++q) {
      const int32_t t = he_face(loop_he_[q]);
      if (loop_owner_[t] >= 0) other = loop_owner_[t];
      for (int32_t v : m_.triangles[t])
        if (vowner_[v] >= 0) other = vowner_[v];
    }
    if (other >= 0) {
      reasons[k] = "its loop is too close to (shares triangles or vertices with) cut " +
                   std::to_string(other);
      continue;
    }
    for (int32_t q = loop_begin_[k]; q < loop_end_[k]; ++q) {
      const int32_t t = he_face(loop_he_[q]);
      loop_owner_[t] = k;
      for (int32_t v : m_.triangles[t]) vowner_[v] = k;
    }
    status[k] = 1;
  }
  // Phase 2: per cut, the removed region, then the planar rim.
  for (int32_t k = 0; k < nc; ++k) {
    if (!status[k]) continue;
    c_ = cuts[k].point, n_ = cuts[k].normal;
    std::string why;
    if (!flood(k, cuts[k].radius, why) || !shape_rim(k, why)) {
      reasons[k] = why;
      status[k] = 0;
      continue;
    }
    // Commit: loop vertices' positions are in pos_ already; record new points, fragments.
    const int32_t m = static_cast<int32_t>(lt_.size());
    std::vector<int32_t> xid(m, -1);
    auto ref_id = [&](int32_t r) {
      if (r >= 0) return r;
      const int32_t j = -r - 1;
      if (xid[j] < 0) {
        xid[j] = m_.num_vertices() + static_cast<int32_t>(new_points_.size());
        new_points_.push_back(xpt_[j]);
      }
      return xid[j];
    };
    nt_begin_.push_back(static_cast<int32_t>(new_tris_.size()));
    for (const auto& f : frag_) {
      new_tris_.push_back({ref_id(f[0]), ref_id(f[1]), ref_id(f[2])});
      new_labels_.push_back(m_.has_labels() ? m_.face_labels[f[3]] : 1);
      new_dead_.push_back(0);
    }
    nt_end_.push_back(static_cast<int32_t>(new_tris_.size()));
    for (int32_t i = 0; i < m; ++i) removed_[lt_[i]] = 1;
    for (int32_t t : replaced_list_) removed_[t] = 1;
    std::vector<int32_t> rim;
    rim.reserve(rim_refs_.size());
    for (int32_t r : rim_refs_) rim.push_back(ref_id(r));
    rims_.push_back(std::move(rim));
    accepted_.push_back(k);
    for (int32_t t : region_tris_) removed_[t] = 1;
  }
  for (int32_t k = 0; k < nc; ++k)
    if (!status[k]) reject(k, reasons[k]);
  improve_bands(cuts);

  // Build the result as a new mesh: kept triangles, then the fragments; vertices
  // compacted in their original order, new points after them.
  const int32_t nv = m_.num_vertices(), nt = m_.num_triangles();
  const int32_t nall = nv + static_cast<int32_t>(new_points_.size());
  std::vector<int32_t> map(nall, -1);
  for (int32_t t = 0; t < nt; ++t)
    if (!removed_[t])
      for (int32_t v : m_.triangles[t]) map[v] = 0;
  for (size_t i = 0; i < new_tris_.size(); ++i)
    if (!new_dead_[i])
      for (int32_t v : new_tris_[i]) map[v] = 0;
  CutResult res;
  int32_t next = 0;
  for (int32_t v = 0; v < nall; ++v)
    if (map[v] == 0) map[v] = next++;
  res.mesh.points.resize(next);
  for (int32_t v = 0; v < nall; ++v)
    if (map[v] >= 0) res.mesh.points[map[v]] = v < nv ? pos_[v] : new_points_[v - nv];
  res.mesh.triangles.reserve(nt + new_tris_.size());
  res.mesh.face_labels.reserve(nt + new_tris_.size());
  for (int32_t t = 0; t < nt; ++t) {
    if (removed_[t]) continue;
    const Tri& f = m_.triangles[t];
    res.mesh.triangles.push_back({map[f[0]], map[f[1]], map[f[2]]});
    res.mesh.face_labels.push_back(m_.has_labels() ? m_.face_labels[t] : 1);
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

}  // namespace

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
                         " " + fmt_point(closed.points[v]));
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
  Truncator tr(closed, topo, p);
  return tr.run(cuts);
}

}  // namespace arbor
