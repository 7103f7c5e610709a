#include "workflows/phantom.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/errors.h"
#include "core/log.h"

namespace arbor {
namespace {

using Vec = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// ---------------------------------------------------------------------------------------
// Random numbers: SplitMix64, so that a seed gives the same tree with any standard library.
uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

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
// Round cone: convex hull of the sphere (a, ra) and the sphere (b, rb).
struct Piece {
  Vec a, b, u;          // u = unit axis a→b
  double len = 0, ra = 0, rb = 0;
  double ny = 0, nx = 1;  // outward normal of the cone side in (axial, radial) coordinates
  bool degenerate = false;  // one sphere contains the other
  int32_t seg = 0;
};

Piece make_piece(const Vec& a, const Vec& b, double ra, double rb, int32_t seg) {
  Piece c;
  c.a = a, c.b = b, c.ra = ra, c.rb = rb, c.seg = seg;
  c.len = (b - a).norm();
  c.degenerate = c.len <= std::abs(ra - rb) + 1e-12 * (1.0 + ra + rb);
  if (!c.degenerate) {
    c.u = (b - a) / c.len;
    c.ny = (ra - rb) / c.len;
    c.nx = std::sqrt(std::max(0.0, 1.0 - c.ny * c.ny));
  } else {
    c.u = Vec::UnitZ();
  }
  return c;
}

// In the half-plane (y along the axis from a, x ≥ 0 the distance from the axis), the side
// of the hull is the line tangent to both circles with unit normal n = (ny, nx); the
// tangent points are at parameter s = 0 and s = len·nx along t = (nx, −ny). Points whose
// projection falls before/after them are nearest to a sphere, the others to the side.
double piece_distance(const Piece& c, const Vec& p) {
  if (c.degenerate) return std::min((p - c.a).norm() - c.ra, (p - c.b).norm() - c.rb);
  const Vec q = p - c.a;
  const double y = q.dot(c.u);
  const double x = std::sqrt(std::max(0.0, q.squaredNorm() - y * y));
  const double s = c.nx * y - c.ny * x;
  if (s < 0.0) return std::sqrt(y * y + x * x) - c.ra;
  if (s > c.len * c.nx) return std::sqrt((y - c.len) * (y - c.len) + x * x) - c.rb;
  return c.ny * y + c.nx * x - c.ra;
}

// Radius at the start of every polyline point, linear in arc length.
std::vector<double> point_radii(const PhantomSegment& s) {
  std::vector<double> arc(s.axis.size(), 0.0);
  for (size_t i = 1; i < s.axis.size(); ++i) arc[i] = arc[i - 1] + (s.axis[i] - s.axis[i - 1]).norm();
  const double total = arc.back();
  std::vector<double> r(s.axis.size());
  for (size_t i = 0; i < r.size(); ++i) {
    const double t = total > 0 ? arc[i] / total : 0.0;
    r[i] = s.radius_start + (s.radius_end - s.radius_start) * t;
  }
  return r;
}

void append_pieces(const PhantomSegment& s, int32_t seg, std::vector<Piece>& out) {
  const std::vector<double> r = point_radii(s);
  for (size_t i = 0; i + 1 < s.axis.size(); ++i) out.push_back(make_piece(s.axis[i], s.axis[i + 1], r[i], r[i + 1], seg));
}

std::vector<Piece> tree_pieces(const PhantomTree& t) {
  std::vector<Piece> pieces;
  for (size_t s = 0; s < t.segments.size(); ++s) append_pieces(t.segments[s], static_cast<int32_t>(s), pieces);
  return pieces;
}

double segment_distance(const PhantomSegment& s, const Vec& p) {
  const std::vector<double> r = point_radii(s);
  double d = kInf;
  for (size_t i = 0; i + 1 < s.axis.size(); ++i)
    d = std::min(d, piece_distance(make_piece(s.axis[i], s.axis[i + 1], r[i], r[i + 1], 0), p));
  return d;
}

// Polynomial smooth minimum of width k (Quílez): equal to min when |a − b| ≥ k.
double smooth_min(double a, double b, double k) {
  if (k <= 0.0 || !(b < kInf)) return std::min(a, b);
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * h * h * k;
}

// Keeps the two smallest per-segment distances of pieces visited in segment order.
struct TwoNearest {
  double d1 = kInf, d2 = kInf, cur = kInf;
  int32_t seg = -1;
  void add(const Piece& c, double d) {
    if (c.seg != seg) flush(), seg = c.seg, cur = kInf;
    cur = std::min(cur, d);
  }
  void flush() {
    if (cur < d1) d2 = d1, d1 = cur;
    else if (cur < d2) d2 = cur;
    cur = kInf;
  }
  double value(double k) {
    flush();
    return smooth_min(d1, d2, k);
  }
};

// ---------------------------------------------------------------------------------------
// Coarse uniform grid of piece lists (CSR): a piece is listed in every cell that its box,
// grown by `band`, touches; so every piece nearer than `band` to a point is in its cell.
struct PieceGrid {
  Vec lo = Vec::Zero();
  double cell = 1.0;
  int64_t n[3] = {1, 1, 1};
  std::vector<int64_t> start;  // n0·n1·n2 + 1
  std::vector<int32_t> items;
  double band = 0.0;

