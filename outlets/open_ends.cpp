#include "outlets/open_ends.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/boundary_loops.h"
#include "core/errors.h"
#include "core/geometry.h"

namespace arbor {
namespace {

std::string fmt_point(const Vec3& p) {
  std::ostringstream os;
  auto tidy = [](double v) { return std::abs(v) < 1e-12 ? 0.0 : v; };  // no "-4.5e-17"
  os << "(" << tidy(p.x()) << ", " << tidy(p.y()) << ", " << tidy(p.z()) << ")";
  return os.str();
}

// The fit of one hole: its border's plane, radius and the wall along it.
struct HoleFit {
  Vec3 center = Vec3::Zero(), normal = Vec3::Zero();
  double radius = 0.0, deviation = 0.0, lowest = 0.0, mean_edge = 0.0, median_wall_angle = 0.0;
};

// `loop_he[i]`: the border half-edge loop[i] → loop[i + 1].
HoleFit fit_hole(const TriMesh& mesh, const std::vector<int32_t>& loop,
                 const std::vector<int32_t>& loop_he) {
  HoleFit e;
  const size_t n = loop.size();
  double len = 0.0;
  Vec3 c = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Vec3 &a = mesh.points[loop[i]], &b = mesh.points[loop[(i + 1) % n]];
    const double l = (b - a).norm();
    len += l;
    c += 0.5 * l * (a + b);
  }
  c /= len;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Vec3 &a = mesh.points[loop[i]], &b = mesh.points[loop[(i + 1) % n]];
    const Vec3 d = b - a, m = 0.5 * (a + b) - c;
    C += d.norm() * (m * m.transpose() + d * d.transpose() / 12.0);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Vec3 nrm = es.eigenvectors().col(0);
  // Out of the surface: the wall along the border lies behind the plane.
  Vec3 wall = Vec3::Zero();
  double radius = 0.0;
  std::vector<double> angles;
  for (size_t i = 0; i < n; ++i) {
    const int32_t h = loop_he[i];
    const Tri& f = mesh.triangles[he_face(h)];
    const Vec3 tc = (mesh.points[f[0]] + mesh.points[f[1]] + mesh.points[f[2]]) / 3.0;
    wall += tc - c;
    radius += ((mesh.points[loop[i]] - c) - nrm * nrm.dot(mesh.points[loop[i]] - c)).norm();
    const Vec3 tn = triangle_normal2(mesh, he_face(h));
    const double tl = tn.norm();
    const double cosang = tl > 0 ? std::abs(tn.dot(nrm)) / tl : 1.0;
    angles.push_back(std::acos(std::min(1.0, cosang)) * 180.0 / M_PI);
  }
  if (nrm.dot(wall) > 0) nrm = -nrm;
  radius /= static_cast<double>(n);
  for (int32_t v : loop) {
    const double d = nrm.dot(mesh.points[v] - c);
    e.deviation = std::max(e.deviation, std::abs(d));
    e.lowest = std::min(e.lowest, d);
  }
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
  e.median_wall_angle = angles[angles.size() / 2];
  e.center = c;
  e.normal = nrm;
  e.radius = radius;
  e.mean_edge = len / static_cast<double>(n);
  return e;
}

// Why the hole cannot be an outlet ("" when it can).
std::string hole_problem(const HoleFit& e, const OpenEndParams& p) {
  std::ostringstream os;
  if (e.median_wall_angle < p.min_wall_angle_deg)
    os << "the wall along it lies in its plane (median angle " << e.median_wall_angle << " deg < "
       << p.min_wall_angle_deg << "): a hole in the side of a wall, not a clipped vessel end";
  else if (e.deviation > p.max_deviation * e.radius)
    os << "its border is " << e.deviation << " off its plane (more than " << p.max_deviation
       << " radii): not a clipped vessel end";
  return os.str();
}

void check_open_end_params(const OpenEndParams& p, const std::string& what) {
  if (!(p.min_wall_angle_deg >= 0 && p.min_wall_angle_deg < 90) || !(p.max_deviation > 0))
    throw InvalidInput(what +
                       ": open-end parameters out of range (min_wall_angle_deg in [0, 90), "
                       "max_deviation > 0)");
}

}  // namespace

