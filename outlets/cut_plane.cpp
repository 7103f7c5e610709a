#include "outlets/cut_plane.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "outlets/aneurysm_dome.h"

namespace arbor {

bool cut_with_plane(const TipContext& ctx, Workspace& ws, int32_t seed, const Vec3& point,
                    const Vec3& normal, const Vec3& limit_center, double limit_radius,
                    PlaneCut& out) {
  const TriMesh& m = *ctx.mesh;
  const Topology& topo = *ctx.topo;
  out = PlaneCut();
  auto sd = [&](int32_t v) { return (m.points[v] - point).dot(normal); };
  if (!(sd(seed) > 0)) return false;
  const double lim2 = limit_radius * limit_radius;
  const uint32_t s = ws.next();
  bool leaked = false;
  auto touches = [&](int32_t t) {
    const Tri& f = m.triangles[t];
    return sd(f[0]) > 0 || sd(f[1]) > 0 || sd(f[2]) > 0;
  };
  for_each_outgoing(m, topo, seed, [&](int32_t h) {
    const int32_t t = he_face(h);
    if (ws.tmark[t] != s) ws.tmark[t] = s, out.region.push_back(t);
  });
  for (size_t q = 0; q < out.region.size() && !leaked; ++q) {
    const int32_t t = out.region[q];
    const Tri& f = m.triangles[t];
    double d[3];
    int pos = 0;
    for (int k = 0; k < 3; ++k) {
      d[k] = sd(f[k]);
      if (d[k] > 0) {
        ++pos;
        if (ws.vmark[f[k]] != s) {
          ws.vmark[f[k]] = s;
          out.beyond_vertices.push_back(f[k]);
          if ((m.points[f[k]] - limit_center).squaredNorm() > lim2) leaked = true;
        }
      }
      const int32_t o = topo.opposite[3 * t + k];
      if (o < 0) continue;
      const int32_t n = he_face(o);
      if (ws.tmark[n] != s && touches(n)) ws.tmark[n] = s, out.region.push_back(n);
    }
    if (pos == 3) continue;
    // A cut triangle: the segment joins the two sign changes along its edges.
    append_rim_segment(m, t, d, false, out.rim);
  }
  if (out.rim.length > 0) out.rim.centroid /= out.rim.length;
  if (!leaked && out.rim.length > 0) {
    double r = 0;
    for (size_t i = 0; i < out.rim.a.size(); ++i) {
      const double l = (out.rim.b[i] - out.rim.a[i]).norm();
      r += l * (0.5 * (out.rim.a[i] + out.rim.b[i]) - out.rim.centroid).norm();
    }
    out.radius = r / out.rim.length;
    out.clean = patch_euler(m, topo, ws, out.region) == 1;
  }
  return true;
}

Vec3 cut_normal(const TipContext& ctx, const Rim& rim, const Vec3& reference, double* rho) {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < rim.triangles.size(); ++i) {
    const Vec3 n = cut_face_normal(ctx, rim.triangles[i]);
    N += (rim.b[i] - rim.a[i]).norm() * (n * n.transpose());
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending: σ3, σ2, σ1
  *rho = ev(1) > 0 ? std::max(0.0, ev(0)) / ev(1) : 1.0;
  Vec3 n = es.eigenvectors().col(0);
  if (n.dot(reference) < 0) n = -n;
  return n;
}

namespace {

// How round a cut curve is: the square root of the ratio of its two larger second moments
// (rim_moments, λ2/λ1); 1 for a circle.
double rim_roundness(const Rim& rim) {
  Vec3 ev, n;
  if (!rim_moments(rim, &ev, &n)) return 0.0;
  return ev(2) > 0 ? std::sqrt(std::max(0.0, ev(1)) / ev(2)) : 0.0;
}

// The angle in degrees between two unit vectors.
double degrees_between(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
}

bool accept_cut(const TipContext& ctx, const PlaneCut& cut, const Vec3& n, double* angle) {
  if (!cut.clean) return false;
  *angle = min_plane_surface_angle_deg(ctx, cut.rim, n);
  return true;
}

}  // namespace

bool tube_axis_at_cut(const TipContext& ctx, Workspace& ws, int32_t seed, const CutPlaneResult& c,
                      const Vec3& limit_center, double limit_radius, const AxisSections& sections,
                      Vec3* axis) {
  const double r = c.cut.radius;
  if (!(r > 0) || !(sections.depth_radii > 0)) return false;
  const double step = 0.5 * r;  // sections every half radius
  auto count = [](double radii) { return static_cast<int>(std::floor(2.0 * radii + 1e-9)); };
  const int below_n = std::max(1, count(sections.depth_radii));
  const int above_n = std::max(0, count(sections.above_radii));
  std::vector<Vec3> centre{c.cut.rim.centroid};
  PlaneCut section;
  // Depth k·step below the cut (k < 0: above it), while each section is clean and of about
  // the cut's radius (a junction below, the rounded end above stop it).
  auto add = [&](int k) {
    const double depth = k * step;
    const Vec3 x = c.cut.rim.centroid - depth * c.normal;
    if (!cut_with_plane(ctx, ws, seed, x, c.normal, limit_center,
                        limit_radius + std::max(0.0, depth), section) ||
        !section.clean || std::abs(section.radius - r) > sections.tolerance * r)
      return false;
    centre.push_back(section.rim.centroid);
    return true;
  };
  for (int k = 1; k <= below_n && add(k); ++k) {
  }
  for (int k = 1; k <= above_n && add(-k); ++k) {
  }
  if (centre.size() < 3) return false;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& q : centre) mean += q;
  mean /= static_cast<double>(centre.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const Vec3& q : centre) C += (q - mean) * (q - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Vec3 a = es.eigenvectors().col(2);
  if (!(a.squaredNorm() > 0)) return false;
  a.normalize();
  if (a.dot(c.normal) < 0) a = -a;
  *axis = a;
  return true;
}

void refine_cut_plane(const TipContext& ctx, Workspace& ws, int32_t seed, const Vec3& limit_center,
                      double limit_radius, const OutletParams& params, CutPlaneResult& r) {
  PlaneCut trial;
  for (int k = 0; k < params.refinements; ++k) {
    double rho = 1;
    const Vec3 n = cut_normal(ctx, r.cut.rim, r.normal, &rho);
    if (!(rho <= params.rho_max)) break;
    const Vec3 p = r.cut.rim.centroid;
    if (!cut_with_plane(ctx, ws, seed, p, n, limit_center, limit_radius, trial)) break;
    double angle = 0;
    if (!accept_cut(ctx, trial, n, &angle)) break;
    if (!(angle > r.min_angle_deg) || angle < params.orthogonality_deg) break;
    r.point = p, r.normal = n, r.min_angle_deg = angle, r.rho = rho;
    std::swap(r.cut, trial);
  }
}

bool wall_axis_near_cut(const TipContext& ctx, Workspace& ws, const PlaneCut& cut,
                        const Vec3& towards, double radius, Vec3* axis) {
  const TriMesh& m = *ctx.mesh;
  const Vec3 c = cut.rim.centroid;
  const double r2 = radius * radius;
  const uint32_t s = ws.next();
  std::vector<int32_t> reached;
  auto reach = [&](int32_t v) {
    if (ws.vmark[v] != s && (m.points[v] - c).squaredNorm() <= r2)
      ws.vmark[v] = s, reached.push_back(v);
  };
  for (int32_t t : cut.rim.triangles)
    for (int32_t v : m.triangles[t]) reach(v);
  for (size_t i = 0; i < reached.size(); ++i)
    for_each_outgoing(m, *ctx.topo, reached[i], [&](int32_t h) { reach(he_target(m, h)); });
  if (reached.size() < 6) return false;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int32_t v : reached) C += ctx.curv.normals[v] * ctx.curv.normals[v].transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Vec3 a = es.eigenvectors().col(0);
  *axis = a.dot(towards) < 0 ? Vec3(-a) : a;
  return true;
}