  int64_t cell_of(const Vec& p) const {
    int64_t c[3];
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor((p[a] - lo[a]) / cell);
      if (!(f >= 0.0) || f >= static_cast<double>(n[a])) return -1;
      c[a] = static_cast<int64_t>(f);
    }
    return c[0] + n[0] * (c[1] + n[1] * c[2]);
  }
};

void piece_box(const Piece& c, Vec& lo, Vec& hi) {
  lo = (c.a.array() - c.ra).min(c.b.array() - c.rb).matrix();
  hi = (c.a.array() + c.ra).max(c.b.array() + c.rb).matrix();
}

PieceGrid build_grid(const std::vector<Piece>& pieces, double band) {
  PieceGrid g;
  g.band = band;
  Vec lo = Vec::Constant(kInf), hi = Vec::Constant(-kInf);
  for (const Piece& c : pieces) {
    Vec a, b;
    piece_box(c, a, b);
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(b);
  }
  if (pieces.empty()) lo = hi = Vec::Zero();
  lo.array() -= band;
  hi.array() += band;
  const Vec ext = (hi - lo).cwiseMax(1e-9);
  // About 64 cells along the longest side, and cells no smaller than the band.
  g.cell = std::max(ext.maxCoeff() / 64.0, band);
  for (int a = 0; a < 3; ++a) g.n[a] = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(ext[a] / g.cell)));
  g.lo = lo;
  const int64_t cells = g.n[0] * g.n[1] * g.n[2];
  g.start.assign(static_cast<size_t>(cells + 1), 0);
  auto range = [&](const Piece& c, int64_t r0[3], int64_t r1[3]) {
    Vec a, b;
    piece_box(c, a, b);
    for (int k = 0; k < 3; ++k) {
      r0[k] = std::clamp<int64_t>(static_cast<int64_t>(std::floor((a[k] - band - g.lo[k]) / g.cell)), 0, g.n[k] - 1);
      r1[k] = std::clamp<int64_t>(static_cast<int64_t>(std::floor((b[k] + band - g.lo[k]) / g.cell)), 0, g.n[k] - 1);
    }
  };
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int64_t> fill;
    if (pass == 1) {
      for (int64_t i = 0; i < cells; ++i) g.start[i + 1] += g.start[i];
      g.items.resize(static_cast<size_t>(g.start[cells]));
      fill.assign(g.start.begin(), g.start.end() - 1);
    }
    for (size_t pi = 0; pi < pieces.size(); ++pi) {
      int64_t r0[3], r1[3];
      range(pieces[pi], r0, r1);
      for (int64_t z = r0[2]; z <= r1[2]; ++z)
        for (int64_t y = r0[1]; y <= r1[1]; ++y)
          for (int64_t x = r0[0]; x <= r1[0]; ++x) {
            const int64_t id = x + g.n[0] * (y + g.n[1] * z);
            if (pass == 0) ++g.start[id + 1];
            else g.items[static_cast<size_t>(fill[id]++)] = static_cast<int32_t>(pi);
          }
    }
  }
  return g;
}

