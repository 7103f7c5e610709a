// The phantom tree's solid pieces (round cones clipped at junctions) and their signed
// distances, boxes and random numbers (phantoms/phantom_detail.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/errors.h"
#include "phantoms/phantom_detail.h"

namespace arbor {
namespace phantom_detail {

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

double counter_uniform(uint32_t seed, int64_t index, int slot) {
  const uint64_t key =
      mix64(static_cast<uint64_t>(seed) * 0xA24BAED4963EE407ULL + 0x9FB21C651E98DF25ULL);
  const uint64_t h = mix64(key ^ mix64(static_cast<uint64_t>(index) * 0x9E3779B97F4A7C15ULL +
                                       static_cast<uint64_t>(slot) + 1));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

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
double cone_distance(const Piece& c, const Vec& p) {
  if (c.degenerate) return std::min((p - c.a).norm() - c.ra, (p - c.b).norm() - c.rb);
  const Vec q = p - c.a;
  const double y = q.dot(c.u);
  const double x = std::sqrt(std::max(0.0, q.squaredNorm() - y * y));
  const double s = c.nx * y - c.ny * x;
  if (s < 0.0) return std::sqrt(y * y + x * x) - c.ra;
  if (s > c.len * c.nx) return std::sqrt((y - c.len) * (y - c.len) + x * x) - c.rb;
  return c.ny * y + c.nx * x - c.ra;
}

// Intersection with the kept half-spaces: max of the signed distances (exact inside and
// on the faces, a lower bound outside near a rim; the sign is exact everywhere).
double piece_distance(const Piece& c, const Vec& p) {
  double d = cone_distance(c, p);
  for (int k = 0; k < c.nclip; ++k) d = std::max(d, (p - c.clip_q[k]).dot(c.clip_n[k]));
  return d;
}

// Radius at the start of every polyline point, linear in arc length.
std::vector<double> point_radii(const PhantomSegment& s) {
  if (!s.radii.empty()) {
    if (s.radii.size() != s.axis.size())
      throw InvalidInput("phantom: a segment has " + std::to_string(s.radii.size()) +
                         " radii for " + std::to_string(s.axis.size()) + " axis points");
    return s.radii;
  }
  std::vector<double> arc(s.axis.size(), 0.0);
  for (size_t i = 1; i < s.axis.size(); ++i)
    arc[i] = arc[i - 1] + (s.axis[i] - s.axis[i - 1]).norm();
  const double total = arc.back();
  std::vector<double> r(s.axis.size());
  for (size_t i = 0; i < r.size(); ++i) {
    const double t = total > 0 ? arc[i] / total : 0.0;
    r[i] = s.radius_start + (s.radius_end - s.radius_start) * t;
  }
  return r;
}

Vec end_direction(const PhantomSegment& s) {
  return (s.axis[s.axis.size() - 1] - s.axis[s.axis.size() - 2]).normalized();
}

void append_pieces(const PhantomSegment& s, int32_t seg, std::vector<Piece>& out) {
  const std::vector<double> r = point_radii(s);
  const size_t first = out.size();
  for (size_t i = 0; i + 1 < s.axis.size(); ++i)
    out.push_back(make_piece(s.axis[i], s.axis[i + 1], r[i], r[i + 1], seg));
  if (!s.flat_start && !s.flat_end) return;
  for (size_t i = first; i < out.size(); ++i) {
    Piece& c = out[i];
    if (s.flat_start)
      c.clip_q[c.nclip] = s.axis.front(),
      c.clip_n[c.nclip++] = (s.axis[0] - s.axis[1]).normalized();
    if (s.flat_end) c.clip_q[c.nclip] = s.axis.back(), c.clip_n[c.nclip++] = end_direction(s);
  }
}

std::vector<Piece> tree_pieces(const PhantomTree& t) {
  std::vector<Piece> pieces;
  for (size_t s = 0; s < t.segments.size(); ++s)
    append_pieces(t.segments[s], static_cast<int32_t>(s), pieces);
  return pieces;
}

double segment_distance(const PhantomSegment& s, const Vec& p) {
  std::vector<Piece> pieces;
  append_pieces(s, 0, pieces);
  double d = kInf;
  for (const Piece& c : pieces) d = std::min(d, piece_distance(c, p));
  return d;
}

namespace {

// Radius of the cross-section of an unclipped round cone at axial coordinate y (from a,
// along u): the upper envelope of its two circles and its side line; −1 when the plane
// misses it.
double cone_section_radius(const Piece& c, double y) {
  double x = -1.0;
  if (std::abs(y) <= c.ra) x = std::max(x, std::sqrt(c.ra * c.ra - y * y));
  const double yb = c.degenerate ? y : y - c.len;
  if (std::abs(yb) <= c.rb) x = std::max(x, std::sqrt(c.rb * c.rb - yb * yb));
  if (!c.degenerate && y >= c.ra * c.ny && y <= c.len + c.rb * c.ny)
    x = std::max(x, (c.ra - c.ny * y) / c.nx);
  return x;
}

// Box of the ball (m, R) ∩ {(x − q)·n ≤ 0}, extended into lo/hi.
void extend_clipped_ball(const Vec& m, double R, const Vec& q, const Vec& n, Vec& lo, Vec& hi) {
  const double delta = (m - q).dot(n);
  if (delta >= R) return;  // wholly beyond the plane
  const Vec centre = m - delta * n;
  const double rho = std::sqrt(std::max(0.0, R * R - delta * delta));
  for (int k = 0; k < 3; ++k) {
    const double side = rho * std::sqrt(std::max(0.0, 1.0 - n[k] * n[k]));
    // The pole m ± R e_k is kept when ±R n_k + delta ≤ 0, else the extreme lies on the disc.
    hi[k] = std::max(hi[k], R * n[k] + delta <= 0.0 ? m[k] + R : centre[k] + side);
    lo[k] = std::min(lo[k], -R * n[k] + delta <= 0.0 ? m[k] - R : centre[k] - side);
  }
}

}  // namespace

void clipped_piece_box(const Piece& c0, const Eigen::Matrix3d& rot, Vec& lo, Vec& hi) {
  const Vec a = rot * c0.a, b = rot * c0.b;
  lo = (a.array() - c0.ra).min(b.array() - c0.rb).matrix();
  hi = (a.array() + c0.ra).max(b.array() + c0.rb).matrix();
  for (int k = 0; k < c0.nclip; ++k) {
    const Vec q = rot * c0.clip_q[k], n = rot * c0.clip_n[k];
    const double da = (a - q).dot(n), db = (b - q).dot(n);
    if (da <= -c0.ra && db <= -c0.rb) continue;  // wholly kept by this plane
    // Box of (cone ∩ half-space) ⊂ box of (kept parts of the two balls ∪ the section in
    // the plane); the section is a disc when the cone runs along n.
    Vec l = Vec::Constant(kInf), h = Vec::Constant(-kInf);
    extend_clipped_ball(a, c0.ra, q, n, l, h);
    extend_clipped_ball(b, c0.rb, q, n, l, h);
    const Vec u = rot * c0.u;
    if (!c0.degenerate && std::abs(std::abs(u.dot(n)) - 1.0) < 1e-9) {
      const double y = (q - a).dot(u);
      const double rho = cone_section_radius(c0, y);
      if (rho >= 0) {
        const Vec centre = a + u * y;
        const double pad = 1e-9 * (c0.ra + c0.rb);
        for (int i = 0; i < 3; ++i) {
          const double side = (rho + pad) * std::sqrt(std::max(0.0, 1.0 - n[i] * n[i]));
          l[i] = std::min(l[i], centre[i] - side), h[i] = std::max(h[i], centre[i] + side);
        }
      }
    } else {
      // Not along the normal: keep the unclipped box (it contains the solid).
      continue;
    }
    lo = lo.cwiseMax(l), hi = hi.cwiseMin(h);
  }
}

double max_radius(const PhantomSegment& s) {
  if (s.radii.empty()) return std::max(s.radius_start, s.radius_end);
  return *std::max_element(s.radii.begin(), s.radii.end());
}

// A unit vector perpendicular to v.
Vec any_perpendicular(const Vec& v) {
  const Vec t = std::abs(v.x()) < 0.9 ? Vec::UnitX() : Vec::UnitY();
  return (t - v * v.dot(t)).normalized();
}

void piece_box(const Piece& c, Vec& lo, Vec& hi) {
  lo = (c.a.array() - c.ra).min(c.b.array() - c.rb).matrix();
  hi = (c.a.array() + c.ra).max(c.b.array() + c.rb).matrix();
}

void solid_box(const Piece& c, Vec& lo, Vec& hi) {
  if (c.nclip == 0) return piece_box(c, lo, hi);
  clipped_piece_box(c, Eigen::Matrix3d::Identity(), lo, hi);
}

}  // namespace phantom_detail

}  // namespace arbor
