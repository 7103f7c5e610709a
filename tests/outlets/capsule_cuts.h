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

/// The capsule with a small sphere (radius 0.3) floating on its axis at z = 8: two
/// disjoint closed surfaces, the sphere inside the tube where a cut at z = 8 lies.
inline TriMesh capsule_with_inner_ball(int segments) {
  TriMesh m = make_capsule(kR, kL, segments);
  const TriMesh ball = make_icosphere(0.3, 2, Vec3(0, 0, 8.0));
  const int32_t off = m.num_vertices();
  for (const Vec3& p : ball.points) m.points.push_back(p);
  for (const Tri& f : ball.triangles) m.triangles.push_back({f[0] + off, f[1] + off, f[2] + off});
  return m;
}

/// One parameterised cut: planes at z_low (down) and z_high (up, tilted).
struct Case {
  const char* name;
  double z_low, z_high, tilt;
};

}  // namespace arbor::test
