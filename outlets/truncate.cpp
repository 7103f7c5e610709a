#include "outlets/truncate.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.h"
#include "core/geometry.h"

namespace arbor {
namespace {

// Vertex buckets on a uniform grid (CSR), shared by all cuts: built once in O(V).
struct VertexGrid {
  Vec3 origin = Vec3::Zero();
  double cell = 1.0;
  int64_t nx = 1, ny = 1, nz = 1;
  std::vector<int32_t> start, items;
  int64_t cell_of(double x, double o, int64_t n) const {
    const int64_t i = static_cast<int64_t>(std::floor((x - o) / cell));
    return std::min<int64_t>(std::max<int64_t>(i, 0), n - 1);
  }
};

VertexGrid build_grid(const TriMesh& m, double cell) {
  VertexGrid g;
  BoundingBox bb;
  for (const Vec3& p : m.points) bb.extend(p);
  const int64_t limit = std::max<int64_t>(int64_t(1) << 18, 4 * int64_t(m.points.size()));
  for (;;) {
    const Vec3 s = bb.size();
    g.nx = static_cast<int64_t>(s.x() / cell) + 1;
    g.ny = static_cast<int64_t>(s.y() / cell) + 1;
    g.nz = static_cast<int64_t>(s.z() / cell) + 1;
    if (g.nx * g.ny * g.nz <= limit) break;
    cell *= 1.25;
  }
  g.cell = cell;
  g.origin = bb.min;
  const int64_t nc = g.nx * g.ny * g.nz;
  g.start.assign(nc + 1, 0);
  std::vector<int32_t> key(m.points.size());
  for (size_t v = 0; v < m.points.size(); ++v) {
    const Vec3& p = m.points[v];
    const int64_t c =
        g.cell_of(p.x(), g.origin.x(), g.nx) +
        g.nx * (g.cell_of(p.y(), g.origin.y(), g.ny) + g.ny * g.cell_of(p.z(), g.origin.z(), g.nz));
    key[v] = static_cast<int32_t>(c);
    ++g.start[c + 1];
  }
  for (int64_t c = 0; c < nc; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(m.points.size());
  std::vector<int32_t> fill(g.start.begin(), g.start.end() - 1);
  for (size_t v = 0; v < m.points.size(); ++v) g.items[fill[key[v]]++] = static_cast<int32_t>(v);
  return g;
}

double min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e[3] = {b - a, c - b, a - c};
  double best = 180.0;
  for (int i = 0; i < 3; ++i) {
    const Vec3 u = -e[(i + 2) % 3], w = e[i];  // at vertex i: towards prev and next
    const double nu = u.norm(), nw = w.norm();
    if (nu == 0.0 || nw == 0.0) return 0.0;
    const double ang = std::atan2(u.cross(w).norm(), u.dot(w)) * 180.0 / M_PI;
    best = std::min(best, ang);
  }
  return best;
}

std::string fmt_point(const Vec3& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

enum : char { kKept = 0, kOnPlane = 1, kRemoved = 2 };

// Segment intersection in 2D, proper or touching (used for the rim simplicity check).
bool segments_meet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  auto orient = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    const double v = (q - p).x() * (r - p).y() - (q - p).y() * (r - p).x();
    return (v > 0) - (v < 0);
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  auto on_seg = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  if (o1 == 0 && on_seg(a, b, c)) return true;
  if (o2 == 0 && on_seg(a, b, d)) return true;
  if (o3 == 0 && on_seg(c, d, a)) return true;
  if (o4 == 0 && on_seg(c, d, b)) return true;
  return false;
}

void plane_basis(const Vec3& n, Vec3& e1, Vec3& e2) {
  const Vec3 a = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY();
  e1 = n.cross(a).normalized();
  e2 = n.cross(e1);
}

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
  grid_ = build_grid(m_, cell);
  slab_ = lmax;

  loop_begin_.assign(nc, 0);
  loop_end_.assign(nc, 0);
  std::vector<char> status(nc, 0);  // 1 = loop found and free of conflicts
  auto reject = [&](int32_t k, const std::string& why) {
    rejected_.push_back("cut " + std::to_string(k) + " at " + fmt_point(cuts[k].point) + ": " +
                        why);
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
    for (const auto& f : frag_) {
      new_tris_.push_back({ref_id(f[0]), ref_id(f[1]), ref_id(f[2])});
      new_labels_.push_back(m_.has_labels() ? m_.face_labels[f[3]] : 1);
    }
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

  // Build the result as a new mesh: kept triangles, then the fragments; vertices
  // compacted in their original order, new points after them.
  const int32_t nv = m_.num_vertices(), nt = m_.num_triangles();
  const int32_t nall = nv + static_cast<int32_t>(new_points_.size());
  std::vector<int32_t> map(nall, -1);
  for (int32_t t = 0; t < nt; ++t)
    if (!removed_[t])
      for (int32_t v : m_.triangles[t]) map[v] = 0;
  for (const Tri& f : new_tris_)
    for (int32_t v : f) map[v] = 0;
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
    const Tri& f = new_tris_[i];
    res.mesh.triangles.push_back({map[f[0]], map[f[1]], map[f[2]]});
    res.mesh.face_labels.push_back(new_labels_[i]);
  }
  for (auto& rim : rims_)
    for (int32_t& v : rim) v = map[v];
  res.rims = std::move(rims_);
  res.accepted = std::move(accepted_);
  res.rejected = std::move(rejected_);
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
  Truncator tr(closed, topo, p);
  return tr.run(cuts);
}

}  // namespace arbor
