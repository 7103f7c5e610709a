#include "phantoms/phantom.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/errors.h"
#include "core/log.h"
#include "phantoms/phantom_detail.h"

namespace arbor {

using namespace phantom_detail;

namespace {

// The tree's sequential generator (SplitMix64).
struct Rng {
  uint64_t state;
  explicit Rng(uint64_t seed) : state(mix64(seed + 0x632BE59BD9B4E019ULL)) {}
  double uniform() {  // [0, 1)
    state += 0x9E3779B97F4A7C15ULL;
    return static_cast<double>(mix64(state) >> 11) * 0x1.0p-53;
  }
  double symmetric() { return 2.0 * uniform() - 1.0; }  // [-1, 1)
};

// ---------------------------------------------------------------------------------------
// Tree construction.

// Closest distance between segments [p1, q1] and [p2, q2].
double segment_segment_distance(const Vec& p1, const Vec& q1, const Vec& p2, const Vec& q2) {
  const Vec d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-300 && e <= 1e-300) return r.norm();
  if (a <= 1e-300) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-300) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), den = a * e - b * b;
      s = den > 1e-300 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0)
        t = 0.0, s = std::clamp(-c / a, 0.0, 1.0);
      else if (t > 1.0)
        t = 1.0, s = std::clamp((b - c) / a, 0.0, 1.0);
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

double polyline_distance(const std::vector<Vec>& a, const std::vector<Vec>& b) {
  double d = kInf;
  for (size_t i = 0; i + 1 < a.size(); ++i)
    for (size_t j = 0; j + 1 < b.size(); ++j)
      d = std::min(d, segment_segment_distance(a[i], a[i + 1], b[j], b[j + 1]));
  return d;
}

double point_polyline_distance(const Vec& p, const std::vector<Vec>& b) {
  double d = kInf;
  for (size_t j = 0; j + 1 < b.size(); ++j)
    d = std::min(d, segment_segment_distance(p, p, b[j], b[j + 1]));
  return d;
}

void axis_box(const PhantomSegment& s, Vec& lo, Vec& hi) {
  lo = Vec::Constant(kInf), hi = Vec::Constant(-kInf);
  for (const Vec& p : s.axis) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
}

Vec rotate_about(const Vec& v, const Vec& axis, double angle) {  // Rodrigues, |axis| = 1
  return v * std::cos(angle) + axis.cross(v) * std::sin(angle) +
         axis * axis.dot(v) * (1.0 - std::cos(angle));
}

// Circular arc from `start` leaving along `dir`, bending towards `bend` (⊥ dir) by a total
// turn `turn` (radians) over arc length `len`; pieces of at most 10°.
std::vector<Vec> arc_polyline(const Vec& start, const Vec& dir, const Vec& bend, double len,
                              double turn) {
  if (turn <= 1e-9) return {start, start + dir * len};
  const int n = std::max(2, static_cast<int>(std::ceil(turn / (10.0 * kPi / 180.0))));
  const double R = len / turn;
  std::vector<Vec> pts;
  for (int i = 0; i <= n; ++i) {
    const double phi = turn * i / n;
    pts.push_back(start + dir * (R * std::sin(phi)) + bend * (R * (1.0 - std::cos(phi))));
  }
  return pts;
}

struct Builder {
  PhantomTree tree;
  std::vector<Vec> box_lo, box_hi;  // axis boxes of the segments, for a quick reject

  int32_t add(PhantomSegment s) {
    Vec lo, hi;
    axis_box(s, lo, hi);
    box_lo.push_back(lo), box_hi.push_back(hi);
    tree.segments.push_back(std::move(s));
    return static_cast<int32_t>(tree.segments.size() - 1);
  }