// Signed distance through the grid; `band` where no piece is listed.
double grid_distance(const PieceGrid& g, const std::vector<Piece>& pieces, double blend, const Vec& p) {
  const int64_t c = g.cell_of(p);
  if (c < 0) return g.band;
  const int64_t b = g.start[c], e = g.start[c + 1];
  if (b == e) return g.band;
  TwoNearest nn;
  for (int64_t i = b; i < e; ++i) {
    const Piece& pc = pieces[g.items[i]];
    nn.add(pc, piece_distance(pc, p));
  }
  return std::min(nn.value(blend), g.band);
}

void check_geometry(const ImageGeometry& g, const char* who) {
  for (int a = 0; a < 3; ++a) {
    if (g.size[a] <= 0) throw InvalidInput(std::string(who) + ": empty image geometry");
    if (!(g.spacing[a] > 0)) throw InvalidInput(std::string(who) + ": spacing must be positive");
  }
}

// Calls f(voxel index, world point) for every voxel, z slices in parallel.
template <class F>
void for_each_voxel(const ImageGeometry& g, F&& f) {
  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  const Eigen::Matrix3d m = g.direction * g.spacing.asDiagonal();
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t k = 0; k < nz; ++k) {
    for (int64_t j = 0; j < ny; ++j) {
      const Vec row = g.origin + m.col(1) * static_cast<double>(j) + m.col(2) * static_cast<double>(k);
      const int64_t base = nx * (j + ny * k);
      for (int64_t i = 0; i < nx; ++i) f(base + i, Vec(row + m.col(0) * static_cast<double>(i)));
    }
  }
}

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
      if (t < 0.0) t = 0.0, s = std::clamp(-c / a, 0.0, 1.0);
      else if (t > 1.0) t = 1.0, s = std::clamp((b - c) / a, 0.0, 1.0);
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

double polyline_distance(const std::vector<Vec>& a, const std::vector<Vec>& b) {
  double d = kInf;
  for (size_t i = 0; i + 1 < a.size(); ++i)
    for (size_t j = 0; j + 1 < b.size(); ++j) d = std::min(d, segment_segment_distance(a[i], a[i + 1], b[j], b[j + 1]));
  return d;
}

double point_polyline_distance(const Vec& p, const std::vector<Vec>& b) {
  double d = kInf;
  for (size_t j = 0; j + 1 < b.size(); ++j) d = std::min(d, segment_segment_distance(p, p, b[j], b[j + 1]));
  return d;
}

double max_radius(const PhantomSegment& s) { return std::max(s.radius_start, s.radius_end); }

void axis_box(const PhantomSegment& s, Vec& lo, Vec& hi) {
  lo = Vec::Constant(kInf), hi = Vec::Constant(-kInf);
  for (const Vec& p : s.axis) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
}

// A unit vector perpendicular to v.
Vec any_perpendicular(const Vec& v) {
  const Vec t = std::abs(v.x()) < 0.9 ? Vec::UnitX() : Vec::UnitY();
  return (t - v * v.dot(t)).normalized();
}

Vec rotate_about(const Vec& v, const Vec& axis, double angle) {  // Rodrigues, |axis| = 1
  return v * std::cos(angle) + axis.cross(v) * std::sin(angle) + axis * axis.dot(v) * (1.0 - std::cos(angle));
}

