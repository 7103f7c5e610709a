// Shared fixture of the truncation and capping tests: a capsule r = kR from z = 0 to kL
// (hemispherical ends beyond) and cut planes through its axis.
#pragma once

#include <cmath>

#include "core/shapes.h"
#include "outlets/truncate.h"

namespace arbor::test {

constexpr double kR = 1.0, kL = 10.0;

/// Plane through (0, 0, z) tilted by tilt_deg about y; normal towards +z when `up`.
inline CutPlane plane_at(double z, double tilt_deg, bool up) {
  const double a = tilt_deg * M_PI / 180.0;
  Vec3 n(std::sin(a), 0.0, std::cos(a));
  if (!up) n = -n;
  return CutPlane{Vec3(0, 0, z), n, kR};
}

/// The z of the capsule's vertex ring nearest `target` (a plane exactly on vertices).
inline double ring_z(double target) {
  const TriMesh caps = make_capsule(kR, kL, 64);
  double best = 1e300;
  for (const Vec3& p : caps.points)
    if (std::abs(p.z() - target) < std::abs(best - target)) best = p.z();
  return best;
}

/// One parameterised cut: planes at z_low (down) and z_high (up, tilted).
struct Case {
  const char* name;
  double z_low, z_high, tilt;
};

}  // namespace arbor::test