std::string open_end_problem(const TriMesh& mesh, const Topology& topo,
                             const std::vector<int32_t>& loop, const OpenEndParams& p) {
  check_open_end_params(p, "open end");
  if (loop.size() < 3) return "its border has fewer than 3 edges";
  std::vector<int32_t> loop_he(loop.size(), -1);
  for (size_t i = 0; i < loop.size(); ++i) {
    const int32_t next = loop[(i + 1) % loop.size()];
    for_each_outgoing(mesh, topo, loop[i], [&](int32_t h) {
      if (topo.opposite[h] < 0 && he_target(mesh, h) == next) loop_he[i] = h;
    });
    if (loop_he[i] < 0) return "it is not a border loop of the surface";
  }
  return hole_problem(fit_hole(mesh, loop, loop_he), p);
}

ClosedSurface close_open_ends(const TriMesh& mesh, const Topology& topo, const std::string& what,
                              const OpenEndParams& p) {
  check_open_end_params(p, what);
  ClosedSurface out;
  out.mesh = mesh;
  if (out.mesh.face_labels.empty()) out.mesh.face_labels.assign(out.mesh.triangles.size(), 1);
  for (int32_t l : out.mesh.face_labels)
    if (l == kHoleFanLabel)
      throw InvalidInput(what + ": a triangle has label " + std::to_string(kHoleFanLabel) +
                         " (wall is 1, caps 2 and up)");
  // The border half-edge a → b of each loop edge: its triangle, for the wall next to it.
  std::vector<int32_t> border_he(mesh.points.size(), -1);
  for (size_t h = 0; h < topo.opposite.size(); ++h)
    if (topo.opposite[h] < 0)
      border_he[he_origin(mesh, static_cast<int32_t>(h))] = static_cast<int32_t>(h);
  std::vector<std::string> bad;
  std::vector<int32_t> loop_he;
  for (std::vector<int32_t>& loop : boundary_loops(mesh, topo)) {
    loop_he.resize(loop.size());
    for (size_t i = 0; i < loop.size(); ++i) loop_he[i] = border_he[loop[i]];
    const HoleFit f = fit_hole(mesh, loop, loop_he);
    const size_t n = loop.size();
    const std::string why = hole_problem(f, p);
    if (!why.empty()) {
      std::ostringstream os;
      os << what << ": hole at " << fmt_point(f.center) << " (radius " << f.radius << ", " << n
         << " border edges): " << why;
      bad.push_back(os.str());
      continue;
    }
    OpenEnd e;
    e.center = f.center;
    e.normal = f.normal;
    e.radius = f.radius;
    e.deviation = f.deviation;
    const double depth = -f.lowest + std::max(0.5 * f.mean_edge, 0.05 * f.radius);
    e.cut.point = f.center - depth * f.normal;
    e.cut.normal = f.normal;
    e.cut.radius = f.radius;
    e.cut.may_move_out = false;
    // The fan: (b, a, apex) for each border half-edge a → b, so it shares b → a.
    const int32_t apex = out.mesh.num_vertices();
    out.mesh.points.push_back(f.center);
    for (size_t i = 0; i < n; ++i) {
      out.mesh.triangles.push_back({loop[(i + 1) % n], loop[i], apex});
      out.mesh.face_labels.push_back(kHoleFanLabel);
    }
    e.loop = std::move(loop);
    out.ends.push_back(std::move(e));
  }
  if (!bad.empty()) {
    std::string msg;
    for (size_t i = 0; i < bad.size(); ++i) msg += (i ? "; " : "") + bad[i];
    throw InvalidInput(msg);
  }
  return out;
}

}  // namespace arbor