// Circular arc from `start` leaving along `dir`, bending towards `bend` (⊥ dir) by a total
// turn `turn` (radians) over arc length `len`; pieces of at most 10°.
std::vector<Vec> arc_polyline(const Vec& start, const Vec& dir, const Vec& bend, double len, double turn) {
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

Vec end_direction(const PhantomSegment& s) {
  return (s.axis[s.axis.size() - 1] - s.axis[s.axis.size() - 2]).normalized();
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
      if ((lo.array() - need > box_hi[i].array()).any() || (hi.array() + need < box_lo[i].array()).any()) continue;
      if (polyline_distance(c.axis, o.axis) <= need) return false;
    }
    return true;
  }
};

// Walks from the junction end of segment `s` (its start, or its end for the root) until a
// sphere of the tube's radius around the axis point is clear (by `margin`) of the other
// tubes meeting at that junction. Returns that axis point.
Vec clear_base(const PhantomTree& t, int32_t s, const std::vector<int32_t>& others, double margin) {
  const PhantomSegment& seg = t.segments[s];
  std::vector<Vec> pts = seg.axis;
  std::vector<double> r = point_radii(seg);
  if (s == 0) std::reverse(pts.begin(), pts.end()), std::reverse(r.begin(), r.end());
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const double len = (pts[i + 1] - pts[i]).norm();
    const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.02 * std::min(r[i], r[i + 1])))));
    for (int k = 0; k < steps; ++k) {
      const double f = static_cast<double>(k) / steps;
      const Vec p = pts[i] + (pts[i + 1] - pts[i]) * f;
      const double rp = r[i] + (r[i + 1] - r[i]) * f;
      bool ok = true;
      for (int32_t o : others) ok = ok && segment_distance(t.segments[o], p) >= rp + margin;
      if (ok) return p;
    }
  }
  return pts.back();
}

void finish_tips(PhantomTree& t) {
  const int32_t n = static_cast<int32_t>(t.segments.size());
  std::vector<int32_t> child_count(n, 0);
  for (const auto& s : t.segments)
    if (s.parent >= 0) ++child_count[s.parent];
  double rmin = kInf;
  for (const auto& s : t.segments) rmin = std::min({rmin, s.radius_start, s.radius_end});
  t.blend_radius = 0.2 * rmin;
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
    tip.base = children.empty() ? r.axis.back() : clear_base(t, 0, children, t.blend_radius);
    t.tips.push_back(tip);
  }
  if (n == 1) {
    // A lone tube: its far end is a leaf too.
    const PhantomSegment& s = t.segments[0];
    PhantomTip tip;
    tip.axis = end_direction(s);
    tip.radius = s.radius_end;
    tip.end = s.axis.back() + tip.axis * s.radius_end;
    tip.base = t.border_cut ? t.border_point : s.axis.front();
    t.tips.push_back(tip);
  }
  for (int32_t i = 1; i < n; ++i) {
    if (child_count[i] != 0) continue;
    const PhantomSegment& s = t.segments[i];
    std::vector<int32_t> others{s.parent};
    for (int32_t j = 1; j < n; ++j)
      if (j != i && t.segments[j].parent == s.parent) others.push_back(j);
    PhantomTip tip;
    tip.axis = end_direction(s);
    tip.radius = s.radius_end;
    tip.end = s.axis.back() + tip.axis * s.radius_end;
    tip.base = clear_base(t, i, others, t.blend_radius);
    t.tips.push_back(tip);
  }
}

void require(bool ok, const std::string& msg) {
  if (!ok) throw InvalidInput("phantom: " + msg);
}

