// Shaping the ends of a generated tree: short (tapered) stubs, flat / flared / bulbous cut
// ends, the root end (make_phantom_tree's doc comment says what each is).
#include <algorithm>
#include <cmath>

#include "phantoms/phantom_detail.h"

namespace arbor {
namespace phantom_detail {
namespace {

// Counter slots of the end draws (one stream per leaf, whatever the shares).
enum Slot { kind_slot = 0, radii_slot = 1, taper_slot = 2, taper_share_slot = 3, shape_slot = 4 };

std::vector<double> arc_lengths(const std::vector<Vec>& pts) {
  std::vector<double> arc(pts.size(), 0.0);
  for (size_t i = 1; i < pts.size(); ++i) arc[i] = arc[i - 1] + (pts[i] - pts[i - 1]).norm();
  return arc;
}

// Point and unit tangent at arc length s of a polyline (the tangent of the piece holding s;
// at a vertex, of the piece after it).
void point_at(const std::vector<Vec>& pts, const std::vector<double>& arc, double s, Vec& p, Vec& t,
              size_t& piece) {
  piece = 0;
  while (piece + 2 < pts.size() && arc[piece + 1] <= s) ++piece;
  const double len = arc[piece + 1] - arc[piece];
  const double f = len > 0 ? std::clamp((s - arc[piece]) / len, 0.0, 1.0) : 0.0;
  p = pts[piece] + (pts[piece + 1] - pts[piece]) * f;
  t = (pts[piece + 1] - pts[piece]).normalized();
}

// The first `s` of the polyline. Pieces shorter than 1e-7·scale at the cut are merged.
std::vector<Vec> truncated(const std::vector<Vec>& pts, const std::vector<double>& arc, double s,
                           double scale) {
  std::vector<Vec> out{pts[0]};
  for (size_t j = 1; j < pts.size(); ++j) {
    if (arc[j] < s - 1e-7 * scale) {
      out.push_back(pts[j]);
      continue;
    }
    const double len = arc[j] - arc[j - 1];
    const double f = len > 0 ? std::clamp((s - arc[j - 1]) / len, 0.0, 1.0) : 1.0;
    const Vec q = pts[j - 1] + (pts[j] - pts[j - 1]) * f;
    if ((q - out.back()).norm() > 1e-7 * scale || out.size() == 1) out.push_back(q);
    break;
  }
  return out;
}

// Leaf i made a stub: cut at arc length s_e, radius r0 → f·r0 along it, so that the apex
// lies k end radii from the base (within 5 % and inside [kmin, kmax]). Returns false
// (segment unchanged) when the leaf is too short or the bisection cannot meet k.
bool stub_ratio_ok(double got, double k, double kmin, double kmax) {
  return std::abs(got - k) <= 0.05 * k && got >= kmin && got <= kmax;
}

bool make_stub(PhantomTree& t, int32_t i, double k, double f, double kmin, double kmax) {
  const PhantomSegment orig = t.segments[i];
  const std::vector<double> r = point_radii(orig);
  const double r0 = r.front(), re = f * r0;
  const std::vector<double> arc = arc_lengths(orig.axis);
  const double L = arc.back();
  const std::vector<int32_t> others = junction_others(t, i);
  auto build = [&](double se) {
    PhantomSegment s = orig;
    s.axis = truncated(orig.axis, arc, se, r0);
    s.radii.clear();
    s.radius_start = r0, s.radius_end = re;
    s.flat_start = s.flat_end = false;
    return s;
  };
  auto ratio = [&](double se) {
    t.segments[i] = build(se);
    const PhantomSegment& s = t.segments[i];
    const Vec base = clear_base(t, i, others, t.blend_radius);
    const Vec apex = s.axis.back() + end_direction(s) * re;
    return (apex - base).norm() / re;
  };
  double lo = std::min(0.02 * r0, 0.5 * L), hi = L;
  if (ratio(hi) < k || ratio(lo) > k) {
    t.segments[i] = orig;
    return false;
  }
  for (int it = 0; it < 48 && hi - lo > 1e-12 * L; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ratio(mid) < k ? lo : hi) = mid;
  }
  // clear_base walks in steps of 0.02 r along each piece, so the ratio jumps a little with
  // the cut; accept the bisection's end when it is near k and inside [min, max].
  const double got = ratio(hi);
  if (!stub_ratio_ok(got, k, kmin, kmax)) {
    t.segments[i] = orig;
    return false;
  }
  return true;
}

enum class Shape { plain, flared, bulbous };

// Length of the straight stretch at a flat end, in radii.
double stretch_radii(Shape sh) {
  return sh == Shape::plain ? 1.0 : sh == Shape::flared ? 2.0 : 2.5;
}

// Sphere radius along the stretch, u ∈ [0, 1] from its start to the face, for tube radius r.
double profile(Shape sh, double u, double r, const PhantomParams& p) {
  if (sh == Shape::plain) return r;
  if (sh == Shape::flared) return r * (1.0 + (p.flare_ratio - 1.0) * u);
  // Bulbous: a raised cosine up to bulb_ratio·r at the middle, down to 1.25 r at the face,
  // with zero slope at both ends and at the top.
  const double top = p.bulb_ratio, tail = 1.25;
  if (u <= 0.5) {
    const double w = std::sin(kPi * u);
    return r * (1.0 + (top - 1.0) * w * w);
  }
  const double w = std::cos(kPi * (u - 0.5));
  return r * (tail + (top - tail) * w * w);
}

// The outer end of segment s (axis.back()) made a flat end of shape `sh`: the last
// stretch_radii·r of the axis replaced by a straight stretch along the tangent with the
// shape's radius profile, cut at its end. `s_base` is the arc length of the tip's base
// from axis.front(). `clear` tells whether a sphere (centre, radius) keeps its margin from
// every other tube. Returns false (s unchanged) when the stretch would begin less than
// 0.5 r beyond the base or is not clear.
template <class Clear>
bool make_flat_end(PhantomSegment& s, Shape sh, double s_base, const PhantomParams& p,
                   Clear&& clear) {
  const std::vector<double> r = point_radii(s);
  const std::vector<double> arc = arc_lengths(s.axis);
  const double L = arc.back(), rr = r.back();
  const double Lf = stretch_radii(sh) * rr;
  const double s0 = L - Lf;
  if (s0 < s_base + 0.5 * rr) return false;
  Vec P0, T0;
  size_t piece = 0;
  point_at(s.axis, arc, s0, P0, T0, piece);
  PhantomSegment out = s;
  out.axis = truncated(s.axis, arc, s0, rr);
  out.radii.clear();
  for (size_t j = 0; j + 1 < out.axis.size(); ++j) out.radii.push_back(r[j]);
  // The cut point: radius interpolated on its piece (all radii of a generated leaf agree).
  {
    const double len = arc[piece + 1] - arc[piece];
    const double f = len > 0 ? std::clamp((s0 - arc[piece]) / len, 0.0, 1.0) : 0.0;
    out.radii.push_back(r[piece] + (r[piece + 1] - r[piece]) * f);
  }
  out.axis.back() = P0;
  const int pieces = sh == Shape::bulbous ? 12 : 1;
  for (int j = 1; j <= pieces; ++j) {
    const double u = static_cast<double>(j) / pieces;
    out.axis.push_back(P0 + T0 * (Lf * u));
    out.radii.push_back(profile(sh, u, rr, p));
  }
  // The stretch must keep its margin to every other tube (sampled every 0.1 r).
  const int samples = static_cast<int>(std::ceil(Lf / (0.1 * rr)));
  for (int j = 0; j <= samples; ++j) {
    const double u = static_cast<double>(j) / samples;
    if (!clear(Vec(P0 + T0 * (Lf * u)), profile(sh, u, rr, p) * (sh == Shape::bulbous ? 1.1 : 1.0)))
      return false;
  }
  out.flat_end = true;
  out.radius_start = out.radii.front();
  out.radius_end = out.radii.back();
  s = out;
  return true;
}

PhantomSegment reversed(const PhantomSegment& s) {
  PhantomSegment r = s;
  std::reverse(r.axis.begin(), r.axis.end());
  r.radii = point_radii(s);
  std::reverse(r.radii.begin(), r.radii.end());
  std::swap(r.radius_start, r.radius_end);
  std::swap(r.flat_start, r.flat_end);
  return r;
}

const char* shape_kind(Shape sh) {
  return sh == Shape::plain ? "flat" : sh == Shape::flared ? "flared" : "bulbous";
}

}  // namespace

bool shapes_ends(const PhantomParams& p) {
  return p.stub_share > 0 || p.flat_end_share > 0 || p.root_end != PhantomEnd::round;
}

void shape_ends(PhantomTree& t, const PhantomParams& p) {
  if (!shapes_ends(p)) return;
  const int32_t n = static_cast<int32_t>(t.segments.size());
  std::vector<int32_t> child_count(n, 0);
  for (const auto& s : t.segments)
    if (s.parent >= 0) ++child_count[s.parent];
  std::vector<std::string> kinds(static_cast<size_t>(std::max(n, 2)));
  // Sphere (c, R) clear of every segment but `self` by 0.25·(R + r_other).
  auto clear_of_others = [&](int32_t self) {
    return [&t, self](const Vec& c, double R) {
      for (size_t o = 0; o < t.segments.size(); ++o) {
        if (static_cast<int32_t>(o) == self) continue;
        const PhantomSegment& os = t.segments[o];
        if (segment_distance(os, c) < R + 0.25 * (R + max_radius(os))) return false;
      }
      return true;
    };
  };
  // Flat end of shape sh (falling back to plain) at the outer end of segment i.
  auto flat_end = [&](int32_t i, Shape sh, double s_base) -> std::string {
    for (Shape s : {sh, Shape::plain}) {
      if (make_flat_end(t.segments[i], s, s_base, p, clear_of_others(i))) return shape_kind(s);
      if (s == Shape::plain) break;
    }
    return "";
  };
  auto pick_shape = [&](int64_t index) {
    const double u = counter_uniform(p.seed, index, shape_slot);
    return u < 1.0 / 3.0 ? Shape::plain : u < 2.0 / 3.0 ? Shape::flared : Shape::bulbous;
  };

  // Leaves, in segment order (a lone tube's far end is index 0's end).
  struct Stub {
    int32_t seg;
    double k, f;
    PhantomSegment full;  // the leaf before it was cut
  };
  std::vector<Stub> stubs;
  double far_stretch = 0.0;  // a lone tube: length of its far end's stretch
  for (int32_t i = (n == 1 ? 0 : 1); i < n; ++i) {
    if (child_count[i] != 0) continue;
    const double u = counter_uniform(p.seed, i, kind_slot);
    if (u < p.stub_share && n > 1) {
      const double k = p.stub_min_radii + (p.stub_max_radii - p.stub_min_radii) *
                                              counter_uniform(p.seed, i, radii_slot);
      const bool taper = counter_uniform(p.seed, i, taper_share_slot) < p.stub_taper_share;
      const double f =
          taper ? p.stub_taper + (1.0 - p.stub_taper) * counter_uniform(p.seed, i, taper_slot)
                : 1.0;
      const PhantomSegment full = t.segments[i];
      if (make_stub(t, i, k, f, p.stub_min_radii, p.stub_max_radii)) {
        stubs.push_back({i, k, f, full});
        kinds[i] = f < 1.0 ? "tapered_stub" : "stub";
      }
    } else if (u < p.stub_share + p.flat_end_share) {
      double s_base = 0.0;
      if (n > 1) clear_base(t, i, junction_others(t, i), t.blend_radius, &s_base);
      const Shape sh = pick_shape(i);
      const std::string kind = flat_end(i, sh, s_base);
      if (!kind.empty()) kinds[n == 1 ? 1 : i] = kind;
      if (!kind.empty() && n == 1)
        far_stretch =
            stretch_radii(kind == "flat" ? Shape::plain : sh) * t.segments[i].radii.front();
    }
  }
  // A sibling that became a stub changes what a stub's base is clear of: solve again from
  // the full leaf until every stub meets its k on the final tree (a stub that no longer
  // can is given back its full leaf and stays round).
  for (int round = 0; round < 4; ++round) {
    bool changed = false;
    for (const Stub& st : stubs) {
      if (kinds[st.seg].empty()) continue;
      const PhantomSegment& s = t.segments[st.seg];
      const Vec base = clear_base(t, st.seg, junction_others(t, st.seg), t.blend_radius);
      const double re = s.radius_end;
      const double got = (s.axis.back() + end_direction(s) * re - base).norm() / re;
      if (stub_ratio_ok(got, st.k, p.stub_min_radii, p.stub_max_radii)) continue;
      changed = true;
      t.segments[st.seg] = st.full;
      if (!make_stub(t, st.seg, st.k, st.f, p.stub_min_radii, p.stub_max_radii))
        kinds[st.seg].clear();
    }
    if (!changed) break;
  }
  // The root end.
  if (p.root_end != PhantomEnd::round) {
    const Shape sh = p.root_end == PhantomEnd::flat     ? Shape::plain
                     : p.root_end == PhantomEnd::flared ? Shape::flared
                                                        : Shape::bulbous;
    // Work on the root reversed (its start becomes the outer end); the base is measured
    // from the junction, which is then the reversed axis' front.
    std::vector<int32_t> children;
    for (int32_t i = 1; i < n; ++i)
      if (t.segments[i].parent == 0) children.push_back(i);
    double s_base = far_stretch;  // a lone tube: keep clear of its far end's stretch
    if (!children.empty()) clear_base(t, 0, children, t.blend_radius, &s_base);
    const PhantomSegment keep = t.segments[0];
    t.segments[0] = reversed(keep);
    std::string kind;
    for (Shape s : {sh, Shape::plain}) {
      if (make_flat_end(t.segments[0], s, s_base, p, clear_of_others(0))) {
        kind = shape_kind(s);
        break;
      }
      if (s == Shape::plain) break;
    }
    t.segments[0] = reversed(t.segments[0]);
    if (kind.empty()) t.segments[0] = keep;
    kinds[0] = kind;
  }
  make_tips(t, kinds);
}

}  // namespace phantom_detail
}  // namespace arbor
