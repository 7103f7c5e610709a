#include "outlets/flat_end.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/geometry.h"
#include "core/log.h"
#include "outlets/oblique_flat_end.h"

namespace arbor {

namespace {

// What a face must be to count as a flat end: the large faces of a finely meshed cut end, or
// the small ones of a decimated vessel (a few triangles, under 3 median edges in radius).
struct FaceRules {
  bool small = false;
  double cos_face = 1;  ///< neighbouring normals inside the face (and to its mean normal)
  double cos_rim = 0;   ///< the wall next to the rim turns at least this much from the face
};

// The flat end grown from triangle t0, when there is one (see find_flat_ends); its core
// joins only `flat_tri` triangles (any when null). Marks the triangles it examined in `used`.
bool examine_face(const TipContext& ctx, Workspace& ws, const OutletParams& params,
                  const FaceRules& rules, const std::vector<char>* flat_tri, int32_t t0,
                  std::vector<char>& used, std::vector<int32_t>& core, std::vector<int32_t>& face,
                  FlatEnd& fe) {
  const TriMesh& m = *ctx.mesh;
  const Topology& topo = *ctx.topo;
  const double h = ctx.edge;
  auto why = [&](const char* what, const Vec3& at) {
    if (verbosity() < Verbosity::verbose) return;
    std::ostringstream os;
    os << "  " << (rules.small ? "small " : "") << "flat face near (" << at.x() << ", " << at.y()
       << ", " << at.z() << ") rejected: " << what;
    log_detail(os.str());
  };
  // Core: flat triangles joined through smooth edges; a small face's core stops (and is no
  // small face) once it outgrows 3 edges in radius.
  const double small_area = M_PI * 9 * h * h;
  double core_area = 0;
  core.assign(1, t0);
  used[t0] = 1;
  for (size_t q = 0; q < core.size(); ++q) {
    const int32_t t = core[q];
    core_area += triangle_area(m, t);
    if (rules.small && core_area > small_area) return false;
    for (int k = 0; k < 3; ++k) {
      const int32_t n = he_face(topo.opposite[3 * t + k]);
      if (used[n] || (flat_tri && !(*flat_tri)[n])) continue;
      if (facet_normal(ctx, t).dot(facet_normal(ctx, n)) < rules.cos_face) continue;
      used[n] = 1;
      core.push_back(n);
    }
  }
  Vec3 N = Vec3::Zero(), centroid = Vec3::Zero();
  for (int32_t t : core) {
    const double a = triangle_area(m, t);
    N += a * facet_normal(ctx, t);
    const Tri& f = m.triangles[t];
    centroid += a * (m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0;
  }
  if (!(rules.small || core_area >= M_PI * 4 * h * h) || N.norm() < 0.9 * core_area)
    return false;  // small or curved: silent
  N.normalize();
  centroid /= core_area;
  // The whole face: coplanar triangles reached from the core.
  const uint32_t s = ws.next();
  face.clear();
  for (int32_t t : core) ws.tmark[t] = s, face.push_back(t);
  auto coplanar = [&](int32_t t) {
    if (facet_normal(ctx, t).dot(N) < rules.cos_face) return false;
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
  // Rim: sharp and convex along (nearly) all its length. W (small faces): the normal
  // covariance of the wall across it (weighted by the rim's length).
  double rim_len = 0, sharp_len = 0, area = 0;
  Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
  for (int32_t t : face) area += triangle_area(m, t);
  for_each_patch_border_edge(m, topo, ws, face, s, [&](int32_t, int, int32_t o, double l) {
    const int32_t n = he_face(o);
    rim_len += l;
    const Vec3 wn = facet_normal(ctx, n);
    if (rules.small) W += l * (wn * wn.transpose());
    const int32_t far = m.triangles[n][(o % 3 + 2) % 3];
    const bool convex = (m.points[far] - centroid).dot(N) < 0;
    if (convex && std::abs(wn.dot(N)) <= rules.cos_rim) sharp_len += l;
  });
  const double r_eq = std::sqrt(area / M_PI);
  if (rules.small && r_eq >= 3 * h) return false;  // a large face: the first pass's
  if (!(rim_len > 0) || sharp_len < 0.9 * rim_len) {
    why("rim not sharp", centroid);
    return false;
  }
  if (patch_euler(m, topo, ws, face) != 1) {
    why("not a disc", centroid);
    return false;
  }
  if (!rules.small && r_eq < 3 * h) {
    why("too small", centroid);
    return false;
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
    return false;
  }
  // The wall behind the rim must be a tube: a clean, tube-like, orthogonal cut deeper in.
  // A small face's depth and margin are in its own radii (its edges are as long as it), and
  // its cut is orthogonal to the wall across its rim (the direction most orthogonal to that
  // wall's normals), below its lowest vertex: a decimated end may be cut aslant.
  Vec3 dir = N;
  double below = 0;  // of the face's lowest vertex along dir, under fc
  if (rules.small) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ew(W);
    dir = ew.eigenvectors().col(0);
    if (dir.dot(N) < 0) dir = -dir;
    if (dir.dot(N) < 0.5) {
      why("wall across the rim not along the face's normal", fc);
      return false;
    }
    below = std::max(0.0, face_reach_below(m, face, fc, dir));
  }
  const double d_chk = rules.small ? 0.5 * r_eq : std::max(3 * h, 0.5 * r_eq);
  const Vec3 limit_c = fc;
  const double limit_r = 2 * r_eq + 2 * (d_chk + below);
  PlaneCut check;
  if (!cut_with_plane(ctx, ws, seed, fc - (below + d_chk) * dir, dir, limit_c, limit_r, check) ||
      !check.clean) {
    why("no clean tube behind", fc);
    return false;
  }
  double rho = 1;
  const Vec3 axis = cut_normal(ctx, check.rim, dir, &rho);
  if (!(rho <= params.rho_max) || axis.dot(dir) < std::cos(M_PI / 6)) {
    why("wall behind not tube-like", fc);
    return false;
  }
  if (min_plane_surface_angle_deg(ctx, check.rim, dir) < params.orthogonality_deg) {
    why("wall behind not orthogonal", fc);
    return false;
  }
  if (check.radius < 0.5 * r_eq || check.radius > 2 * r_eq) {
    why("radius behind differs", fc);
    return false;
  }
  // The plane: orthogonal to the tube axis, just below the lowest face vertex.
  const double margin = rules.small ? 0.1 * r_eq : std::max(1.5 * h, 0.1 * r_eq);
  return !cut_below_face(ctx, ws, params, face, fc, axis, margin, seed, limit_c, limit_r, rho,
                         check.region, fe);
}

double cos_deg(double deg) { return std::cos(deg * M_PI / 180.0); }

void small_flat_ends(const TipContext& ctx, Workspace& ws, const OutletParams& params,
                     std::vector<char>& used, std::vector<int32_t>& core,
                     std::vector<int32_t>& face, std::vector<FlatEnd>& out) {
  const TriMesh& m = *ctx.mesh;
  const Topology& topo = *ctx.topo;
  const int32_t nt = m.num_triangles();
  FlatEnd fe;
  // Small faces (a decimated vessel's end: a few triangles whose corners are far too
  // curved for the flat-vertex test), from triangles next to a sharp edge only.
  const FaceRules small{true, cos_deg(params.small_flat_face_deg),
                        cos_deg(params.small_flat_rim_deg)};
  // (Normals recomputed per edge rather than stored: no array of T normals on a large tree.)
  std::vector<char> sharp(nt, 0);
#pragma omp parallel for schedule(static, 4096)
  for (int32_t t = 0; t < nt; ++t) {
    const Vec3 n = facet_normal(ctx, t);
    for (int k = 0; k < 3 && !sharp[t]; ++k)
      sharp[t] = n.dot(facet_normal(ctx, he_face(topo.opposite[3 * t + k]))) <= small.cos_rim;
  }
  // Afresh: the first pass passed over small faces silently (and a large face is not small).
  std::fill(used.begin(), used.end(), 0);
  for (int32_t t0 = 0; t0 < nt; ++t0) {
    if (used[t0] || !sharp[t0]) continue;
    if (examine_face(ctx, ws, params, small, nullptr, t0, used, core, face, fe))
      out.push_back(std::move(fe));
  }
}

}  // namespace

double face_reach_below(const TriMesh& m, const std::vector<int32_t>& face, const Vec3& fc,
                        const Vec3& dir) {
  double below = -std::numeric_limits<double>::infinity();
  for (int32_t t : face)
    for (int32_t v : m.triangles[t]) below = std::max(below, (fc - m.points[v]).dot(dir));
  return below;
}

const char* cut_below_face(const TipContext& ctx, Workspace& ws, const OutletParams& params,
                           const std::vector<int32_t>& face, const Vec3& fc, const Vec3& axis,
                           double margin, int32_t seed, const Vec3& limit_c, double limit_r,
                           double rho, const std::vector<int32_t>& check_region, FlatEnd& fe) {
  const TriMesh& m = *ctx.mesh;
  const double min_sd = -face_reach_below(m, face, fc, axis);
  fe = FlatEnd();
  fe.seed = seed;
  if (!cut_with_plane(ctx, ws, seed, fc + (min_sd - margin) * axis, axis, limit_c, limit_r,
                      fe.plane.cut) ||
      !fe.plane.cut.clean)
    return "no clean cut below the face";
  fe.plane.normal = axis;
  fe.plane.point = fe.plane.cut.rim.centroid;
  fe.plane.radius = fe.plane.cut.radius;
  fe.plane.rho = rho;
  fe.plane.min_angle_deg = min_plane_surface_angle_deg(ctx, fe.plane.cut.rim, axis);
  if (fe.plane.min_angle_deg < params.orthogonality_deg) return "cut below the face not orthogonal";
  fe.plane.ok = true;
  for (int32_t t : check_region)
    for (int32_t v : m.triangles[t]) fe.covered_vertices.push_back(v);
  return nullptr;
}

std::vector<FlatEnd> find_flat_ends(const TipContext& ctx, Workspace& ws,
                                    const OutletParams& params) {
  const TriMesh& m = *ctx.mesh;
  const int32_t nt = m.num_triangles();
  const double h = ctx.edge;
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
  FlatEnd fe;
  const FaceRules large{false, cos_deg(params.flat_face_angle_deg),
                        cos_deg(params.flat_rim_angle_deg)};
  for (int32_t t0 = 0; t0 < nt; ++t0) {
    if (!flat_tri[t0] || used[t0]) continue;
    if (examine_face(ctx, ws, params, large, &flat_tri, t0, used, core, face, fe))
      out.push_back(std::move(fe));
  }
  if (params.small_flat_rim_deg > 0) small_flat_ends(ctx, ws, params, used, core, face, out);
  if (params.oblique_flat_end_deg > 0) find_oblique_flat_ends(ctx, ws, params, out);
  return out;
}

}  // namespace arbor