void validate(const PhantomParams& p) {
  require(p.generations >= 0 && p.generations <= 12, "generations = " + std::to_string(p.generations) + " must be in [0, 12]");
  require(std::isfinite(p.root_radius) && p.root_radius > 0, "root_radius = " + num(p.root_radius) + " must be positive");
  require(std::isfinite(p.min_radius) && p.min_radius >= 0, "min_radius = " + num(p.min_radius) + " must be ≥ 0");
  require(std::isfinite(p.length_factor) && p.length_factor >= 2, "length_factor = " + num(p.length_factor) + " must be ≥ 2");
  require(p.murray_exponent >= 1 && p.murray_exponent <= 10, "murray_exponent = " + num(p.murray_exponent) + " must be in [1, 10]");
  require(p.asymmetry >= 0 && p.asymmetry <= 0.9, "asymmetry = " + num(p.asymmetry) + " must be in [0, 0.9]");
  require(p.branch_angle_deg > 0 && p.branch_angle_deg <= 80,
          "branch_angle_deg = " + num(p.branch_angle_deg) + " must be in (0, 80]");
  require(p.curvature >= 0 && p.curvature <= 1.5, "curvature = " + num(p.curvature) + " must be in [0, 1.5]");
  require(std::isfinite(p.spacing) && p.spacing > 0, "spacing = " + num(p.spacing) + " must be positive");
  require(p.noise_sigma >= 0 && std::isfinite(p.noise_sigma), "noise_sigma = " + num(p.noise_sigma) + " must be ≥ 0");
  require(p.blur_sigma_mm >= 0 && std::isfinite(p.blur_sigma_mm), "blur_sigma_mm = " + num(p.blur_sigma_mm) + " must be ≥ 0");
  require(std::isfinite(p.foreground) && std::isfinite(p.background), "foreground and background must be finite");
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

double PhantomTree::signed_distance(const Eigen::Vector3d& p) const {
  TwoNearest nn;
  for (size_t s = 0; s < segments.size(); ++s) {
    const PhantomSegment& seg = segments[s];
    const std::vector<double> r = point_radii(seg);
    for (size_t i = 0; i + 1 < seg.axis.size(); ++i) {
      const Piece c = make_piece(seg.axis[i], seg.axis[i + 1], r[i], r[i + 1], static_cast<int32_t>(s));
      nn.add(c, piece_distance(c, p));
    }
  }
  return nn.value(blend_radius);
}

BoundingBox PhantomTree::bounds() const {
  BoundingBox b;
  for (const Piece& c : tree_pieces(*this)) {
    Vec lo, hi;
    piece_box(c, lo, hi);
    b.extend(lo), b.extend(hi);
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
      const double w0 = rc[1] * rc[1] / (rc[0] * rc[0] + rc[1] * rc[1]);  // the thinner child turns more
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
  return bld.tree;
}

PhantomTree make_y_bifurcation(double radius, double angle_deg) {
  if (!(radius > 0) || !std::isfinite(radius)) throw InvalidInput("make_y_bifurcation: radius " + num(radius) + " must be positive");
  if (!(angle_deg > 0 && angle_deg <= 80))
    throw InvalidInput("make_y_bifurcation: angle " + num(angle_deg) + " must be in (0, 80] degrees");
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
  if (!(radius > 0) || !std::isfinite(radius)) throw InvalidInput("make_trifurcation: radius " + num(radius) + " must be positive");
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

ImageGeometry phantom_geometry(const PhantomTree& tree, double spacing, int pad_voxels, const Eigen::Matrix3d& direction) {
  if (!(spacing > 0) || !std::isfinite(spacing)) throw InvalidInput("phantom_geometry: spacing " + num(spacing) + " must be positive");
  if (pad_voxels < 0) throw InvalidInput("phantom_geometry: pad_voxels " + std::to_string(pad_voxels) + " must be ≥ 0");
  if ((direction.transpose() * direction - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9)
    throw InvalidInput("phantom_geometry: the direction matrix is not orthonormal");
  if (tree.segments.empty()) throw InvalidInput("phantom_geometry: the tree has no segment");
  const Eigen::Matrix3d dt = direction.transpose();
  // Box in the grid frame: spheres are rotation invariant, so a piece's box there is the
  // box of its rotated end points grown by the radii.
  Vec lo = Vec::Constant(kInf), hi = Vec::Constant(-kInf);
  for (const Piece& c : tree_pieces(tree)) {
    const Vec a = dt * c.a, b = dt * c.b;
    lo = lo.cwiseMin((a.array() - c.ra).min(b.array() - c.rb).matrix());
    hi = hi.cwiseMax((a.array() + c.ra).max(b.array() + c.rb).matrix());
  }
  ImageGeometry g;
  g.spacing = Vec::Constant(spacing);
  g.direction = direction;
  Vec origin_f = lo.array() - pad_voxels * spacing;
  Vec last_f = hi.array() + pad_voxels * spacing;
  if (tree.border_cut) {
    const Vec nf = dt * tree.border_normal;
    int axis = -1;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(nf[a]) - 1.0) < 1e-9) axis = a;
    if (axis < 0) throw InvalidInput("phantom_geometry: the border cut plane is not perpendicular to a grid axis");
    const double c = (dt * tree.border_point)[axis];
    if (nf[axis] > 0) last_f[axis] = c - 0.5 * spacing;
    else origin_f[axis] = c + 0.5 * spacing;
  }
  double total = 1;
  for (int a = 0; a < 3; ++a) {
    g.size[a] = std::max<int64_t>(1, static_cast<int64_t>(std::floor((last_f[a] - origin_f[a]) / spacing + 1e-9)) + 1);
    total *= static_cast<double>(g.size[a]);
  }
  if (tree.border_cut) {
    // Keep the border side exact: move the origin so the last (or first) centre sits on it.
    const Vec nf = dt * tree.border_normal;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(nf[a]) - 1.0) < 1e-9 && nf[a] > 0) origin_f[a] = last_f[a] - (g.size[a] - 1) * spacing;
  }
  if (total > 2147483647.0)
    throw InvalidInput("phantom_geometry: spacing " + num(spacing) + " gives " + num(total) + " voxels (more than 2^31)");
  g.origin = direction * origin_f;
  return g;
}