int ends_beyond_cut(const TipContext& ctx, Workspace& ws, const PlaneCut& cut, const Vec3& normal,
                    double prominence) {
  const TriMesh& m = *ctx.mesh;
  const std::vector<int32_t>& vs = cut.beyond_vertices;
  const uint32_t s = ws.next();
  for (size_t i = 0; i < vs.size(); ++i)
    ws.vmark2[vs[i]] = s, ws.vcount[vs[i]] = static_cast<int32_t>(i);
  std::vector<double> h(vs.size());
  for (size_t i = 0; i < vs.size(); ++i) h[i] = (m.points[vs[i]] - cut.rim.centroid).dot(normal);
  std::vector<int32_t> order(vs.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int32_t a, int32_t b) { return h[a] != h[b] ? h[a] > h[b] : vs[a] < vs[b]; });
  // Vertices join from the highest down; where two components meet, the one with the lower
  // peak ends there, and counts when its peak stands `prominence` above that height.
  std::vector<int32_t> parent(vs.size(), -1);
  std::vector<double> peak(vs.size(), 0);
  auto root = [&](int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  int ends = 0;
  for (const int32_t i : order) {
    parent[i] = i;
    peak[i] = h[i];
    for_each_outgoing(m, *ctx.topo, vs[i], [&](int32_t he) {
      const int32_t v = he_target(m, he);
      if (ws.vmark2[v] != s || parent[ws.vcount[v]] < 0) return;
      int32_t a = root(i), b = root(ws.vcount[v]);
      if (a == b) return;
      if (peak[a] < peak[b]) std::swap(a, b);
      if (peak[b] - h[i] >= prominence) ++ends;
      parent[b] = a;
    });
  }
  // Pieces not joined through the region's vertices meet at the plane (height 0): the
  // highest counts, the others when they stand `prominence` above it.
  double top = -1e300;
  int high = 0;
  for (size_t i = 0; i < vs.size(); ++i)
    if (parent[i] == static_cast<int32_t>(i)) {
      top = std::max(top, peak[i]);
      high += peak[i] >= prominence;
    }
  if (!vs.empty()) ends += top >= prominence ? high : 1;
  return ends;
}

