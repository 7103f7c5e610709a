// Small helpers for triangles and planes: smallest angles, a basis of a plane, and
// segment intersection in a plane.
#pragma once

#include <Eigen/Core>

#include "core/tri_mesh.h"

namespace arbor {

/// Smallest interior angle (degrees) of triangle a b c, each angle by atan2; 0 when an
/// edge has zero length.
double min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c);

/// Smallest interior angle (degrees) of triangle a b c by the law of cosines at the
/// vertex opposite the shortest edge (one acos: for loops over many candidates); 0 when
/// the shortest edge has zero length. Agrees with min_angle_deg to rounding.
double fast_min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c);

/// An orthonormal basis e1, e2 of the plane with unit normal n, with e1 × e2 = n.
void plane_basis(const Vec3& n, Vec3& e1, Vec3& e2);

/// Whether the 2D segments a–b and c–d meet (properly or touching, collinear overlaps
/// included).
bool segments_meet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d);

}  // namespace arbor