MaskImage rasterize_mask(const PhantomTree& tree, const ImageGeometry& g) {
  check_geometry(g, "rasterize_mask");
  const std::vector<Piece> pieces = tree_pieces(tree);
  const PieceGrid grid = build_grid(pieces, std::max(tree.blend_radius, 1e-9));
  MaskImage m;
  m.geometry = g;
  m.voxels.assign(static_cast<size_t>(g.num_voxels()), 0);
  for_each_voxel(g, [&](int64_t idx, const Vec& p) {
    m.voxels[static_cast<size_t>(idx)] = grid_distance(grid, pieces, tree.blend_radius, p) < 0.0 ? 1 : 0;
  });
  return m;
}

GrayImage signed_distance_field(const PhantomTree& tree, const ImageGeometry& g) {
  check_geometry(g, "signed_distance_field");
  const std::vector<Piece> pieces = tree_pieces(tree);
  const double band = 4.0 * g.spacing.maxCoeff() + tree.blend_radius;
  const PieceGrid grid = build_grid(pieces, band);
  GrayImage out;
  out.geometry = g;
  out.voxels.assign(static_cast<size_t>(g.num_voxels()), static_cast<float>(band));
  for_each_voxel(g, [&](int64_t idx, const Vec& p) {
    out.voxels[static_cast<size_t>(idx)] = static_cast<float>(grid_distance(grid, pieces, tree.blend_radius, p));
  });
  return out;
}

