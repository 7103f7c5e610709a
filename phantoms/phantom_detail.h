// Internals of the phantom generator shared by its source files (phantom_pieces.cpp: the
// solid pieces and their distances; phantom.cpp: tree construction; phantom_raster.cpp:
// image geometry and rasterisers; phantom_ends.cpp: shaping the ends). Not a public API.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "phantoms/phantom.h"

namespace arbor {
namespace phantom_detail {

using Vec = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// "%.6g" of v.
std::string num(double v);

/// SplitMix64's finaliser.
uint64_t mix64(uint64_t z);

/// A uniform number in [0, 1) that depends only on (seed, index, slot): the end shapes'
/// own random stream, independent of the tree's sequential generator.
double counter_uniform(uint32_t seed, int64_t index, int slot);

/// Round cone: the convex hull of the sphere (a, ra) and the sphere (b, rb), clipped by up
/// to two half-spaces {x : (x − clip_q)·clip_n ≤ 0} (the flat ends of its segment).
struct Piece {
  Vec a, b, u;  // u = unit axis a→b
  double len = 0, ra = 0, rb = 0;
  double ny = 0, nx = 1;    // outward normal of the cone side in (axial, radial) coordinates
  bool degenerate = false;  // one sphere contains the other
  int32_t seg = 0;
  int nclip = 0;
  Vec clip_q[2], clip_n[2];
};

Piece make_piece(const Vec& a, const Vec& b, double ra, double rb, int32_t seg);

/// Signed distance to the round cone, then max with each clip plane's signed distance.
double piece_distance(const Piece& c, const Vec& p);

/// Signed distance to the round cone, ignoring the clip planes.
double cone_distance(const Piece& c, const Vec& p);

/// Sphere radius at every axis point: s.radii, or linear in arc length. Throws
/// InvalidInput when s.radii does not have one value per axis point.
std::vector<double> point_radii(const PhantomSegment& s);

/// The pieces of segment s (index seg), with its flat-end planes.
void append_pieces(const PhantomSegment& s, int32_t seg, std::vector<Piece>& out);

/// Every segment's pieces, in segment order.
std::vector<Piece> tree_pieces(const PhantomTree& t);

/// Box of the piece clipped by its planes: exact for unclipped pieces and for pieces that
/// run along the normal of the plane they cross; the unclipped box otherwise. `rot`
/// rotates the piece first (the grid frame of phantom_geometry). Empty (lo > hi) when the
/// clips remove the whole piece.
void clipped_piece_box(const Piece& c, const Eigen::Matrix3d& rot, Vec& lo, Vec& hi);

/// Box of the two spheres of the piece (its clips ignored).
void piece_box(const Piece& c, Vec& lo, Vec& hi);

/// Box of the piece as it is after its clips (piece_box when unclipped).
void solid_box(const Piece& c, Vec& lo, Vec& hi);

// Polynomial smooth minimum of width k (Quílez): equal to min when |a − b| ≥ k.
inline double smooth_min(double a, double b, double k) {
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
    if (cur < d1)
      d2 = d1, d1 = cur;
    else if (cur < d2)
      d2 = cur;
    cur = kInf;
  }
  double value(double k) {
    flush();
    return smooth_min(d1, d2, k);
  }
};

/// Distance to the union of the (clipped) pieces of one segment.
double segment_distance(const PhantomSegment& s, const Vec& p);

/// Largest sphere radius of the segment.
double max_radius(const PhantomSegment& s);

/// Unit direction of the last piece.
Vec end_direction(const PhantomSegment& s);

/// A unit vector perpendicular to v.
Vec any_perpendicular(const Vec& v);

/// Walks from the junction end of segment `s` (its start, or its end for the root) until a
/// sphere of the tube's radius around the axis point is clear (by `margin`) of the other
/// tubes meeting at that junction. Returns that axis point; `arc` (if given) receives its
/// arc length from the junction end.
Vec clear_base(const PhantomTree& t, int32_t s, const std::vector<int32_t>& others, double margin,
               double* arc = nullptr);

/// The segments meeting segment i (≥ 1) at its junction: its parent and its siblings.
std::vector<int32_t> junction_others(const PhantomTree& t, int32_t i);

/// Radius of the flat face at the end (or start) of s: the distance from the axis end point
/// to the unclipped surface of the segment in the face plane (bisection to round-off).
double face_radius(const PhantomSegment& s, bool at_end);

/// blend_radius = 0.2 × the smallest radius.
void set_blend_radius(PhantomTree& t);

/// Fills t.tips from the segments (root first, then each leaf in segment order). `kinds`
/// (one per segment: the kind of its outer end; for the root, of its start) may be empty:
/// then ends are "round", or "flat" where the segment is cut.
void make_tips(PhantomTree& t, const std::vector<std::string>& kinds = {});

/// Shapes the ends of a freshly built tree (stubs, flat ends, the root end) and remakes
/// its tips (phantom_ends.cpp). Does nothing when p asks for none of them.
void shape_ends(PhantomTree& t, const PhantomParams& p);

/// True when p asks for any end shaping.
bool shapes_ends(const PhantomParams& p);

}  // namespace phantom_detail
}  // namespace arbor
