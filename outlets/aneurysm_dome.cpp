#include "outlets/aneurysm_dome.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace arbor {

namespace {
constexpr double kFacing = 0.9;  // cos 25.8°: a shell vertex's normal and its direction from C
constexpr double kSphereTolerance = 0.12;   // of the widest section's radius, of R for the cap
constexpr double kMinEdgesPerRadius = 4.0;  // median edges in a dome's radius
constexpr double kMinBent = 0.4;            // −κ2 R of a dome's cap (a sphere: 1)
constexpr double kCreaseCos = 0.766;        // cos 40°: neighbouring facets turning more, a crease
}  // namespace

bool on_aneurysm_dome(const TipContext& ctx, Workspace& ws, const PlaneCut& cut, const Vec3& normal,
                      double neck_ratio, double neck_length, std::vector<int32_t>* dome) {
  const TriMesh& m = *ctx.mesh;
  const std::vector<int32_t>& beyond = cut.beyond_vertices;
  if (!(cut.radius > 0) || beyond.size() < 8 || !(neck_ratio > 0)) return false;
  // The apex: the vertex highest above the cut (the lowest index on a tie). The sections
  // taken below are searched from it.
  int32_t apex = beyond.front();
  double top = -std::numeric_limits<double>::infinity();
  for (int32_t v : beyond) {
    const double h = (m.points[v] - cut.rim.centroid).dot(normal);
    if (h > top || (h == top && v < apex)) top = h, apex = v;
  }
  // A dome has no crease (a bulb cut flat, as an aortic root, has one around its face).
  for (int32_t t : cut.region)
    for (int k = 0; k < 3; ++k) {
      const int32_t o = ctx.topo->opposite[3 * t + k];
      if (o >= 0 && facet_normal(ctx, t).dot(facet_normal(ctx, he_face(o))) < kCreaseCos)
        return false;
    }
  // The sphere fitted to the part beyond the cut (least squares of |p|² = 2 p·C + k): its
  // centre C and radius R; a dome's cap gives the dome, a vessel's end about its tube.
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  const Vec3 o = cut.rim.centroid;  // coordinates about the cut, for conditioning
  for (int32_t v : beyond) {
    const Vec3 p = m.points[v] - o;
    const Eigen::Vector4d row(2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0);
    A += row * row.transpose();
    b += row * p.squaredNorm();
  }
  const Eigen::Vector4d x = A.ldlt().solve(b);
  const Vec3 c = o + Vec3(x(0), x(1), x(2));
  const double R2 = x(3) + Vec3(x(0), x(1), x(2)).squaredNorm();
  if (!std::isfinite(R2) || !(R2 > 0)) return false;
  const double R = std::sqrt(R2);
  // A dome is told from a blob of label voxels with a few edges per quarter radius, and its
  // cap is a sphere (a flat face, a tube's cap and wall, are not).
  if (R < kMinEdgesPerRadius * ctx.edge) return false;
  double residual = 0;
  for (int32_t v : beyond) {
    const double e = (m.points[v] - c).norm() - R;
    residual += e * e;
  }
  if (std::sqrt(residual / static_cast<double>(beyond.size())) > kSphereTolerance * R) return false;
  // ... curved both ways all over as that sphere is (a bulb cut flat, as an aortic root, is
  // not): at most a fifth of the cap's vertices have −κ2 R under kMinBent.
  std::vector<double> bent(beyond.size());
  for (size_t i = 0; i < beyond.size(); ++i) bent[i] = -ctx.curv.k2[beyond[i]] * R;
  const size_t fifth = bent.size() / 5;
  std::nth_element(bent.begin(), bent.begin() + fifth, bent.end());
  if (bent[fifth] < kMinBent) return false;
  // The opening's direction: against the mean direction from C of the shell around it.
  const double inner2 = 0.5625 * R * R, outer2 = 1.21 * R * R;
  const uint32_t s = ws.next();
  std::vector<int32_t> shell{apex};
  ws.vmark[apex] = s;
  Vec3 mean = Vec3::Zero();
  for (size_t i = 0; i < shell.size(); ++i) {
    const Vec3 d = m.points[shell[i]] - c;
    if (d.squaredNorm() > 0) mean += d.normalized();
    for_each_outgoing(m, *ctx.topo, shell[i], [&](int32_t h) {
      const int32_t w = he_target(m, h);
      if (ws.vmark[w] == s) return;
      const Vec3 d = m.points[w] - c;
      const double d2 = d.squaredNorm();
      // On the sphere of the dome the wall faces away from C (not so on the vessel next to it).
      if (d2 >= inner2 && d2 <= outer2 && ctx.curv.normals[w].dot(d) >= kFacing * std::sqrt(d2))
        ws.vmark[w] = s, shell.push_back(w);
    });
  }
  if (!(mean.squaredNorm() > 0)) return false;
  const Vec3 up = mean.normalized();  // from the opening towards the apex
  const double step = 0.25 * R;
  // The profile from C towards the opening, until the dome stands on its vessel: the
  // widest section (index w) and the narrowest after it.
  std::vector<double> radii;  // at depths 0, step, 2 step, ...
  size_t w = 0;
  double narrowest = std::numeric_limits<double>::infinity();
  PlaneCut section;
  for (double depth = 0;; depth += step) {
    if (depth > 8 * R) return false;
    const bool clean =
        cut_with_plane(ctx, ws, apex, c - depth * up, up, c, 3 * R + depth, section) &&
        section.clean;
    if (!clean ||
        (!radii.empty() && section.radius > neck_ratio * std::min(narrowest, radii.back())))
      break;  // the vessel it stands on
    radii.push_back(section.radius);
    if (section.radius > radii[w]) {
      w = radii.size() - 1;
      narrowest = std::numeric_limits<double>::infinity();
    } else if (radii.size() > 1) {
      narrowest = std::min(narrowest, section.radius);
    }
    if ((radii.size() - 1 - w) * step > neck_length * radii[w]) return false;  // a vessel
  }
  if (radii.empty()) return false;
  const double widest = radii[w];
  if (!(widest >= neck_ratio * narrowest) || radii.size() < w + 3) return false;
  // Below its widest section a dome closes as a sphere does (the first two sections within
  // kSphereTolerance of √(W² − Δ²)); a vessel's end narrows at once to the tube it ends.
  for (size_t k = w + 1; k <= w + 2; ++k) {
    const double delta = (k - w) * step;
    const double sphere = std::sqrt(std::max(0.0, widest * widest - delta * delta));
    if (std::abs(radii[k] - sphere) > kSphereTolerance * widest) return false;
  }
  if (dome) *dome = std::move(shell);
  return true;
}

}  // namespace arbor