namespace {

// Separable Gaussian blur along one axis, in place, replicate at the borders. Along y and
// z whole rows of x are combined at once (a plane is copied first), so memory is read in
// contiguous rows.
void blur_axis(GrayImage& img, int axis, double sigma_vox) {
  if (sigma_vox < 0.05) return;
  const int R = static_cast<int>(std::ceil(3.0 * sigma_vox));
  std::vector<float> w(2 * R + 1);
  double sum = 0;
  for (int i = -R; i <= R; ++i) sum += std::exp(-0.5 * i * i / (sigma_vox * sigma_vox));
  for (int i = -R; i <= R; ++i) w[i + R] = static_cast<float>(std::exp(-0.5 * i * i / (sigma_vox * sigma_vox)) / sum);
  const int64_t nx = img.geometry.size[0], ny = img.geometry.size[1], nz = img.geometry.size[2];
  float* v = img.voxels.data();
  if (axis == 0) {
#pragma omp parallel
    {
      std::vector<float> line(static_cast<size_t>(nx));
#pragma omp for schedule(static)
      for (int64_t l = 0; l < ny * nz; ++l) {
        float* row = v + l * nx;
        std::copy(row, row + nx, line.begin());
        for (int64_t i = 0; i < nx; ++i) {
          float acc = 0;
          for (int o = -R; o <= R; ++o) acc += w[o + R] * line[std::clamp<int64_t>(i + o, 0, nx - 1)];
          row[i] = acc;
        }
      }
    }
    return;
  }
  // Rows (length nx) indexed by m along `axis`, for each index of the remaining axis.
  const int64_t n = axis == 1 ? ny : nz;
  const int64_t outer = axis == 1 ? nz : ny;
  const int64_t row_stride = axis == 1 ? nx : nx * ny;
  const int64_t outer_stride = axis == 1 ? nx * ny : nx;
#pragma omp parallel
  {
    std::vector<float> plane(static_cast<size_t>(n * nx));
#pragma omp for schedule(static)
    for (int64_t q = 0; q < outer; ++q) {
      float* base = v + q * outer_stride;
      for (int64_t m = 0; m < n; ++m) std::copy(base + m * row_stride, base + m * row_stride + nx, plane.begin() + m * nx);
      for (int64_t m = 0; m < n; ++m) {
        float* out = base + m * row_stride;
        std::fill(out, out + nx, 0.0f);
        for (int o = -R; o <= R; ++o) {
          const float* src = plane.data() + std::clamp<int64_t>(m + o, 0, n - 1) * nx;
          const float wo = w[o + R];
          for (int64_t i = 0; i < nx; ++i) out[i] += wo * src[i];
        }
      }
    }
  }
}

}  // namespace

GrayImage rasterize_gray(const PhantomTree& tree, const ImageGeometry& g, const PhantomParams& p) {
  check_geometry(g, "rasterize_gray");
  if (!(p.noise_sigma >= 0) || !(p.blur_sigma_mm >= 0))
    throw InvalidInput("rasterize_gray: noise_sigma and blur_sigma_mm must be ≥ 0");
  const std::vector<Piece> pieces = tree_pieces(tree);
  const double h = std::cbrt(g.spacing.prod());
  const PieceGrid grid = build_grid(pieces, std::max(h, tree.blend_radius) + tree.blend_radius);
  GrayImage img;
  img.geometry = g;
  img.voxels.assign(static_cast<size_t>(g.num_voxels()), static_cast<float>(p.background));
  const double fg = p.foreground, bg = p.background;
  for_each_voxel(g, [&](int64_t idx, const Vec& x) {
    const double d = grid_distance(grid, pieces, tree.blend_radius, x);
    const double cover = std::clamp(0.5 - d / h, 0.0, 1.0);
    img.voxels[static_cast<size_t>(idx)] = static_cast<float>(bg + (fg - bg) * cover);
  });
  if (p.blur_sigma_mm > 0)
    for (int a = 0; a < 3; ++a) blur_axis(img, a, p.blur_sigma_mm / g.spacing[a]);
  if (p.noise_sigma > 0) {
    const uint64_t key = mix64(static_cast<uint64_t>(p.seed) * 0xD1B54A32D192ED03ULL + 0x8CB92BA72F3D8DD7ULL);
    const int64_t n = g.num_voxels();
    const int64_t pairs = (n + 1) / 2;
#pragma omp parallel for schedule(static)
    for (int64_t m = 0; m < pairs; ++m) {
      // Counter-based: the noise of voxels 2m and 2m+1 depends only on (seed, m); one
      // Box-Muller draw gives both.
      const uint64_t h1 = mix64(key ^ (2 * static_cast<uint64_t>(m) + 1) * 0x9E3779B97F4A7C15ULL);
      const uint64_t h2 = mix64(h1 + 0x632BE59BD9B4E019ULL);
      const double u1 = (static_cast<double>(h1 >> 11) + 0.5) * 0x1.0p-53;
      const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
      const double rad = p.noise_sigma * std::sqrt(-2.0 * std::log(u1));
      const double ang = 2.0 * kPi * u2;
      img.voxels[static_cast<size_t>(2 * m)] += static_cast<float>(rad * std::cos(ang));
      if (2 * m + 1 < n) img.voxels[static_cast<size_t>(2 * m + 1)] += static_cast<float>(rad * std::sin(ang));
    }
  }
  return img;
}