  // Clear of every existing segment except `parent` and the segments whose parent is
  // `parent` (the siblings already placed): axis distance > 1.5·(r + r_other).
  bool clear(const PhantomSegment& c, int32_t parent) const {
    Vec lo, hi;
    axis_box(c, lo, hi);
    const double rc = max_radius(c);
    for (size_t i = 0; i < tree.segments.size(); ++i) {
      const PhantomSegment& o = tree.segments[i];
      if (static_cast<int32_t>(i) == parent || o.parent == parent) continue;
      const double need = 1.5 * (rc + max_radius(o));
      if ((lo.array() - need > box_hi[i].array()).any() ||
          (hi.array() + need < box_lo[i].array()).any())
        continue;
      if (polyline_distance(c.axis, o.axis) <= need) return false;
    }
    return true;
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------
// Tips.

namespace phantom_detail {

Vec clear_base(const PhantomTree& t, int32_t s, const std::vector<int32_t>& others, double margin,
               double* arc) {
  const PhantomSegment& seg = t.segments[s];
  std::vector<Vec> pts = seg.axis;
  std::vector<double> r = point_radii(seg);
  if (s == 0) std::reverse(pts.begin(), pts.end()), std::reverse(r.begin(), r.end());
  // The other tubes' pieces once (the same pieces segment_distance would make).
  std::vector<std::vector<Piece>> other_pieces(others.size());
  for (size_t o = 0; o < others.size(); ++o)
    append_pieces(t.segments[others[o]], 0, other_pieces[o]);
  double walked = 0.0;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const double len = (pts[i + 1] - pts[i]).norm();
    const int steps =
        std::max(1, static_cast<int>(std::ceil(len / (0.02 * std::min(r[i], r[i + 1])))));
    for (int k = 0; k < steps; ++k) {
      const double f = static_cast<double>(k) / steps;
      const Vec p = pts[i] + (pts[i + 1] - pts[i]) * f;
      const double rp = r[i] + (r[i + 1] - r[i]) * f;
      bool ok = true;
      for (size_t o = 0; o < others.size() && ok; ++o) {
        double d = kInf;
        for (const Piece& c : other_pieces[o]) d = std::min(d, piece_distance(c, p));
        ok = d >= rp + margin;
      }
      if (ok) {
        if (arc) *arc = walked + len * f;
        return p;
      }
    }
    walked += len;
  }
  if (arc) *arc = walked;
  return pts.back();
}

std::vector<int32_t> junction_others(const PhantomTree& t, int32_t i) {
  const int32_t n = static_cast<int32_t>(t.segments.size());
  std::vector<int32_t> others{t.segments[i].parent};
  for (int32_t j = 1; j < n; ++j)
    if (j != i && t.segments[j].parent == t.segments[i].parent) others.push_back(j);
  return others;
}

double face_radius(const PhantomSegment& s, bool at_end) {
  PhantomSegment open = s;
  open.flat_start = open.flat_end = false;
  std::vector<Piece> pieces;
  append_pieces(open, 0, pieces);
  const Vec c = at_end ? s.axis.back() : s.axis.front();
  const Vec n = at_end ? end_direction(s) : Vec((s.axis[0] - s.axis[1]).normalized());
  const Vec e = any_perpendicular(n);
  auto f = [&](double rho) {
    double d = kInf;
    for (const Piece& pc : pieces) d = std::min(d, cone_distance(pc, c + rho * e));
    return d;
  };
  double lo = 0.0, hi = 4.0 * max_radius(s);
  if (!(f(lo) < 0.0)) return 0.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void set_blend_radius(PhantomTree& t) {
  double rmin = kInf;
  for (const auto& s : t.segments) {
    rmin = std::min({rmin, s.radius_start, s.radius_end});
    for (double r : s.radii) rmin = std::min(rmin, r);
  }
  t.blend_radius = 0.2 * rmin;
}

void make_tips(PhantomTree& t, const std::vector<std::string>& kinds) {
  const int32_t n = static_cast<int32_t>(t.segments.size());
  std::vector<int32_t> child_count(n, 0);
  for (const auto& s : t.segments)
    if (s.parent >= 0) ++child_count[s.parent];
  auto kind_of = [&](int32_t i, bool flat) -> std::string {
    if (static_cast<size_t>(i) < kinds.size() && !kinds[i].empty()) return kinds[i];
    return flat ? "flat" : "round";
  };
  t.tips.clear();
  // Root.
  {
    const PhantomSegment& r = t.segments[0];
    std::vector<int32_t> children;
    for (int32_t i = 1; i < n; ++i)
      if (t.segments[i].parent == 0) children.push_back(i);
    PhantomTip tip;
    tip.is_root = true;
    tip.axis = (r.axis[0] - r.axis[1]).normalized();
    tip.radius = r.radius_start;
    tip.end = t.border_cut ? t.border_point : Vec(r.axis[0] + tip.axis * r.radius_start);
    if (r.flat_start) tip.end = r.axis[0], tip.radius = face_radius(r, false);
    tip.base = children.empty() ? r.axis.back() : clear_base(t, 0, children, t.blend_radius);
    tip.kind = t.border_cut ? std::string("flat") : kind_of(0, r.flat_start);
    tip.flat = t.border_cut || r.flat_start;
    tip.path.assign(r.axis.rbegin(), r.axis.rend());
    tip.path.push_back(tip.end);
    t.tips.push_back(tip);
  }
  // `kind` of a lone tube's far end: kinds[1] (kinds[0] is its root end).
  auto leaf_tip = [&](int32_t i, const Vec& base, const std::string& kind) {
    const PhantomSegment& s = t.segments[i];
    PhantomTip tip;
    tip.axis = end_direction(s);
    tip.radius = s.radius_end;
    tip.end = s.axis.back() + tip.axis * s.radius_end;
    if (s.flat_end) tip.end = s.axis.back(), tip.radius = face_radius(s, true);
    tip.base = base;
    tip.kind = kind;
    tip.flat = s.flat_end;
    tip.path = s.axis;
    tip.path.push_back(tip.end);
    t.tips.push_back(tip);
  };
  if (n == 1) {
    // A lone tube: its far end is a leaf too.
    const bool flat = t.segments[0].flat_end;
    leaf_tip(
        0, t.border_cut ? t.border_point : t.segments[0].axis.front(),
        kinds.size() > 1 && !kinds[1].empty() ? kinds[1] : std::string(flat ? "flat" : "round"));
  }
  for (int32_t i = 1; i < n; ++i) {
    if (child_count[i] != 0) continue;
    leaf_tip(i, clear_base(t, i, junction_others(t, i), t.blend_radius),
             kind_of(i, t.segments[i].flat_end));
  }
}

}  // namespace phantom_detail

namespace {

void finish_tips(PhantomTree& t) {
  set_blend_radius(t);
  make_tips(t);
}

void require(bool ok, const std::string& msg) {
  if (!ok) throw InvalidInput("phantom: " + msg);
}

void validate(const PhantomParams& p) {
  require(p.generations >= 0 && p.generations <= 12,
          "generations = " + std::to_string(p.generations) + " must be in [0, 12]");
  require(std::isfinite(p.root_radius) && p.root_radius > 0,
          "root_radius = " + num(p.root_radius) + " must be positive");
  require(std::isfinite(p.min_radius) && p.min_radius >= 0,
          "min_radius = " + num(p.min_radius) + " must be ≥ 0");
  require(std::isfinite(p.length_factor) && p.length_factor >= 2,
          "length_factor = " + num(p.length_factor) + " must be ≥ 2");
  require(p.murray_exponent >= 1 && p.murray_exponent <= 10,
          "murray_exponent = " + num(p.murray_exponent) + " must be in [1, 10]");
  require(p.asymmetry >= 0 && p.asymmetry <= 0.9,
          "asymmetry = " + num(p.asymmetry) + " must be in [0, 0.9]");
  require(p.branch_angle_deg > 0 && p.branch_angle_deg <= 80,
          "branch_angle_deg = " + num(p.branch_angle_deg) + " must be in (0, 80]");
  require(p.curvature >= 0 && p.curvature <= 1.5,
          "curvature = " + num(p.curvature) + " must be in [0, 1.5]");
  require(std::isfinite(p.spacing) && p.spacing > 0,
          "spacing = " + num(p.spacing) + " must be positive");
  require(p.noise_sigma >= 0 && std::isfinite(p.noise_sigma),
          "noise_sigma = " + num(p.noise_sigma) + " must be ≥ 0");
  require(p.blur_sigma_mm >= 0 && std::isfinite(p.blur_sigma_mm),
          "blur_sigma_mm = " + num(p.blur_sigma_mm) + " must be ≥ 0");
  require(std::isfinite(p.foreground) && std::isfinite(p.background),
          "foreground and background must be finite");
  auto in01 = [](double v) { return v >= 0 && v <= 1; };
  require(in01(p.stub_share), "stub_share = " + num(p.stub_share) + " must be in [0, 1]");
  require(in01(p.flat_end_share),
          "flat_end_share = " + num(p.flat_end_share) + " must be in [0, 1]");
  require(p.stub_share + p.flat_end_share <= 1.0 + 1e-12,
          "stub_share + flat_end_share = " + num(p.stub_share + p.flat_end_share) + " must be ≤ 1");
  require(std::isfinite(p.stub_min_radii) && p.stub_min_radii >= 1,
          "stub_min_radii = " + num(p.stub_min_radii) + " must be ≥ 1");
  require(std::isfinite(p.stub_max_radii) && p.stub_max_radii >= p.stub_min_radii,
          "stub_max_radii = " + num(p.stub_max_radii) + " must be ≥ stub_min_radii (" +
              num(p.stub_min_radii) + ")");
  require(in01(p.stub_taper_share),
          "stub_taper_share = " + num(p.stub_taper_share) + " must be in [0, 1]");
  require(p.stub_taper > 0 && p.stub_taper < 1,
          "stub_taper = " + num(p.stub_taper) + " must be in (0, 1)");
  require(p.flare_ratio >= 1 && p.flare_ratio <= 3,
          "flare_ratio = " + num(p.flare_ratio) + " must be in [1, 3]");
  require(p.bulb_ratio >= 1.3 && p.bulb_ratio <= 3,
          "bulb_ratio = " + num(p.bulb_ratio) + " must be in [1.3, 3]");
  require(p.root_end == PhantomEnd::round || !p.cut_root_at_border,
          "root_end = " + phantom_end_name(p.root_end) +
              " needs cut_root_at_border off (the border cut is the root end)");
  const bool xyz_zero = p.spacing_xyz == Vec::Zero();
  require(xyz_zero || ((p.spacing_xyz.array() > 0).all() && p.spacing_xyz.allFinite()),
          "spacing_xyz = " + num(p.spacing_xyz[0]) + "," + num(p.spacing_xyz[1]) + "," +
              num(p.spacing_xyz[2]) + " must be positive on every axis (or all zero)");
  require(p.label_noise >= 0 && p.label_noise <= 0.5,
          "label_noise = " + num(p.label_noise) + " must be in [0, 0.5]");
  require(p.label_islands >= 0,
          "label_islands = " + std::to_string(p.label_islands) + " must be >= 0");
}

PhantomSegment straight(const Vec& a, const Vec& b, double r, int32_t parent, int32_t gen) {
  PhantomSegment s;
  s.axis = {a, b};
  s.radius_start = s.radius_end = r;
  s.parent = parent;
  s.generation = gen;
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------

PhantomEnd parse_phantom_end(const std::string& name, const std::string& option) {
  if (name == "round") return PhantomEnd::round;
  if (name == "flat") return PhantomEnd::flat;
  if (name == "flared") return PhantomEnd::flared;
  if (name == "bulbous") return PhantomEnd::bulbous;
  throw InvalidInput(option + ": '" + name +
                     "' is not an end shape (round, flat, flared or bulbous)");
}

std::string phantom_end_name(PhantomEnd e) {
  switch (e) {
    case PhantomEnd::flat:
      return "flat";
    case PhantomEnd::flared:
      return "flared";
    case PhantomEnd::bulbous:
      return "bulbous";
    default:
      return "round";
  }
}

double PhantomTree::signed_distance(const Eigen::Vector3d& p) const {
  TwoNearest nn;
  std::vector<Piece> pieces;
  for (size_t s = 0; s < segments.size(); ++s) {
    pieces.clear();
    append_pieces(segments[s], static_cast<int32_t>(s), pieces);
    for (const Piece& c : pieces) nn.add(c, piece_distance(c, p));
  }
  return nn.value(blend_radius);
}

BoundingBox PhantomTree::bounds() const {
  BoundingBox b;
  for (const Piece& c : tree_pieces(*this)) {
    Vec lo, hi;
    solid_box(c, lo, hi);
    if ((lo.array() <= hi.array()).all()) b.extend(lo), b.extend(hi);
  }
  if (border_cut) {
    // The root runs along ±a grid axis here (border_normal is a unit axis vector).
    for (int a = 0; a < 3; ++a) {
      if (border_normal[a] > 0.5) b.max[a] = std::min(b.max[a], border_point[a]);
      if (border_normal[a] < -0.5) b.min[a] = std::max(b.min[a], border_point[a]);
    }
  }
  return b;
}

PhantomTree make_phantom_tree(const PhantomParams& p) {
  validate(p);
  Rng rng(p.seed);
  Builder bld;
  const double r0 = p.root_radius;
  const Vec down = -Vec::UnitZ();
  const double root_len = p.length_factor * r0;
  {
    // With a border cut the root starts 3 radii above the border plane z = 0.
    const Vec start = p.cut_root_at_border ? Vec(0, 0, 3.0 * r0) : Vec::Zero();
    bld.add(straight(start, Vec(0, 0, -root_len), r0, -1, 0));
  }
  bld.tree.border_cut = p.cut_root_at_border;
  bld.tree.border_point = Vec::Zero();
  bld.tree.border_normal = Vec::UnitZ();

  struct Node {
    int32_t seg;
    Vec spread;  // unit, ⊥ the end direction: the children separate along ±spread
  };
  std::vector<Node> queue{{0, Vec::UnitX()}};
  const double k = p.murray_exponent;
  const double theta0 = p.branch_angle_deg * kPi / 180.0;
  for (size_t head = 0; head < queue.size(); ++head) {
    const Node node = queue[head];
    const PhantomSegment parent = bld.tree.segments[node.seg];
    if (parent.generation >= p.generations) continue;
    const Vec t = node.seg == 0 ? down : end_direction(parent);
    const Vec J = parent.axis.back();
    const double r = parent.radius_end;
    // Murray split: r1^k = f r^k, r2^k = (1 − f) r^k, f ≥ 1/2.
    const double f = p.asymmetry > 0 ? 0.5 + 0.5 * p.asymmetry * (0.7 + 0.3 * rng.uniform()) : 0.5;
    const double rc[2] = {r * std::pow(f, 1.0 / k), r * std::pow(1.0 - f, 1.0 / k)};
    if (p.min_radius > 0 && rc[1] < p.min_radius) continue;
    bool placed = false;
    PhantomSegment cand[2];
    Vec spread = node.spread;
    for (int attempt = 0; attempt < 16 && !placed; ++attempt) {
      // The first attempt keeps the planned plane (jittered), later ones any roll.
      const double roll = attempt == 0 ? 0.35 * rng.symmetric() : 2.0 * kPi * rng.uniform();
      spread = rotate_about(node.spread, t, roll);
      const double theta = theta0 * (1.0 + 0.15 * rng.symmetric());
      const double w0 =
          rc[1] * rc[1] / (rc[0] * rc[0] + rc[1] * rc[1]);  // the thinner child turns more
      const double th[2] = {2.0 * theta * w0, 2.0 * theta * (1.0 - w0)};
      const double shrink = std::pow(0.92, attempt);
      bool ok = true;
      for (int c = 0; c < 2; ++c) {
        const double side = c == 0 ? 1.0 : -1.0;
        const Vec dir = (t * std::cos(th[c]) + spread * (side * std::sin(th[c]))).normalized();
        const double len = p.length_factor * rc[c] * (1.0 + 0.15 * rng.symmetric()) * shrink;
        const double turn = p.curvature * (kPi / 3.0) * (0.75 + 0.5 * rng.uniform());
        const Vec bend = rotate_about(any_perpendicular(dir), dir, 2.0 * kPi * rng.uniform());
        cand[c].axis = arc_polyline(J, dir, bend, len, turn);
        cand[c].radius_start = cand[c].radius_end = rc[c];
        cand[c].parent = node.seg;
        cand[c].generation = parent.generation + 1;
        ok = ok && bld.clear(cand[c], node.seg);
      }
      // The two children must also stay apart beyond the junction region.
      if (ok) {
        const double need = 1.5 * (rc[0] + rc[1]);
        ok = point_polyline_distance(cand[0].axis.back(), cand[1].axis) > need &&
             point_polyline_distance(cand[1].axis.back(), cand[0].axis) > need;
      }
      placed = ok;
    }
    if (!placed) continue;  // the junction stays a leaf
    for (int c = 0; c < 2; ++c) {
      const int32_t id = bld.add(cand[c]);
      const Vec d = end_direction(bld.tree.segments[id]);
      // Next plane: roughly perpendicular to this one.
      Vec next = t.cross(spread);
      next = next - d * d.dot(next);
      if (next.norm() < 1e-6) next = any_perpendicular(d);
      next = rotate_about(next.normalized(), d, 0.45 * rng.symmetric());
      queue.push_back({id, next});
    }
  }
  finish_tips(bld.tree);
  if (shapes_ends(p)) shape_ends(bld.tree, p);
  return bld.tree;
}

PhantomTree make_y_bifurcation(double radius, double angle_deg) {
  if (!(radius > 0) || !std::isfinite(radius))
    throw InvalidInput("make_y_bifurcation: radius " + num(radius) + " must be positive");
  if (!(angle_deg > 0 && angle_deg <= 80))
    throw InvalidInput("make_y_bifurcation: angle " + num(angle_deg) +
                       " must be in (0, 80] degrees");
  PhantomTree t;
  const double L = 7.0 * radius, a = angle_deg * kPi / 180.0;
  const Vec J(0, 0, -L);
  t.segments.push_back(straight(Vec::Zero(), J, radius, -1, 0));
  t.segments.push_back(straight(J, J + L * Vec(std::sin(a), 0, -std::cos(a)), radius, 0, 1));
  t.segments.push_back(straight(J, J + L * Vec(-std::sin(a), 0, -std::cos(a)), radius, 0, 1));
  finish_tips(t);
  return t;
}

PhantomTree make_trifurcation(double radius) {
  if (!(radius > 0) || !std::isfinite(radius))
    throw InvalidInput("make_trifurcation: radius " + num(radius) + " must be positive");
  PhantomTree t;
  const double L = 7.0 * radius, a = 40.0 * kPi / 180.0;
  const Vec J(0, 0, -L);
  t.segments.push_back(straight(Vec::Zero(), J, radius, -1, 0));
  for (int c = 0; c < 3; ++c) {
    const double phi = 2.0 * kPi * c / 3.0;
    const Vec d(std::sin(a) * std::cos(phi), std::sin(a) * std::sin(phi), -std::cos(a));
    t.segments.push_back(straight(J, J + L * d, radius, 0, 1));
  }
  finish_tips(t);
  return t;
}

PhantomTree scale_phantom_tree(const PhantomTree& tree, double factor) {
  if (!(factor > 0) || !std::isfinite(factor))
    throw InvalidInput("scale_phantom_tree: factor " + num(factor) + " must be positive");
  PhantomTree t = tree;
  for (PhantomSegment& s : t.segments) {
    for (Vec& q : s.axis) q *= factor;
    s.radius_start *= factor, s.radius_end *= factor;
    for (double& r : s.radii) r *= factor;
  }
  for (PhantomTip& tip : t.tips) {
    tip.end *= factor, tip.base *= factor, tip.radius *= factor;
    tip.opening *= factor, tip.opening_radius *= factor;
    for (Vec& q : tip.path) q *= factor;
  }
  t.blend_radius *= factor;
  t.border_point *= factor;
  return t;
}

nlohmann::json phantom_truth_json(const PhantomTree& tree) {
  double rmin = kInf;
  for (const auto& s : tree.segments) {
    rmin = std::min({rmin, s.radius_start, s.radius_end});
    for (double r : s.radii) rmin = std::min(rmin, r);
  }
  double h = rmin / 8.0;
  if (!tree.segments.empty()) {
    BoundingBox b;
    for (const Piece& c : tree_pieces(tree)) {
      Vec lo, hi;
      solid_box(c, lo, hi);
      if ((lo.array() <= hi.array()).all()) b.extend(lo), b.extend(hi);
    }
    const double box = (b.size().array() + 4.0 * h).prod();
    h = std::max(h, std::cbrt(box / 6e7));
  }
  auto arr = [](const Vec& v) { return nlohmann::json::array({v[0], v[1], v[2]}); };
  nlohmann::json tips = nlohmann::json::array();
  for (const PhantomTip& t : tree.tips)
    tips.push_back({{"end", arr(t.end)},
                    {"axis", arr(t.axis)},
                    {"radius", t.radius},
                    {"base", arr(t.base)},
                    {"role", t.is_root ? "root" : "leaf"},
                    {"kind", t.kind},
                    {"flat", t.flat}});
  return {{"format", "arbormesh.phantom/1"},
          {"tips", tips},
          {"volume_mm3", tree.segments.empty() ? 0.0 : phantom_volume(tree, h)},
          {"volume_spacing_mm", h},
          {"segments", tree.segments.size()},
          {"blend_radius_mm", tree.blend_radius}};
}

}  // namespace arbor
