#include "outlets/flat_end.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/geometry.h"
#include "core/log.h"

namespace arbor {

std::vector<FlatEnd> find_flat_ends(const TipContext& ctx, Workspace& ws,
                                    const OutletParams& params) {
  const TriMesh& m = *ctx.mesh;
  const Topology& topo = *ctx.topo;
  const int32_t nt = m.num_triangles();
  const double h = ctx.edge;
  const double cos_face = std::cos(params.flat_face_angle_deg * M_PI / 180.0);
  const double cos_rim = std::cos(params.flat_rim_angle_deg * M_PI / 180.0);
  std::vector<FlatEnd> out;
  auto flat_vertex = [&](int32_t v) {
    return std::max(std::abs(ctx.curv.k1[v]), std::abs(ctx.curv.k2[v])) * h <= 0.01;
  };
  std::vector<char> flat_tri(nt, 0), used(nt, 0);
  for (int32_t t = 0; t < nt; ++t) {
    const Tri& f = m.triangles[t];
    flat_tri[t] = flat_vertex(f[0]) && flat_vertex(f[1]) && flat_vertex(f[2]);
  }
  std::vector<int32_t> core, face;
  auto why = [&](const char* what, const Vec3& at) {
    if (verbosity() < Verbosity::verbose) return;
    std::ostringstream os;
    os << "  flat face near (" << at.x() << ", " << at.y() << ", " << at.z()
       << ") rejected: " << what;
    log_detail(os.str());
  };
  for (int32_t t0 = 0; t0 < nt; ++t0) {
    if (!flat_tri[t0] || used[t0]) continue;
    // Core: flat triangles joined through smooth edges.
    core.assign(1, t0);
    used[t0] = 1;
    for (size_t q = 0; q < core.size(); ++q) {
      const int32_t t = core[q];
      for (int k = 0; k < 3; ++k) {
        const int32_t n = he_face(topo.opposite[3 * t + k]);
        if (used[n] || !flat_tri[n]) continue;
        if (facet_normal(ctx, t).dot(facet_normal(ctx, n)) < cos_face) continue;
        used[n] = 1;
        core.push_back(n);
      }
    }
    double core_area = 0;
    Vec3 N = Vec3::Zero(), centroid = Vec3::Zero();
    for (int32_t t : core) {
      const double a = triangle_area(m, t);
      core_area += a;
      N += a * facet_normal(ctx, t);
      const Tri& f = m.triangles[t];
      centroid += a * (m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0;
    }
    if (!(core_area >= M_PI * 4 * h * h) || N.norm() < 0.9 * core_area) continue;  // small: silent
    N.normalize();
    centroid /= core_area;
    // The whole face: coplanar triangles reached from the core.
    const uint32_t s = ws.next();
    face.clear();
    for (int32_t t : core) ws.tmark[t] = s, face.push_back(t);
    auto coplanar = [&](int32_t t) {
      if (facet_normal(ctx, t).dot(N) < cos_face) return false;
      for (int32_t v : m.triangles[t])
        if (std::abs((m.points[v] - centroid).dot(N)) > 0.5 * h) return false;
      return true;
    };
    for (size_t q = 0; q < face.size(); ++q) {
      const int32_t t = face[q];
      for (int k = 0; k < 3; ++k) {
        const int32_t n = he_face(topo.opposite[3 * t + k]);
        if (ws.tmark[n] == s || !coplanar(n)) continue;
        ws.tmark[n] = s;
        face.push_back(n);
      }
    }
    for (int32_t t : face) used[t] = 1;
    // Rim: sharp and convex along (nearly) all its length.
    double rim_len = 0, sharp_len = 0, area = 0;
    for (int32_t t : face) {
      area += triangle_area(m, t);
      for (int k = 0; k < 3; ++k) {
        const int32_t o = topo.opposite[3 * t + k];
        const int32_t n = he_face(o);
        if (ws.tmark[n] == s) continue;
        const Tri& f = m.triangles[t];
        const double l = (m.points[f[k]] - m.points[f[(k + 1) % 3]]).norm();
        rim_len += l;
        const int32_t far = m.triangles[n][(o % 3 + 2) % 3];
        const bool convex = (m.points[far] - centroid).dot(N) < 0;
        if (convex && std::abs(facet_normal(ctx, n).dot(N)) <= cos_rim) sharp_len += l;
      }
    }
    if (!(rim_len > 0) || sharp_len < 0.9 * rim_len) {
      why("rim not sharp", centroid);
      continue;
    }
    if (patch_euler(m, topo, ws, face) != 1) {
      why("not a disc", centroid);
      continue;
    }
    const double r_eq = std::sqrt(area / M_PI);
    if (r_eq < 3 * h) {
      why("too small", centroid);
      continue;
    }
    // In-plane shape and the centre of the face (area-weighted over its triangles).
    Vec3 fc = Vec3::Zero();
    for (int32_t t : face) {
      const Tri& f = m.triangles[t];
      fc += triangle_area(m, t) * (m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0;
    }
    fc /= area;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    int32_t seed = -1;
    double best = 1e300;
    for (int32_t t : face)
      for (int32_t v : m.triangles[t]) {
        const Vec3 d = m.points[v] - fc;
        C += d * d.transpose();
        if (d.squaredNorm() < best || (d.squaredNorm() == best && v < seed))
          best = d.squaredNorm(), seed = v;
      }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    if (!(es.eigenvalues()(1) >= es.eigenvalues()(2) / 9.0)) {
      why("elongated", fc);
      continue;
    }
    // The wall behind the rim must be a tube: a clean, tube-like, orthogonal cut deeper in.
    const double d_chk = std::max(3 * h, 0.5 * r_eq);
    const Vec3 limit_c = fc;
    const double limit_r = 2 * r_eq + 2 * d_chk;
    PlaneCut check;
    if (!cut_with_plane(ctx, ws, seed, fc - d_chk * N, N, limit_c, limit_r, check) ||
        !check.clean) {
      why("no clean tube behind", fc);
      continue;
    }
    double rho = 1;
    const Vec3 axis = cut_normal(ctx, check.rim, N, &rho);
    if (!(rho <= params.rho_max) || axis.dot(N) < std::cos(M_PI / 6)) {
      why("wall behind not tube-like", fc);
      continue;
    }
    if (min_plane_surface_angle_deg(ctx, check.rim, N) < params.orthogonality_deg) {
      why("wall behind not orthogonal", fc);
      continue;
    }
    if (check.radius < 0.5 * r_eq || check.radius > 2 * r_eq) {
      why("radius behind differs", fc);
      continue;
    }
    // The plane: orthogonal to the tube axis, just below the lowest face vertex.
    double min_sd = 1e300;
    for (int32_t t : face)
      for (int32_t v : m.triangles[t]) min_sd = std::min(min_sd, (m.points[v] - fc).dot(axis));
    const double margin = std::max(1.5 * h, 0.1 * r_eq);
    const Vec3 x = fc + (min_sd - margin) * axis;
    FlatEnd fe;
    fe.seed = seed;
    if (!cut_with_plane(ctx, ws, seed, x, axis, limit_c, limit_r, fe.plane.cut) ||
        !fe.plane.cut.clean)
      continue;
    fe.plane.normal = axis;
    fe.plane.point = fe.plane.cut.rim.centroid;
    fe.plane.radius = fe.plane.cut.radius;
    fe.plane.rho = rho;
    fe.plane.min_angle_deg = min_plane_surface_angle_deg(ctx, fe.plane.cut.rim, axis);
    if (fe.plane.min_angle_deg < params.orthogonality_deg) continue;
    fe.plane.ok = true;
    for (int32_t t : check.region)
      for (int32_t v : m.triangles[t]) fe.covered_vertices.push_back(v);
    out.push_back(std::move(fe));
  }
  return out;
}

}  // namespace arbor
