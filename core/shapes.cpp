#include "core/shapes.h"

#include <cmath>
#include <map>
#include <utility>

namespace arbor {
namespace {

// Surface of revolution about z: a south pole, rings (rho > 0, z) and a north pole.
// Ring triangles (i,j),(i,j+1),(i+1,j) face outward for a profile running upwards.
TriMesh revolve(double z_south, const std::vector<std::pair<double, double>>& rings, double z_north,
                int n) {
  TriMesh m;
  m.points.push_back(Vec3(0, 0, z_south));
  for (const auto& [rho, z] : rings)
    for (int j = 0; j < n; ++j) {
      const double phi = 2.0 * M_PI * j / n;
      m.points.push_back(Vec3(rho * std::cos(phi), rho * std::sin(phi), z));
    }
  const int32_t north = static_cast<int32_t>(m.points.size());
  m.points.push_back(Vec3(0, 0, z_north));
  auto id = [n](int i, int j) { return 1 + i * n + (j % n); };
  for (int j = 0; j < n; ++j) m.triangles.push_back({0, id(0, j + 1), id(0, j)});
  for (int i = 0; i + 1 < static_cast<int>(rings.size()); ++i)
    for (int j = 0; j < n; ++j) {
      m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      m.triangles.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
    }
  const int last = static_cast<int>(rings.size()) - 1;
  for (int j = 0; j < n; ++j) m.triangles.push_back({id(last, j), id(last, j + 1), north});
  return m;
}

// Rings of a hemisphere of radius r centred at height zc, from the pole (excluded) to
// the equator (included when `with_equator`), `k` rings; sign −1 = lower, +1 = upper.
void hemisphere_rings(double r, double zc, int k, int sign, bool lower_first,
                      std::vector<std::pair<double, double>>& out) {
  for (int s = 1; s <= k; ++s) {
    const int idx = lower_first ? s : k + 1 - s;  // angle from the pole
    const double th = 0.5 * M_PI * idx / k;
    out.push_back({r * std::sin(th), zc + sign * r * std::cos(th)});
  }
}

}  // namespace

TriMesh make_tetrahedron() {
  TriMesh m;
  const double s = 1.0 / std::sqrt(3.0);
  m.points = {Vec3(s, s, s), Vec3(s, -s, -s), Vec3(-s, s, -s), Vec3(-s, -s, s)};
  m.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return m;
}

TriMesh make_icosphere(double radius, int level, const Vec3& center) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriMesh m;
  m.points = {Vec3(-1, t, 0), Vec3(1, t, 0), Vec3(-1, -t, 0), Vec3(1, -t, 0),
              Vec3(0, -1, t), Vec3(0, 1, t), Vec3(0, -1, -t), Vec3(0, 1, -t),
              Vec3(t, 0, -1), Vec3(t, 0, 1), Vec3(-t, 0, -1), Vec3(-t, 0, 1)};
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : m.points) p.normalize();
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int32_t, int32_t>, int32_t> mid;
    auto midpoint = [&](int32_t a, int32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const int32_t id = static_cast<int32_t>(m.points.size());
      m.points.push_back((m.points[a] + m.points[b]).normalized());
      mid.emplace(key, id);
      return id;
    };
    std::vector<Tri> next;
    next.reserve(4 * m.triangles.size());
    for (const Tri& f : m.triangles) {
      const int32_t a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    m.triangles = std::move(next);
  }
  for (auto& p : m.points) p = center + radius * p;
  return m;
}

TriMesh make_open_cylinder(double radius, double length, int n_around, int n_along) {
  TriMesh m;
  for (int i = 0; i <= n_along; ++i)
    for (int j = 0; j < n_around; ++j) {
      const double phi = 2.0 * M_PI * j / n_around;
      m.points.push_back(
          Vec3(radius * std::cos(phi), radius * std::sin(phi), length * i / n_along));
    }
  auto id = [n_around](int i, int j) { return i * n_around + (j % n_around); };
  for (int i = 0; i < n_along; ++i)
    for (int j = 0; j < n_around; ++j) {
      m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      m.triangles.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
    }
  return m;
}

TriMesh make_capsule(double radius, double length, int n_around) {
  const double h = 2.0 * M_PI * radius / n_around;  // target spacing along the profile
  const int k = std::max(2, static_cast<int>(std::lround(0.5 * M_PI * radius / h)));
  const int n_cyl = std::max(1, static_cast<int>(std::lround(length / h)));
  std::vector<std::pair<double, double>> rings;
  hemisphere_rings(radius, 0.0, k, -1, true, rings);  // ends on the equator z = 0
  for (int i = 1; i < n_cyl; ++i) rings.push_back({radius, length * i / n_cyl});
  hemisphere_rings(radius, length, k, +1, false, rings);  // starts on the equator z = L
  return revolve(-radius, rings, length + radius, n_around);
}

TriMesh make_capsule_flat_end(double radius, double length, int n_around) {
  const double h = 2.0 * M_PI * radius / n_around;
  const int k = std::max(2, static_cast<int>(std::lround(0.5 * M_PI * radius / h)));
  const int n_disc = std::max(2, static_cast<int>(std::lround(radius / h)));
  const int n_cyl = std::max(1, static_cast<int>(std::lround(length / h)));
  std::vector<std::pair<double, double>> rings;
  for (int i = 1; i <= n_disc; ++i) rings.push_back({radius * i / n_disc, 0.0});
  for (int i = 1; i < n_cyl; ++i) rings.push_back({radius, length * i / n_cyl});
  hemisphere_rings(radius, length, k, +1, false, rings);
  return revolve(0.0, rings, length + radius, n_around);
}

TriMesh make_torus(double major_radius, double minor_radius, int n_major, int n_minor) {
  TriMesh m;
  for (int i = 0; i < n_major; ++i) {
    const double u = 2.0 * M_PI * i / n_major;
    for (int j = 0; j < n_minor; ++j) {
      const double v = 2.0 * M_PI * j / n_minor;
      const double rho = major_radius + minor_radius * std::cos(v);
      m.points.push_back(Vec3(rho * std::cos(u), rho * std::sin(u), minor_radius * std::sin(v)));
    }
  }
  auto id = [&](int i, int j) { return (i % n_major) * n_minor + (j % n_minor); };
  // d/du × d/dv points outward for this parametrisation.
  for (int i = 0; i < n_major; ++i)
    for (int j = 0; j < n_minor; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      m.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

TriMesh make_saddle(double half_width, int n, double curvature) {
  TriMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -half_width + 2.0 * half_width * i / n;
      const double y = -half_width + 2.0 * half_width * j / n;
      m.points.push_back(Vec3(x, y, 0.5 * curvature * (x * x - y * y)));
    }
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

}  // namespace arbor