CutPlaneResult orient_cut_plane(const TipContext& ctx, Workspace& ws, int32_t seed,
                                const GrowResult& grown, const OutletParams& params) {
  const TriMesh& m = *ctx.mesh;
  CutPlaneResult r;
  const Rim& rim = grown.patch.rim;
  if (!(rim.length > 0)) {
    r.reason = "empty rim";
    return r;
  }
  const Vec3 towards_tip = m.points[seed] - rim.centroid;
  double rho = 1;
  Vec3 n = cut_normal(ctx, rim, towards_tip, &rho);
  if (!(rho <= params.rho_max)) {
    r.reason = "rim not tube-like (rho " + std::to_string(rho) + ")";
    return r;
  }
  const Vec3 limit_c = grown.center;
  double limit_r = 2.0 * grown.radius;
  Vec3 p = rim.centroid;
  if (!cut_with_plane(ctx, ws, seed, p, n, limit_c, limit_r, r.cut) || !r.cut.clean) {
    r.reason = "initial plane does not separate the tip";
    return r;
  }
  r.point = p, r.normal = n, r.rho = rho;
  r.min_angle_deg = min_plane_surface_angle_deg(ctx, r.cut.rim, n);
  refine_cut_plane(ctx, ws, seed, limit_c, limit_r, params, r);
  // Fine-tuning: an over-inflated sphere leaves the AICC of the region beyond the plane
  // below the plane; move the plane through it and re-orient.
  PlaneCut trial;
  for (int k = 0; k < params.fine_tune_steps; ++k) {
    Vec3 a;
    if (!average_icc(m, ctx.curv, ctx.icc, r.cut.beyond_vertices, &grown.center, &a)) break;
    if (!((a - r.point).dot(r.normal) < 0)) break;
    if (!cut_with_plane(ctx, ws, seed, a, r.normal, limit_c, limit_r, trial) || !trial.clean) break;
    double rho2 = 1;
    const Vec3 n2 = cut_normal(ctx, trial.rim, r.normal, &rho2);
    PlaneCut trial2;
    if (!(rho2 <= params.rho_max) ||
        !cut_with_plane(ctx, ws, seed, a, n2, limit_c, limit_r, trial2) || !trial2.clean)
      break;
    const double angle = min_plane_surface_angle_deg(ctx, trial2.rim, n2);
    if (angle < params.orthogonality_deg) break;
    r.point = a, r.normal = n2, r.rho = rho2, r.min_angle_deg = angle;
    std::swap(r.cut, trial2);
  }
  // The plane through the cut curve's centroid along direction d, when that cut is clean
  // and orthogonal.
  auto take_direction = [&](const Vec3& d) {
    const Vec3 p0 = r.cut.rim.centroid;
    if (!cut_with_plane(ctx, ws, seed, p0, d, limit_c, limit_r, trial) || !trial.clean) return;
    const double angle = min_plane_surface_angle_deg(ctx, trial.rim, d);
    if (angle < params.orthogonality_deg) return;
    r.point = p0, r.normal = d, r.min_angle_deg = angle;
    std::swap(r.cut, trial);
  };
  // The axis of the tube at the cut: where the rim's normals lean (voxel ridges on a thin
  // vessel, a bulb swelling above its stem), the centroids of parallel sections below and
  // above it still lie on the axis. A second estimate comes from the wall's normals around
  // the cut: where voxel ridges make the rim's normals and the sections' centroids lean,
  // the two lean apart, and the plane takes their mean. Sections parallel to a leaning plane
  // are oblique; the next pass takes them parallel to the plane the last one gave.
  const AxisSections sections{params.axis_depth_radii, params.axis_above_radii,
                              params.axis_section_tolerance};
  auto align_with_axis = [&]() {
    for (int pass = 0; pass < params.axis_passes; ++pass) {
      Vec3 axis;
      if (params.axis_depth_radii > 0 &&
          tube_axis_at_cut(ctx, ws, seed, r, limit_c, limit_r, sections, &axis) &&
          degrees_between(axis, r.normal) > params.axis_tilt_deg)
        take_direction(axis);
      if (params.axis_ball_radii > 0 &&
          wall_axis_near_cut(ctx, ws, r.cut, r.normal, params.axis_ball_radii * r.cut.radius,
                             &axis))
        take_direction((axis + r.normal).normalized());
    }
  };
  // The vessel must go on below the cut for junction_clearance radii: a parallel cut there,
  // below `at` (the plane's point or its cut's centroid), is clean and of about the same
  // radius; `reach` widens the limit ball.
  auto tube_below_from = [&](const CutPlaneResult& c, const Vec3& at, double reach) {
    const Vec3 x = at - params.junction_clearance * c.cut.radius * c.normal;
    PlaneCut below;
    return cut_with_plane(ctx, ws, seed, x, c.normal, limit_c, limit_r + reach, below) &&
           below.clean && std::abs(below.radius - c.cut.radius) <= 0.25 * c.cut.radius;
  };
  auto tube_below = [&](const CutPlaneResult& c) { return tube_below_from(c, c.point, 0.0); };
  const Vec3 rim_normal = r.normal;
  align_with_axis();
  // Next to a rounded end the axis is least clear (the wall turns into the end). Where the
  // rim's normal, the sections' axis and the wall's axis spread apart by
  // apex_clearance_spread_deg (voxel ridges; on a thin ridged vessel the plane then leans
  // 17 degrees in the median next to the end, 10 at 2.5 radii down), a plane less than
  // apex_clearance_radii below the apex moves down the tube to that depth, along its normal
  // or else along one of the axes, and is aligned again there. It stays where it was unless
  // the deeper cut is clean, of about its radius, orthogonal, and has a tube below it
  // (junction_clearance).
  auto apex_height = [&](const Vec3& d) {
    double h = 0;
    for (int32_t v : r.cut.beyond_vertices)
      h = std::max(h, (m.points[v] - r.cut.rim.centroid).dot(d));
    return h;
  };
  if (params.apex_clearance_radii > 0 &&
      params.apex_clearance_radii * r.cut.radius - apex_height(r.normal) > 0.05 * r.cut.radius) {
    std::vector<Vec3> dirs{r.normal};
    Vec3 axis;
    double spread = 0;
    auto apart = [&](const Vec3& a, const Vec3& b) {
      spread = std::max(spread, degrees_between(a, b));
    };
    if (params.axis_ball_radii > 0 &&
        wall_axis_near_cut(ctx, ws, r.cut, r.normal, params.axis_ball_radii * r.cut.radius,
                           &axis)) {
      dirs.push_back(axis);
      apart(rim_normal, axis);
    }
    if (params.axis_depth_radii > 0 &&
        tube_axis_at_cut(ctx, ws, seed, r, limit_c, limit_r, sections, &axis)) {
      dirs.push_back(axis);
      apart(rim_normal, axis);
    }
    if (dirs.size() == 3) {
      apart(dirs[1], dirs[2]);
      dirs.push_back((dirs[1] + dirs[2]).normalized());
    }
    if (spread < params.apex_clearance_spread_deg) dirs.clear();
    const double r0 = r.cut.radius;
    for (const Vec3& d : dirs) {
      const double down = params.apex_clearance_radii * r0 - apex_height(d);
      if (!(down > 0.05 * r0)) break;  // deep enough already
      if (!cut_with_plane(ctx, ws, seed, r.cut.rim.centroid - down * d, d, limit_c, limit_r + down,
                          trial) ||
          !trial.clean || !(std::abs(trial.radius - r0) <= 0.25 * r0))
        continue;
      const CutPlaneResult kept = r;
      const double kept_limit = limit_r;
      limit_r += down;
      r.point = trial.rim.centroid, r.normal = d;
      r.min_angle_deg = min_plane_surface_angle_deg(ctx, trial.rim, d);
      std::swap(r.cut, trial);
      align_with_axis();
      if (r.min_angle_deg >= params.orthogonality_deg &&
          tube_below_from(r, r.cut.rim.centroid, params.junction_clearance * r.cut.radius))
        break;
      r = kept;
      limit_r = kept_limit;
    }
  }
  // A plane that reached into a junction (a short stub, whose sphere met its junction) moves
  // out towards the tip, through the AICC of the part beyond it, while the cut stays clean
  // and orthogonal, until the tube goes on below it.
  for (int k = 0; k < params.fine_tune_steps && params.junction_clearance > 0 && !tube_below(r);
       ++k) {
    Vec3 a;
    if (!average_icc(m, ctx.curv, ctx.icc, r.cut.beyond_vertices, &grown.center, &a)) break;
    const double ahead = (a - r.point).dot(r.normal);
    if (!(ahead > 0.02 * r.cut.radius)) break;
    const Vec3 x = r.point + ahead * r.normal;  // stay on the axis: move along the normal
    if (!cut_with_plane(ctx, ws, seed, x, r.normal, limit_c, limit_r, trial) || !trial.clean) break;
    const double angle = min_plane_surface_angle_deg(ctx, trial.rim, r.normal);
    if (angle < params.orthogonality_deg) break;
    r.point = x, r.min_angle_deg = angle;
    std::swap(r.cut, trial);
  }
  // A plane with no tube below it may cut a bump of the label on a vessel's end (boundary
  // voxels flipped at the end of a one-voxel vessel): its parallel sections below widen to
  // the end's own radius. Such a plane moves to the first section within 3 of its radii
  // below (every 0.75 radius) that is wider_end_ratio times as wide, takes that section's
  // normals' plane, refined and aligned with the axis there, if the cut is clean,
  // orthogonal, still as wide, round (wider_end_roundness: a junction's section is not)
  // and holds one end; up to 4 such moves, until the tube goes on below it. The end's plane
  // must then turn from the first by wider_end_turn_deg: a bump leans on the end it stands
  // on (16–40° on thin_ridged), the narrow end of a tapering vessel is in line with its wider
  // part (3.5° on the CT's). Otherwise the plane stays where it was.
  auto move_to_wider_end = [&]() {
    const double r0 = r.cut.radius;
    for (int k = 1; k <= 4; ++k) {
      const double down = 0.75 * k * r0;
      if (!cut_with_plane(ctx, ws, seed, r.cut.rim.centroid - down * r.normal, r.normal, limit_c,
                          limit_r + down, trial) ||
          !trial.clean)
        return false;
      if (trial.radius < params.wider_end_ratio * r0) continue;
      double rho2 = 1;
      const Vec3 n2 = cut_normal(ctx, trial.rim, r.normal, &rho2);
      if (!(rho2 <= params.rho_max)) return false;
      const double reach = limit_r + down + trial.radius;
      PlaneCut wider;
      if (!cut_with_plane(ctx, ws, seed, trial.rim.centroid, n2, limit_c, reach, wider) ||
          !wider.clean)
        return false;
      limit_r = reach;
      r.point = wider.rim.centroid, r.normal = n2, r.rho = rho2;
      r.min_angle_deg = min_plane_surface_angle_deg(ctx, wider.rim, n2);
      std::swap(r.cut, wider);
      refine_cut_plane(ctx, ws, seed, limit_c, limit_r, params, r);
      align_with_axis();
      return r.min_angle_deg >= params.orthogonality_deg &&
             r.cut.radius >= params.wider_end_ratio * r0 &&
             rim_roundness(r.cut.rim) >= params.wider_end_roundness &&
             !(params.end_prominence_radii > 0 &&
               ends_beyond_cut(ctx, ws, r.cut, r.normal,
                               params.end_prominence_radii * r.cut.radius) > 1);
    }
    return false;
  };
  if (params.wider_end_ratio > 0 && params.junction_clearance > 0 &&
      r.min_angle_deg >= params.orthogonality_deg && !tube_below(r)) {
    const CutPlaneResult before = r;
    const double before_limit = limit_r;
    bool settled = false;
    for (int move = 0; move < 4 && !settled && move_to_wider_end(); ++move) settled = tube_below(r);
    if (settled && degrees_between(before.normal, r.normal) < params.wider_end_turn_deg)
      settled = false;  // in line with the end below: the narrow end of a taper, kept
    if (!settled) r = before, limit_r = before_limit;
  }
  if (r.min_angle_deg < params.orthogonality_deg) {
    r.reason = "plane not orthogonal to the surface (" + std::to_string(r.min_angle_deg) + " deg)";
    return r;
  }
  // A disc beyond the cut may still hold two branches past a junction (a Y cut below it):
  // not one tip, and it would mark both branches' seeds as grown.
  if (params.end_prominence_radii > 0 &&
      ends_beyond_cut(ctx, ws, r.cut, r.normal, params.end_prominence_radii * r.cut.radius) > 1) {
    r.reason = "two ends beyond the cut (a junction)";
    return r;
  }
  // An aneurysm's dome is wall: the study simulates it.
  if (params.dome_neck_ratio > 0 &&
      on_aneurysm_dome(ctx, ws, r.cut, r.normal, params.dome_neck_ratio, params.dome_neck_length,
                       &r.dome)) {
    r.reason = "an aneurysm's dome (wider than its neck, on a vessel)";
    return r;
  }
  // The plane point is the centre of the final cut curve (on the tube axis).
  r.point = r.cut.rim.centroid;
  r.radius = r.cut.radius;
  r.ok = true;
  return r;
}

}  // namespace arbor
