// Scoring outlets found on a phantom against its truth: sensitivity and precision.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "phantoms/phantom.h"

namespace arbor {

/// A found outlet, as a cut plane (the point on the axis and the outward normal).
struct FoundPlane {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
};

struct PhantomScore {
  int32_t truth = 0, found = 0, matched = 0;
  int32_t matched_on_opening = 0;  ///< of `matched`, the planes in a border end's face only
  std::vector<int32_t> truth_of_found;  ///< per found plane: the truth tip it matched, or −1
  std::vector<int32_t> found_of_truth;  ///< per truth tip: the found plane that matched it, or −1
  std::vector<char> truth_on_opening;   ///< per truth tip: 1 when matched in its face only
  double sensitivity() const { return truth > 0 ? static_cast<double>(matched) / truth : 1.0; }
  double precision() const { return found > 0 ? static_cast<double>(matched) / found : 1.0; }
};

/// Where a point lies along a tip's terminal tube: the arc-length parameter u (0 at the
/// base, 1 at the end), its distance from the axis, and the local axis direction there;
/// along the polyline `path` (junction → end) when the tip has one, else the straight
/// base → end with the end axis. `scale` multiplies the truth's lengths. O(path).
struct AxisPlace {
  double u = 0, off = 0;
  Vec3 dir = Vec3::UnitZ();
};
AxisPlace place_on_tip(const PhantomTip& tip, const Vec3& x, double scale = 1.0);

/// Matches found planes to true tips one to one. A plane matches a tip when its point lies
/// on the tip's terminal tube, between `base` (where it leaves its junction) and `end`
/// (arc-length parameter along the tube's axis `path`, base → end, in [−0.1, 1.05]), within
/// the tip's radius × radius_factor of that axis (`scale` multiplies every truth length,
/// for surfaces in other units), and its normal is within max_angle_deg of the axis
/// direction there (a curved vessel turns between its cut and its end); a tip without a
/// path uses the straight base → end and its end axis. Pairs are taken in order of increasing
/// distance from the end, so each tip takes the nearest plane. An end on an image border
/// (opening_radius > 0) also takes a plane in its face, the opening the vessel leaves the
/// image through: within max(radius, opening_radius) × radius_factor of the opening's
/// centroid, its normal within opening_angle_deg of the border's (as an open end's outlet is
/// scored). O(found · truth).
PhantomScore score_against_truth(const std::vector<PhantomTip>& truth,
                                 const std::vector<FoundPlane>& found, double scale = 1.0,
                                 double radius_factor = 1.0, double max_angle_deg = 30.0,
                                 double opening_angle_deg = 10.0);

}  // namespace arbor
