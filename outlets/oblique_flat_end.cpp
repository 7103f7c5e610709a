#include "outlets/oblique_flat_end.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "core/geometry.h"
#include "core/log.h"

namespace arbor {

namespace {

double cos_deg(double deg) { return std::cos(deg * M_PI / 180.0); }

// The plane through `point` with unit `normal`.
struct Plane {
  Vec3 point, normal;
  bool shared = false;  ///< a side of the box that holds two or more separate faces
};

// Whether the plane through `fc` with unit normal N supports component c: none of its
// vertices lies more than an edge beyond it, give or take 2° of the plane's tilt (an image's
// border, seen aslant: the grid's sides are not the world's). Stops at the first vertex
// beyond. O(V) at most.
bool supports_component(const TipContext& ctx, const Vec3& N, const Vec3& fc, int32_t c) {
  const TriMesh& m = *ctx.mesh;
  const double h = ctx.edge, tilt = std::sin(2.0 * M_PI / 180.0);
  for (size_t v = 0; v < m.points.size(); ++v) {
    if (ctx.vertex_component[v] != c) continue;
    const Vec3 d = m.points[v] - fc;
    const double up = d.dot(N);
    if (up > h && up > h + tilt * (d - up * N).norm()) return false;
  }
  return true;
}

// The face itself as the end, where no orthogonal cut fits behind it (the border lies
// within about a radius of a junction, or the vessel leaves too aslant): a face on a side
// of the bounding box is the image's border, the opening the vessel leaves through, and
// the outlet lies in its plane, 1.5 edges below its lowest vertex. Taken when the face
// (its rim `rim_len` long) is round enough not to be a strip of wall, that cut is clean
// and tube-like (rho_max), the face spans at least border_face_share of the section across
// (a round tip's crown on the box side spans under half of it), and beyond the section
// lies no more than the face and the band of wall round it. Returns an empty string then,
// with the end in `fe`, else why not.
std::string border_face_end(const TipContext& ctx, Workspace& ws, const OutletParams& params,
                            const std::vector<int32_t>& face, const Vec3& fc, const Vec3& N,
                            double area, double minor, double major, double rim_len, int32_t seed,
                            double share, FlatEnd& fe) {
  const TriMesh& m = *ctx.mesh;
  const double h = ctx.edge;
  const double low = -std::max(0.0, face_reach_below(m, face, fc, N));  // its lowest vertex
  // A disc or an ellipse in its plane (4π area / rim² at least 0.2, as an ellipse's up to
  // its 6:1 with a ragged rim), not a strip along a wall touching the box's side.
  if (4 * M_PI * area < 0.2 * rim_len * rim_len) return "a strip, not a face";
  fe = FlatEnd();
  fe.seed = seed;
  PlaneCut& cut = fe.plane.cut;
  // Just below the face's rounded rim, or closer to it where the border lies by a junction.
  double depth = 0;
  bool clean = false;
  for (double margin : {1.5, 1.0, 0.5}) {
    depth = margin * h - low;
    if (cut_with_plane(ctx, ws, seed, fc - depth * N, N, fc, 1.5 * major + 4 * h, cut) &&
        cut.clean) {
      clean = true;
      break;
    }
  }
  if (!clean) return "no clean cut along the face";
  // The section's semi-axes from its rim's second moments per length (b²/2 along a
  // circle's or an ellipse's minor axis, near enough).
  Vec3 moments, unused;
  if (!rim_moments(cut.rim, &moments, &unused)) return "no clean cut along the face";
  const double s_minor = std::sqrt(2 * std::max(0.0, moments(1)) / cut.rim.length);
  const double s_major = std::sqrt(2 * std::max(0.0, moments(2)) / cut.rim.length);
  if (!(minor >= share * s_minor)) {
    std::ostringstream os;
    os << "face narrower than the section below it (" << minor / s_minor << " of it across)";
    return os.str();
  }
  double rho = 1;
  cut_normal(ctx, cut.rim, N, &rho);
  if (!(rho <= params.rho_max)) return "section along the face not tube-like";
  double beyond = 0;
  for (int32_t t : cut.region) beyond += triangle_area(m, t);
  if (beyond > 1.5 * (area + cut.rim.length * depth * s_major / std::max(s_minor, h)))
    return "more than the face beyond the section along it";
  fe.plane.normal = N;
  fe.plane.point = cut.rim.centroid;
  fe.plane.radius = cut.radius;
  fe.plane.rho = rho;
  fe.plane.min_angle_deg = min_plane_surface_angle_deg(ctx, cut.rim, N);
  fe.plane.ok = true;
  for (int32_t t : cut.region)
    for (int32_t v : m.triangles[t]) fe.covered_vertices.push_back(v);
  return {};
}

// A face ending a tube cut aslant (a vessel leaving the image's field of view obliquely):
// an ellipse on the border plane, its rim rounded and its middle a little domed by
// smoothing, so that neither the flat-vertex test nor a sharp rim finds it. Grown from t0
// over the triangles whose vertices' fitted normals lie within the growth angle of the
// face's normal and within half an edge of its plane: the plane `fixed` (a side of the
// surface's bounding box; its offset follows the face's centroid) or else the face's mean
// plane as it grows; see find_oblique_flat_ends for what it must then be. Vertices marked in
// `claimed` belong to ends already found. Marks the triangles it grew over in `used`.
bool examine_oblique_face(const TipContext& ctx, Workspace& ws, const OutletParams& params,
                          double cos_face, double cos_grow, int32_t t0, const Plane* fixed,
                          bool by_facets, std::vector<int32_t>* small,
                          const std::vector<char>& claimed, std::vector<char>& used,
                          std::vector<int32_t>& face, FlatEnd& fe) {
  const TriMesh& m = *ctx.mesh;
  const Topology& topo = *ctx.topo;
  const double h = ctx.edge;
  auto say = [&](const std::string& what, const Vec3& at) {
    if (verbosity() < Verbosity::verbose) return;
    std::ostringstream os;
    os << "  oblique flat face near (" << at.x() << ", " << at.y() << ", " << at.z()
       << "): " << what;
    log_detail(os.str());
  };
  auto why = [&](const char* what, const Vec3& at) { say(std::string("rejected: ") + what, at); };
  auto free_tri = [&](int32_t t) {
    for (int32_t v : m.triangles[t])
      if (claimed[v]) return false;
    return true;
  };
  // Grow over the face, keeping its area-weighted normal and centroid as it goes: the
  // triangles whose vertices' fitted normals lie within the growth angle of its normal (the
  // facets of a smoothed label's face tilt by up to 20 degrees; the fits by 5-15) and whose
  // vertices lie within half an edge of its plane.
  const uint32_t s = ws.next();
  face.assign(1, t0);
  ws.tmark[t0] = s;
  auto centre_of = [&](int32_t t) {
    const Tri& f = m.triangles[t];
    return Vec3((m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0);
  };
  double area = triangle_area(m, t0);
  const Tri& f0 = m.triangles[t0];
  Vec3 nsum = area * (ctx.curv.normals[f0[0]] + ctx.curv.normals[f0[1]] + ctx.curv.normals[f0[2]])
                         .normalized(),
       csum = area * centre_of(t0);
  for (size_t q = 0; q < face.size(); ++q) {
    const int32_t t = face[q];
    const Vec3 N = fixed ? fixed->normal : Vec3(nsum.normalized());
    const Vec3 c = csum / area;
    for (int k = 0; k < 3; ++k) {
      const int32_t n = he_face(topo.opposite[3 * t + k]);
      if (ws.tmark[n] == s || used[n] || !free_tri(n)) continue;
      bool in = !by_facets || facet_normal(ctx, n).dot(N) >= cos_grow;
      for (int32_t v : m.triangles[n])
        in = in && (by_facets || ctx.curv.normals[v].dot(N) >= cos_grow) &&
             std::abs((m.points[v] - c).dot(N)) <= 0.5 * h;
      if (!in) continue;
      ws.tmark[n] = s;
      face.push_back(n);
      const double a = triangle_area(m, n);
      area += a, nsum += a * facet_normal(ctx, n), csum += a * centre_of(n);
    }
  }
  for (int32_t t : face) used[t] = 1;
  const double r_eq = std::sqrt(area / M_PI);
  const Vec3 N = fixed ? fixed->normal : Vec3(nsum.normalized()), fc = csum / area;
  if (r_eq < (by_facets ? 0.75 : 1.5) * h) {  // small: silent
    if (small) small->insert(small->end(), face.begin(), face.end());
    return false;
  }
  // In-plane shape: the semi-axes of the ellipse with the face's second moments (a/2 and
  // b/2 for a filled ellipse), over the triangles' centres, weighted by area.
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  int32_t seed = -1;
  double best = 1e300;
  for (int32_t t : face) {
    const Vec3 d = centre_of(t) - fc;
    C += triangle_area(m, t) * d * d.transpose();
    for (int32_t v : m.triangles[t]) {
      const double d2 = (m.points[v] - fc).squaredNorm();
      if (d2 < best || (d2 == best && v < seed)) best = d2, seed = v;
    }
  }
  C /= area;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const double minor = 2 * std::sqrt(std::max(0.0, es.eigenvalues()(1)));
  const double major = 2 * std::sqrt(std::max(0.0, es.eigenvalues()(2)));
  if (!(minor > 0) || major > 6 * minor) {
    why("elongated", fc);
    return false;
  }
  // Convex all round (the wall across the rim lies below the face's plane: a cut tube's
  // face), and turning away: the vertices just outside the face turn from its normal by at
  // least 2.5 face angles in the median, where a cap's would go on turning gently.
  const uint32_t sv = ws.next();
  for (int32_t t : face)
    for (int32_t v : m.triangles[t]) ws.vmark[v] = sv;
  double rim_len = 0, convex_len = 0;
  std::vector<double> turns;
  for_each_patch_border_edge(m, topo, ws, face, s, [&](int32_t, int, int32_t o, double l) {
    rim_len += l;
    const int32_t far = m.triangles[he_face(o)][(o % 3 + 2) % 3];
    if ((m.points[far] - fc).dot(N) < 0) convex_len += l;
    if (ws.vmark[far] != sv) {
      ws.vmark[far] = sv;
      turns.push_back(std::acos(std::clamp(ctx.curv.normals[far].dot(N), -1.0, 1.0)));
    }
  });
  if (!(rim_len > 0) || convex_len < 0.75 * rim_len || turns.empty())
    return false;  // a patch of wall: silent
  std::nth_element(turns.begin(), turns.begin() + turns.size() / 2, turns.end());
  if (turns[turns.size() / 2] < 2.5 * std::acos(cos_face)) {  // 20 degrees
    why("rim turns too little", fc);
    return false;
  }
  // A disc, or one with holes where label noise left bumps in the face: its outer rim
  // (the longest loop of its border edges) at least 4/5 of the border's length.
  if (patch_euler(m, topo, ws, face) != 1) {
    std::vector<std::pair<int32_t, int32_t>> edges;
    std::vector<double> lengths;
    std::vector<int32_t> ids;
    for_each_patch_border_edge(m, topo, ws, face, s, [&](int32_t t, int k, int32_t, double l) {
      const Tri& f = m.triangles[t];
      edges.emplace_back(f[k], f[(k + 1) % 3]);
      lengths.push_back(l);
      ids.push_back(f[k]), ids.push_back(f[(k + 1) % 3]);
    });
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<int32_t> parent(ids.size());
    for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int32_t>(i);
    auto index = [&](int32_t v) {
      return static_cast<int32_t>(std::lower_bound(ids.begin(), ids.end(), v) - ids.begin());
    };
    auto root = [&](int32_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (const auto& [a, b] : edges) parent[root(index(a))] = root(index(b));
    std::vector<double> loop(ids.size(), 0.0);
    for (size_t e = 0; e < edges.size(); ++e) loop[root(index(edges[e].first))] += lengths[e];
    if (*std::max_element(loop.begin(), loop.end()) < 0.8 * rim_len) {
      why("not a disc", fc);
      return false;
    }
  }
  auto tube_behind = [&]() -> const char* {
    // The tube behind: sections below the face, each orthogonal to the axis the last one
    // gave, from the axis of the wall round the face on: the direction most orthogonal to
    // the fitted normals of the three rings of vertices outside it (else the face's normal).
    Vec3 axis = N;
    {
      const uint32_t sw = ws.next();
      for (int32_t t : face)
        for (int32_t v : m.triangles[t]) ws.vmark2[v] = sw;
      std::vector<int32_t> front;
      for (int32_t t : face)
        for (int32_t v : m.triangles[t]) front.push_back(v);
      Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) {
        std::vector<int32_t> next;
        for (int32_t v : front)
          for_each_outgoing(m, topo, v, [&](int32_t he) {
            const int32_t u = he_target(m, he);
            if (ws.vmark2[u] == sw) return;
            ws.vmark2[u] = sw;
            next.push_back(u);
            W += ctx.curv.normals[u] * ctx.curv.normals[u].transpose();
          });
        front.swap(next);
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ew(W);
      Vec3 a = ew.eigenvectors().col(0);
      if (a.dot(N) < 0) a = -a;
      if (a.dot(N) >= std::cos(params.oblique_flat_end_deg * M_PI / 180.0)) axis = a;
    }
    PlaneCut check;
    double rho = 1;
    const double depth = std::max(2 * h, 0.5 * minor);
    const double limit_r = 2.5 * major + 2 * depth;  // holds a section just below the face
    // Each pass cuts orthogonally to the axis just below the face and takes the axis of that
    // cut (halfway towards it after the first: an oblique section's normals overshoot); the
    // last clean cut stands.
    PlaneCut trial;
    Vec3 tried = axis;
    bool have = false;
    for (int pass = 0; pass < 6; ++pass) {
      const double below = std::max(0.0, face_reach_below(m, face, fc, tried));
      if (!cut_with_plane(ctx, ws, seed, fc - (below + depth) * tried, tried, fc, limit_r, trial) ||
          !trial.clean)
        break;
      double trial_rho = 1;
      const Vec3 next = cut_normal(ctx, trial.rim, tried, &trial_rho);
      std::swap(check, trial);
      axis = tried, rho = trial_rho, have = true;
      if (next.dot(tried) > std::cos(2.0 * M_PI / 180.0)) break;
      tried = pass == 0 ? next : Vec3((tried + next).normalized());
    }
    if (!have) return "no clean tube behind";
    if (!(rho <= params.rho_max)) return "wall behind not tube-like";
    const double lean = std::acos(std::clamp(axis.dot(N), -1.0, 1.0)) * 180.0 / M_PI;
    if (lean > params.oblique_flat_end_deg)
      return "tube behind leans too far from the face's normal";
    if (min_plane_surface_angle_deg(ctx, check.rim, axis) < params.orthogonality_deg) {
      return "wall behind not orthogonal";
    }
    // The face caps that tube aslant: centred on its axis, at most as wide as the tube
    // across and 1/cos(lean) times that along (less the rim that smoothing rounds off), and
    // not much less.
    const double rt = check.radius;
    const Vec3 off = (fc - check.rim.centroid) - (fc - check.rim.centroid).dot(axis) * axis;
    const double along = rt / axis.dot(N);
    if (off.norm() > 0.35 * rt || minor > 1.15 * rt || minor < 0.4 * rt || major > 1.25 * along ||
        major < 0.4 * along) {
      return "not the tube's section aslant";
    }
    // ... and the tube ends there: what lies beyond the section is the face and the wall
    // between them (a plateau on a vessel's side has the rest of the vessel beyond).
    const uint32_t sr = ws.next();
    double beyond = 0;
    for (int32_t t : check.region) ws.tmark2[t] = sr, beyond += triangle_area(m, t);
    for (int32_t t : face)
      if (ws.tmark2[t] != sr) return "face not beyond the tube's section";
    double reach = 0;  // of the face beyond the section, along the axis
    for (int32_t t : face)
      for (int32_t v : m.triangles[t])
        reach = std::max(reach, (m.points[v] - check.rim.centroid).dot(axis));
    if (beyond > 1.5 * (area + 2 * M_PI * rt * reach))
      return "more than the face beyond the tube's section";
    // The plane: orthogonal to the tube axis, just below the face's lowest vertex.
    return cut_below_face(ctx, ws, params, face, fc, axis, std::max(1.5 * h, 0.1 * check.radius),
                          seed, fc, limit_r, rho, check.region, fe);
  };
  // A face grown over the facets (a decimated mesh's) is only ever a last resort: the tube
  // test's sections are not to be trusted on so few triangles.
  const char* failed = by_facets ? "grown over the facets" : tube_behind();
  // A face not on a box side is the border's where its plane supports the surface: the
  // plane of its points (its normals lean towards the rim's rounding where the vessel
  // leaves aslant, 2-3 degrees).
  Vec3 plane_normal = N;
  if (!fixed) {
    plane_normal = es.eigenvectors().col(0);
    if (plane_normal.dot(N) < 0) plane_normal = -plane_normal;
  }
  if (failed && params.border_face_share > 0 &&
      (fixed || supports_component(ctx, plane_normal, fc, ctx.vertex_component[seed]))) {
    // Half the share on a side that several faces share: an image border across several
    // vessels, where a lone round tip's crown is no longer the likely face.
    const double share = (fixed && fixed->shared ? 0.5 : 1.0) * params.border_face_share;
    const std::string border = border_face_end(ctx, ws, params, face, fc, plane_normal, area, minor,
                                               major, rim_len, seed, share, fe);
    if (border.empty()) {
      say(std::string(failed) + "; the border's face, as a last resort", fc);
      fe.last_resort = true;
      return true;
    }
    say(std::string("rejected: ") + failed + "; not the border's face: " + border, fc);
    return false;
  }
  if (failed) why(failed, fc);
  return !failed;
}

}  // namespace

void find_oblique_flat_ends(const TipContext& ctx, Workspace& ws, const OutletParams& params,
                            std::vector<FlatEnd>& out) {
  const TriMesh& m = *ctx.mesh;
  const int32_t nt = m.num_triangles();
  FlatEnd fe;
  std::vector<char> claimed(m.points.size(), 0);
  for (const FlatEnd& f : out)
    for (int32_t v : f.covered_vertices) claimed[v] = 1;
  const double cos_face = cos_deg(params.flat_face_angle_deg);
  const double cos_grow = cos_deg(params.small_flat_face_deg);
  const double h = ctx.edge;
  std::vector<char> used(nt, 0);
  std::vector<int32_t> face;
  // First the faces on the sides of each component's bounding box: an image's border cuts
  // a vessel along a grid plane, and the cut face is the extreme of what is left. Grown in
  // that plane, which smoothing's doming and rounding leave within half an edge of it.
  {
    const size_t nc = ctx.component_diagonal.size();
    std::vector<Vec3> lo(nc, Vec3::Constant(1e300)), hi(nc, Vec3::Constant(-1e300));
    for (size_t v = 0; v < m.points.size(); ++v) {
      const int32_t c = ctx.vertex_component[v];
      if (c < 0) continue;
      lo[c] = lo[c].cwiseMin(m.points[v]), hi[c] = hi[c].cwiseMax(m.points[v]);
    }
    // Per vertex, the sides it lies on (bit `side`: within half an edge of it), and those
    // whose fitted normal lies within the growth angle of the side's too (`sides_fitted`).
    std::vector<uint8_t> sides(m.points.size(), 0), sides_fitted(m.points.size(), 0);
    auto side_plane = [&](int32_t c, int side) {
      Plane plane{side % 2 ? hi[c] : lo[c], Vec3::Zero()};
      plane.normal[side / 2] = side % 2 ? 1.0 : -1.0;
      return plane;
    };
#pragma omp parallel for schedule(static, 4096)
    for (int64_t v = 0; v < static_cast<int64_t>(m.points.size()); ++v) {
      const int32_t c = ctx.vertex_component[v];
      if (c < 0) continue;
      for (int side = 0; side < 6; ++side) {
        const Plane plane = side_plane(c, side);
        if (std::abs((m.points[v] - plane.point).dot(plane.normal)) > 0.5 * h) continue;
        sides[v] |= static_cast<uint8_t>(1u << side);
        if (ctx.curv.normals[v].dot(plane.normal) >= cos_grow)
          sides_fitted[v] |= static_cast<uint8_t>(1u << side);
      }
    }
    // The sides that hold two or more separate pieces of at least 6 vertices on them (an
    // image border across several vessels), per component: the pieces joined through the
    // edges between vertices on the same side, over those vertices only.
    std::vector<char> shared(nc * 6, 0);
    {
      std::vector<int32_t> on;  // the vertices on a side, in order
      for (size_t v = 0; v < m.points.size(); ++v)
        if (sides[v]) on.push_back(static_cast<int32_t>(v));
      auto index = [&](int32_t v) {
        return static_cast<int32_t>(std::lower_bound(on.begin(), on.end(), v) - on.begin());
      };
      std::vector<int32_t> parent(on.size()), size(on.size());
      auto root = [&](int32_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
      };
      for (int side = 0; side < 6; ++side) {
        const uint8_t bit = static_cast<uint8_t>(1u << side);
        for (size_t i = 0; i < on.size(); ++i) parent[i] = static_cast<int32_t>(i), size[i] = 0;
        for (size_t i = 0; i < on.size(); ++i) {
          if (!(sides[on[i]] & bit)) continue;
          for_each_outgoing(m, *ctx.topo, on[i], [&](int32_t he) {
            const int32_t u = he_target(m, he);
            if (sides[u] & bit) parent[root(static_cast<int32_t>(i))] = root(index(u));
          });
        }
        for (size_t i = 0; i < on.size(); ++i)
          if (sides[on[i]] & bit) ++size[root(static_cast<int32_t>(i))];
        std::vector<int32_t> pieces(nc, 0);
        for (size_t i = 0; i < on.size(); ++i)
          if (parent[i] == static_cast<int32_t>(i) && size[i] >= 6)
            ++pieces[ctx.vertex_component[on[i]]];
        for (size_t c = 0; c < nc; ++c) shared[c * 6 + side] = pieces[c] >= 2;
      }
    }
    // Twice: grown over the vertices' fitted normals, then over the facets' normals where
    // the first left triangles free (a decimated vessel's face: a few triangles, every
    // vertex on its rim, where the fitted normals lean halfway to the wall). The faces the
    // first found too small are free for the second.
    // Their own marks: a face of an image seen aslant grows on a box side as a fragment,
    // which must not keep the later seeds from growing it whole in its own plane.
    std::vector<int32_t> small;
    std::vector<char> used_sides(nt, 0), used_facets;
    for (const bool by_facets : {false, true}) {
      if (by_facets) {
        used_facets = used_sides;
        for (int32_t t : small) used_facets[t] = 0;
      }
      std::vector<char>& u = by_facets ? used_facets : used_sides;
      const std::vector<uint8_t>& on = by_facets ? sides : sides_fitted;
      for (int32_t t0 = 0; t0 < nt; ++t0) {
        const Tri& f = m.triangles[t0];
        const uint8_t on_sides = on[f[0]] & on[f[1]] & on[f[2]];
        if (!on_sides || u[t0] || claimed[f[0]] || claimed[f[1]] || claimed[f[2]]) continue;
        for (int side = 0; side < 6 && !u[t0]; ++side) {
          if (!(on_sides & (1u << side))) continue;
          Plane plane = side_plane(ctx.vertex_component[f[0]], side);
          plane.shared = shared[ctx.vertex_component[f[0]] * 6 + side];
          if (by_facets && facet_normal(ctx, t0).dot(plane.normal) < cos_grow) continue;
          if (examine_oblique_face(ctx, ws, params, cos_face, cos_grow, t0, &plane, by_facets,
                                   by_facets ? nullptr : &small, claimed, u, face, fe)) {
            for (int32_t t : face) used[t] = 1;
            if (!fe.last_resort)
              for (int32_t v : fe.covered_vertices) claimed[v] = 1;
            out.push_back(std::move(fe));
          }
        }
      }
    }
  }
  // Then any face, seeds flattest first (so that a face grows from its middle before a
  // patch of the wall next to it takes its rim): triangles whose vertices' fitted normals
  // agree and whose curvatures are under a twentieth of an inverse edge (the middle of a
  // smoothed face; the wall of a vessel under 20 edges in radius is no seed), by their
  // largest one. Their keys in parallel, the list in triangle order.
  std::vector<double> key(nt, -1.0);
#pragma omp parallel for schedule(static, 4096)
  for (int32_t t0 = 0; t0 < nt; ++t0) {
    const Tri& f = m.triangles[t0];
    if (claimed[f[0]] || claimed[f[1]] || claimed[f[2]]) continue;
    double k = 0;
    for (int32_t v : f) k = std::max({k, std::abs(ctx.curv.k1[v]), std::abs(ctx.curv.k2[v])});
    if (k * h > 0.05) continue;
    const Vec3 n =
        (ctx.curv.normals[f[0]] + ctx.curv.normals[f[1]] + ctx.curv.normals[f[2]]).normalized();
    bool smooth = true;
    for (int32_t v : f) smooth = smooth && ctx.curv.normals[v].dot(n) >= cos_grow;
    if (smooth) key[t0] = k;
  }
  std::vector<std::pair<double, int32_t>> seeds;
  for (int32_t t0 = 0; t0 < nt; ++t0)
    if (key[t0] >= 0) seeds.emplace_back(key[t0], t0);
  std::sort(seeds.begin(), seeds.end());
  for (const auto& [k, t0] : seeds) {
    const Tri& f = m.triangles[t0];
    if (used[t0] || claimed[f[0]] || claimed[f[1]] || claimed[f[2]]) continue;
    if (examine_oblique_face(ctx, ws, params, cos_face, cos_grow, t0, nullptr, false, nullptr,
                             claimed, used, face, fe)) {
      for (int32_t v : fe.covered_vertices) claimed[v] = 1;
      out.push_back(std::move(fe));
    }
  }
}

}  // namespace arbor