double phantom_volume(const PhantomTree& tree, double spacing) {
  if (!(spacing > 0) || !std::isfinite(spacing)) throw InvalidInput("phantom_volume: spacing " + num(spacing) + " must be positive");
  const std::vector<Piece> pieces = tree_pieces(tree);
  if (pieces.empty()) return 0.0;
  Vec lo = Vec::Constant(kInf), hi = Vec::Constant(-kInf);
  for (const Piece& c : pieces) {
    Vec a, b;
    piece_box(c, a, b);
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(b);
  }
  ImageGeometry g;
  g.spacing = Vec::Constant(spacing);
  g.origin = lo.array() - 2.0 * spacing;
  double total = 1;
  for (int a = 0; a < 3; ++a) {
    g.size[a] = static_cast<int64_t>(std::ceil((hi[a] - lo[a]) / spacing)) + 5;
    total *= static_cast<double>(g.size[a]);
  }
  if (total > 2147483647.0)
    throw InvalidInput("phantom_volume: spacing " + num(spacing) + " needs " + num(total) + " samples (more than 2^31)");
  const PieceGrid grid = build_grid(pieces, spacing + tree.blend_radius);
  std::vector<double> slice(static_cast<size_t>(g.size[2]), 0.0);
  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t k = 0; k < nz; ++k) {
    double acc = 0;
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i) {
        const Vec x = g.origin + spacing * Vec(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
        const double d = grid_distance(grid, pieces, tree.blend_radius, x);
        acc += std::clamp(0.5 - d / spacing, 0.0, 1.0);
      }
    slice[static_cast<size_t>(k)] = acc;
  }
  double sum = 0;
  for (double v : slice) sum += v;  // fixed order: deterministic for any thread count
  return sum * spacing * spacing * spacing;
}

nlohmann::json phantom_truth_json(const PhantomTree& tree) {
  double rmin = kInf;
  for (const auto& s : tree.segments) rmin = std::min({rmin, s.radius_start, s.radius_end});
  double h = rmin / 8.0;
  if (!tree.segments.empty()) {
    BoundingBox b;
    for (const Piece& c : tree_pieces(tree)) {
      Vec lo, hi;
      piece_box(c, lo, hi);
      b.extend(lo), b.extend(hi);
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
                    {"role", t.is_root ? "root" : "leaf"}});
  return {{"format", "arbormesh.phantom/1"},
          {"tips", tips},
          {"volume_mm3", tree.segments.empty() ? 0.0 : phantom_volume(tree, h)},
          {"volume_spacing_mm", h},
          {"segments", tree.segments.size()},
          {"blend_radius_mm", tree.blend_radius}};
}

}  // namespace arbor
