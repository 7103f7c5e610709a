// Aneurysm domes: a saccular bulge on a vessel's side is wall, not an outlet.
#pragma once

#include <vector>

#include "outlets/cut_plane.h"

namespace arbor {

/// Whether a tip's cut (`cut`, plane normal `normal` towards the tip end) lies on an
/// aneurysm's dome rather than on a vessel's end. The growing sphere meets a dome in a
/// planar circle orthogonal to it, as it meets a tube; what tells them apart is the cap and
/// what lies below the cut. It is a dome when all of these hold:
/// - the part beyond the cut has no crease (neighbouring facets turn less than 40°: a bulb
///   cut flat, as an aortic root, has one), and the sphere fitted to it (centre C, radius R;
///   least squares) is at least 4 median edges in radius (a blob of label voxels at the end
///   of a thin vessel is not told from a sphere), fits it within 0.12 R (RMS) and is curved
///   both ways as it is (at most a fifth of its vertices with −κ2 R under 0.4);
/// - the wall within 0.75–1.1 R of C that faces away from C (normal within 26° of its
///   direction from C), reached from the apex, is the dome all round but for its neck; its
///   directions seen from C point away from that opening;
/// - sections orthogonal to that direction, from C towards the opening every quarter of R
///   (each clean in the ball of 3 R + depth around C), close as the sphere does below the
///   widest one (the next two within 0.12 of its radius of √(W² − Δ²)) to `neck_ratio`
///   times narrower, and then the dome stands on its vessel: a section is not clean, or is
///   `neck_ratio` times as wide as the one before it or the narrowest, within `neck_length`
///   of the widest one's radii from it. A vessel's end goes on as a tube below its cap (a
///   taper widens), and a bulb at the end of a vessel that goes on for 1.5 of its radii is
///   no dome either.
/// `dome` (if given) receives the vertices of that wall when it is a dome: they hold no
/// other tip. O(sections · region size).
bool on_aneurysm_dome(const TipContext& ctx, Workspace& ws, const PlaneCut& cut, const Vec3& normal,
                      double neck_ratio, double neck_length, std::vector<int32_t>* dome = nullptr);

}  // namespace arbor
