#include "core/plane_geometry.h"

#include <algorithm>
#include <cmath>

namespace arbor {

double min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e[3] = {b - a, c - b, a - c};
  double best = 180.0;
  for (int i = 0; i < 3; ++i) {
    const Vec3 u = -e[(i + 2) % 3], w = e[i];  // at vertex i: towards prev and next
    const double nu = u.norm(), nw = w.norm();
    if (nu == 0.0 || nw == 0.0) return 0.0;
    const double ang = std::atan2(u.cross(w).norm(), u.dot(w)) * 180.0 / M_PI;
    best = std::min(best, ang);
  }
  return best;
}

double fast_min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double l0 = (b - c).squaredNorm(), l1 = (c - a).squaredNorm(), l2 = (a - b).squaredNorm();
  double s = l0, p = l1, q = l2;
  if (l1 < s) s = l1, p = l0, q = l2;
  if (l2 < s) s = l2, p = l0, q = l1;
  if (!(s > 0.0)) return 0.0;
  const double cs = std::min(1.0, std::max(-1.0, (p + q - s) / (2.0 * std::sqrt(p * q))));
  return std::acos(cs) * (180.0 / M_PI);
}

void plane_basis(const Vec3& n, Vec3& e1, Vec3& e2) {
  const Vec3 a = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY();
  e1 = n.cross(a).normalized();
  e2 = n.cross(e1);
}

bool segments_meet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  auto orient = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    const double v = (q - p).x() * (r - p).y() - (q - p).y() * (r - p).x();
    return (v > 0) - (v < 0);
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  auto on_seg = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  if (o1 == 0 && on_seg(a, b, c)) return true;
  if (o2 == 0 && on_seg(a, b, d)) return true;
  if (o3 == 0 && on_seg(c, d, a)) return true;
  if (o4 == 0 && on_seg(c, d, b)) return true;
  return false;
}

}  // namespace arbor
