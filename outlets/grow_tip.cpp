#include "outlets/grow_tip.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace arbor {

bool append_rim_segment(const TriMesh& m, int32_t t, const double d[3], bool zero_is_positive,
                        Rim& rim) {
  const Tri& f = m.triangles[t];
  auto positive = [&](double x) { return zero_is_positive ? x >= 0 : x > 0; };
  Vec3 q[2];
  int nq = 0;
  for (int k = 0; k < 3 && nq < 2; ++k) {
    const int k1 = (k + 1) % 3;
    if (positive(d[k]) != positive(d[k1])) {
      const double tt = d[k] / (d[k] - d[k1]);
      q[nq++] = m.points[f[k]] + tt * (m.points[f[k1]] - m.points[f[k]]);
    }
  }
  if (nq < 2) return false;
  rim.triangles.push_back(t);
  rim.a.push_back(q[0]);
  rim.b.push_back(q[1]);
  const double l = (q[1] - q[0]).norm();
  rim.length += l;
  rim.centroid += 0.5 * l * (q[0] + q[1]);
  return true;
}

double angle_deficit(const TriMesh& m, const Topology& topo, int32_t v) {
  double sum = 0;
  const Vec3& p = m.points[v];
  for_each_outgoing(m, topo, v, [&](int32_t h) {
    const Vec3 a = m.points[he_target(m, h)] - p, b = m.points[he_origin(m, he_prev(h))] - p;
    sum += std::atan2(a.cross(b).norm(), a.dot(b));
  });
  return 2.0 * M_PI - sum;
}

std::vector<int32_t> select_seeds(const TipContext& ctx, double min_curvature_ratio,
                                  double min_deficit_deg) {
  const TriMesh& m = *ctx.mesh;
  const int32_t nv = m.num_vertices();
  const double min_deficit = min_deficit_deg * M_PI / 180.0;
  std::vector<char> seed(nv, 0);
#pragma omp parallel for schedule(static, 4096)
  for (int32_t v = 0; v < nv; ++v) {
    const int32_t c = ctx.vertex_component[v];
    if (c < 0) continue;
    if (!(ctx.curv.k1[v] < 0 && ctx.curv.k2[v] < 0)) continue;
    if (!(ctx.icc.irc[v] <= 0.5 * ctx.component_min_side[c])) continue;
    // Tube-like unless round enough, or unless the surface turns at the vertex by as much
    // as a decimated end's few vertices share (the paper's round cap folded into a chisel).
    seed[v] = ctx.curv.k2[v] <= min_curvature_ratio * ctx.curv.k1[v] ||
              (min_deficit > 0 && angle_deficit(m, *ctx.topo, v) >= min_deficit);
  }
  std::vector<std::pair<int64_t, int32_t>> keyed;
  for (int32_t v = 0; v < nv; ++v) {
    if (!seed[v]) continue;
    const double q = 1e-9 * std::max(ctx.component_diagonal[ctx.vertex_component[v]], 1e-300);
    keyed.push_back({static_cast<int64_t>(std::llround(ctx.icc.irc[v] / q)), v});
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<int32_t> seeds(keyed.size());
  for (size_t i = 0; i < keyed.size(); ++i) seeds[i] = keyed[i].second;
  return seeds;
}

void extract_sphere_patch(const TipContext& ctx, Workspace& ws, int32_t seed, const Vec3& center,
                          double radius, SpherePatch& out) {
  PatchGrowth fresh;
  extract_sphere_patch(ctx, ws, seed, center, radius, out, fresh);
}

void extract_sphere_patch(const TipContext& ctx, Workspace& ws, int32_t seed, const Vec3& center,
                          double radius, SpherePatch& out, PatchGrowth& grow) {
  const TriMesh& m = *ctx.mesh;
  const Topology& topo = *ctx.topo;
  const double r2 = radius * radius;
  auto inside = [&](int32_t v) { return (m.points[v] - center).squaredNorm() < r2; };
  auto tri_inside = [&](int32_t t) {
    const Tri& f = m.triangles[t];
    return inside(f[0]) && inside(f[1]) && inside(f[2]);
  };
  const bool continuing = grow.stamp != 0;
  if (!continuing) {
    out.triangles.clear();
    out.vertices.clear();
    grow.frontier.clear();
    grow.boundary = 0;
  }
  out.rim = Rim();
  out.euler = 0;
  out.noise_holes = 0;
  // tmark/vmark: patch membership (stamp kept while the patch grows); tmark2: frontier
  // and rim triangles of this sphere; vmark2/vcount: noise-hole classification.
  const uint32_t s = ws.next();
  if (!continuing) grow.stamp = s;
  const uint32_t sp = grow.stamp;
  std::vector<int32_t>& rim_tris = ws.queue;
  rim_tris.clear();
  if (!continuing && !inside(seed)) {
    grow.stamp = 0;
    return;
  }
  const size_t first_new = out.triangles.size();
  auto add = [&](int32_t t) {  // t joins the patch: its edges to the patch stop being border
    ws.tmark[t] = sp;
    out.triangles.push_back(t);
    for (int k = 0; k < 3; ++k) {
      const int32_t o = topo.opposite[3 * t + k];
      grow.boundary += (o >= 0 && ws.tmark[he_face(o)] == sp) ? -1 : 1;
    }
  };
  auto classify = [&](int32_t n) {  // a triangle next to the patch, not yet in it
    if (ws.tmark[n] == sp || ws.tmark2[n] == s) return;
    if (tri_inside(n)) {
      add(n);
    } else {
      ws.tmark2[n] = s;
      rim_tris.push_back(n);
    }
  };
  if (!continuing) {
    for_each_outgoing(m, topo, seed, [&](int32_t h) {
      const int32_t t = he_face(h);
      if (ws.tmark[t] != sp && tri_inside(t)) add(t);
    });
  } else {
    // The sphere contains every vertex of the previous patch, so the patch only grows:
    // continue from the previous frontier.
    for (int32_t n : grow.frontier) classify(n);
  }
  for (size_t q = first_new; q < out.triangles.size(); ++q) {
    const int32_t t = out.triangles[q];
    for (int k = 0; k < 3; ++k) {
      const int32_t v = m.triangles[t][k];
      if (ws.vmark[v] != sp) ws.vmark[v] = sp, out.vertices.push_back(v);
      const int32_t o = topo.opposite[3 * t + k];
      if (o >= 0) classify(he_face(o));
    }
  }
  // The triangles next to the patch and not inside this sphere (none of them can join
  // later: being inside is a property of the triangle and the sphere alone).
  grow.frontier.assign(rim_tris.begin(), rim_tris.end());
  const int64_t boundary = grow.boundary;
  const int64_t F = static_cast<int64_t>(out.triangles.size());
  out.euler = static_cast<int64_t>(out.vertices.size()) - (3 * F + boundary) / 2 + F;
  // Noise holes: an outside vertex whose whole fan consists of rim triangles.
  for (int32_t t : rim_tris)
    for (int32_t v : m.triangles[t])
      if (!inside(v)) {
        if (ws.vmark2[v] != s) ws.vmark2[v] = s, ws.vcount[v] = 0;
        ++ws.vcount[v];
      }
  auto is_hole_vertex = [&](int32_t v) {
    int valence = 0;
    for_each_outgoing(m, topo, v, [&](int32_t) { ++valence; });
    return ws.vcount[v] == valence;
  };
  auto outside_vertex = [&](int32_t t) {
    const Tri& f = m.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (!inside(f[k])) return k;
    return -1;
  };
  // Pass 1: classify each outside vertex once (-1 = noise hole, -2 = ordinary rim).
  for (int32_t t : rim_tris) {
    const int k = outside_vertex(t);
    if (k < 0) continue;
    const int32_t o = m.triangles[t][k];
    if (ws.vcount[o] < 0) continue;
    if (is_hole_vertex(o)) {
      ws.vcount[o] = -1;
      ++out.noise_holes;
    } else {
      ws.vcount[o] = -2;
    }
  }
  // Pass 2: the rim curve γ runs through every triangle with inside and outside
  // vertices around the patch border (also those touching it at one vertex), except the
  // little loops around noise holes (whose fans hold only edge-adjacent rim triangles).
  const size_t n_adjacent = rim_tris.size();
  for (size_t i = 0; i < n_adjacent; ++i)
    for (int32_t v : m.triangles[rim_tris[i]]) {
      if (!inside(v)) continue;
      for_each_outgoing(m, topo, v, [&](int32_t h) {
        const int32_t t = he_face(h);
        if (ws.tmark[t] == s || ws.tmark2[t] == s) return;
        ws.tmark2[t] = s;
        rim_tris.push_back(t);
      });
    }
  for (int32_t t : rim_tris) {
    const Tri& f = m.triangles[t];
    double d[3];
    bool hole = false;
    for (int k = 0; k < 3; ++k) {
      d[k] = (m.points[f[k]] - center).norm() - radius;
      if (d[k] >= 0 && ws.vmark2[f[k]] == s && ws.vcount[f[k]] == -1) hole = true;
    }
    if (hole) continue;
    append_rim_segment(m, t, d, true, out.rim);
  }
  if (out.rim.length > 0) out.rim.centroid /= out.rim.length;
}

bool rim_moments(const Rim& rim, Vec3* eigenvalues, Vec3* smallest) {
  if (!(rim.length > 0)) return false;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < rim.a.size(); ++i) {
    const Vec3 d = rim.b[i] - rim.a[i];
    const double l = d.norm();
    const Vec3 mid = 0.5 * (rim.a[i] + rim.b[i]) - rim.centroid;
    C += l * (mid * mid.transpose() + d * d.transpose() / 12.0);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  *eigenvalues = es.eigenvalues();  // ascending
  *smallest = es.eigenvectors().col(0);
  return true;
}

bool rim_plane(const Rim& rim, Vec3* normal, double* planarity) {
  Vec3 ev;
  if (!rim_moments(rim, &ev, normal)) return false;
  *planarity = ev(1) > 0 ? std::max(0.0, ev(0)) / ev(1) : 1.0;
  return true;
}

double min_plane_surface_angle_deg(const TipContext& ctx, const Rim& rim, const Vec3& n) {
  double cmax = 0;  // largest |cos| between the normals = smallest plane/surface angle
  for (int32_t t : rim.triangles) cmax = std::max(cmax, std::abs(cut_face_normal(ctx, t).dot(n)));
  return std::acos(std::min(1.0, cmax)) * 180.0 / M_PI;
}

namespace {

// How far, in sphere radii, the piece of surface in a patch's hole may reach for the growth
// to go on over it (OutletParams::end_piece_iterations): at 1.25 thin_ridged finds 1,528 of
// its 1,630 ends, as at 1.5 (which loses one more stub), and 2 fewer at 1.15
// (docs/measurements.md).
constexpr double kEndPieceReach = 1.25;

// The vertices of the one piece of the surface outside the sphere (c, R) that the patch
// (triangles marked `patch_stamp` in ws.tmark) encloses and that lies wholly within `reach`
// of c: the surface outside the patch, flooded from the triangles next to it (`frontier`)
// over triangles not in it, falls into pieces. A piece with a vertex beyond `reach` is open
// (its flood stops there, and a later flood that meets its triangles is open too), and a
// piece with one outside vertex is a noise hole. Empty unless exactly one piece is closed.
// O(the closed pieces, and of each open one the part flooded before it reached beyond).
std::vector<int32_t> closed_piece_beyond(const TipContext& ctx, Workspace& ws,
                                         const std::vector<int32_t>& frontier, uint32_t patch_stamp,
                                         const Vec3& c, double R, double reach) {
  const TriMesh& m = *ctx.mesh;
  const Topology& topo = *ctx.topo;
  const double R2 = R * R, reach2 = reach * reach;
  const uint32_t now = ws.next();   // the triangles of the flood under way; outside vertices
  const uint32_t done = ws.next();  // the triangles of the floods before it
  std::vector<int32_t> found, piece, verts;
  int closed = 0;
  for (int32_t t0 : frontier) {
    if (ws.tmark2[t0] == now || ws.tmark2[t0] == done || ws.tmark[t0] == patch_stamp) continue;
    piece.assign(1, t0);
    ws.tmark2[t0] = now;
    verts.clear();
    bool open = false;
    for (size_t q = 0; q < piece.size() && !open; ++q) {
      const int32_t t = piece[q];
      for (int32_t v : m.triangles[t]) {
        const double d2 = (m.points[v] - c).squaredNorm();
        if (d2 > reach2) open = true;
        if (d2 >= R2 && ws.vmark2[v] != now) ws.vmark2[v] = now, verts.push_back(v);
      }
      for (int k = 0; k < 3 && !open; ++k) {
        const int32_t o = topo.opposite[3 * t + k];
        if (o < 0) continue;
        const int32_t n = he_face(o);
        if (ws.tmark[n] == patch_stamp || ws.tmark2[n] == now) continue;
        if (ws.tmark2[n] == done) {
          open = true;  // an earlier flood's piece, open (a closed one is whole)
        } else {
          ws.tmark2[n] = now;
          piece.push_back(n);
        }
      }
    }
    for (int32_t t : piece) ws.tmark2[t] = done;
    if (open || verts.size() < 2) continue;
    if (++closed > 1) return {};
    found = verts;
  }
  return found;
}

// The growth of one seed from the vertices `verts` of its first patch.
GrowResult grow_from(const TipContext& ctx, Workspace& ws, int32_t seed, const OutletParams& params,
                     std::vector<int32_t> verts) {
  const TriMesh& m = *ctx.mesh;
  GrowResult res;
  const int32_t comp = ctx.vertex_component[seed];
  const double max_radius = comp >= 0 ? ctx.component_diagonal[comp] : 0.0;
  // The sphere of each step contains the previous patch (R = growth_factor × its farthest
  // vertex from the new centre), so the patch is grown on from the previous frontier.
  PatchGrowth growth;
  ws.reserve_stamps(4 * params.max_iterations + 8);
  Vec3 prev_center = Vec3::Zero();
  bool have_prev = false, disc_before = false, stalled = false;
  double prev_radius = 0;
  // The last state that met every criterion but the steady radius: a short stub reaches
  // its junction before the radius settles, and that state is its tip.
  GrowResult last_good;
  bool have_good = false;
  bool grown_over_piece = false;  // then only a steady state is a tip
  auto fallback = [&](const char* why) {
    if (have_good && params.accept_unsteady_before_junction && !grown_over_piece) {
      last_good.accepted = true;
      last_good.unsteady = true;
      last_good.reason = std::string("accepted before ") + why + " (radius not yet steady)";
      return std::move(last_good);
    }
    res.reason = why;
    return std::move(res);
  };
  for (int it = 0; it < params.max_iterations; ++it) {
    Vec3 c;
    if (!average_icc(m, ctx.curv, ctx.icc, verts, have_prev ? &prev_center : nullptr, &c)) {
      res.reason = "no visible interior centre";
      return res;
    }
    double rmax = 0;
    for (int32_t v : verts) rmax = std::max(rmax, (m.points[v] - c).squaredNorm());
    double R = params.growth_factor * std::sqrt(rmax);
    // A stalled growth (steady radius, not accepted: the AICC follows the patch outwards
    // on a lumpy end) is enlarged by growth_factor from its last radius.
    if (params.grow_when_stalled && stalled) R = std::max(R, params.growth_factor * prev_radius);
    if (!(R < max_radius)) return fallback("sphere outgrew the component");
    extract_sphere_patch(ctx, ws, seed, c, R, res.patch, growth);
    res.iterations = it + 1;
    res.center = c;
    res.radius = R;
    const int64_t chi = res.patch.euler + res.patch.noise_holes;
    res.chi = chi;
    // A disc with one hole whose piece outside the sphere closes within kEndPieceReach of
    // it: the far side of a blunt end (a thin vessel's last voxel layer) left out of a small
    // sphere centred below it. The next sphere holds that piece too. Only the first
    // end_piece_iterations spheres: a larger one may hold a junction, and the hole be a
    // sibling stub's cap. Such a growth ends only in a steady state, not at the last disc
    // before a junction (a branch's end next to an aneurysm's dome grew on over the dome).
    if (chi == 0 && it < params.end_piece_iterations && !res.patch.triangles.empty()) {
      std::vector<int32_t> piece =
          closed_piece_beyond(ctx, ws, growth.frontier, growth.stamp, c, R, kEndPieceReach * R);
      if (!piece.empty()) {
        grown_over_piece = true;
        verts = res.patch.vertices;
        verts.insert(verts.end(), piece.begin(), piece.end());
        prev_center = c;
        prev_radius = R;
        have_prev = true;
        stalled = false;
        continue;
      }
    }
    if (res.patch.triangles.empty() || chi != 1)
      return fallback(chi < 0 ? "junction (chi < 0)"
                              : (chi == 0 ? "tube segment (chi = 0)" : "not a disc"));
    Vec3 n;
    double planarity = 1;
    const bool has_rim = rim_plane(res.patch.rim, &n, &planarity);
    const bool planar = has_rim && planarity <= params.planarity_max;
    const double angle = planar ? min_plane_surface_angle_deg(ctx, res.patch.rim, n) : 0.0;
    const bool orthogonal = planar && angle >= params.orthogonality_deg;
    // A steady state needs the stricter angle: where an end swells (a bulb, a ridged thin
    // vessel's rounded end) the radius can settle while the plane still leans.
    const bool orthogonal_steady =
        orthogonal && angle >= std::max(params.orthogonality_deg, params.steady_orthogonality_deg);
    const bool steady = have_prev && std::abs(R - prev_radius) <= params.radius_steady_tol * R;
    if (orthogonal_steady && steady && disc_before) {
      res.accepted = true;
      return res;
    }
    stalled = steady;  // and not accepted
    if (planar && orthogonal && (disc_before || params.accept_first_disc) &&
        params.accept_unsteady_before_junction) {
      last_good = res;
      have_good = true;
    }
    disc_before = true;
    prev_center = c;
    prev_radius = R;
    have_prev = true;
    verts = res.patch.vertices;
  }
  return fallback("no steady state");
}

// The seed's 2-ring, the seed first and then its 1-ring (`ring1` vertices in all).
std::vector<int32_t> two_ring(const TipContext& ctx, Workspace& ws, int32_t seed, size_t* ring1) {
  const TriMesh& m = *ctx.mesh;
  std::vector<int32_t> verts;
  const uint32_t s = ws.next();
  verts.push_back(seed);
  ws.vmark[seed] = s;
  for (size_t ring = 0, from = 0; ring < 2; ++ring) {
    const size_t end = verts.size();
    for (size_t i = from; i < end; ++i)
      for_each_outgoing(m, *ctx.topo, verts[i], [&](int32_t h) {
        const int32_t w = he_target(m, h);
        if (ws.vmark[w] != s) ws.vmark[w] = s, verts.push_back(w);
      });
    from = end;
    if (ring == 0) *ring1 = verts.size();
  }
  return verts;
}

// A decimated end: triangles that run from the cap down its tube put the 2-ring a vessel's
// length away, and the first sphere already holds the junction. The smaller start is the
// 1-ring and the part of the 2-ring within coarse_start_irc interior radii of curvature;
// empty when the 2-ring stays within coarse_start_edges median edges (or nothing is left out).
std::vector<int32_t> coarse_start(const TipContext& ctx, int32_t seed, const OutletParams& params,
                                  const std::vector<int32_t>& verts, size_t ring1) {
  if (!(params.coarse_start_edges > 0)) return {};
  const TriMesh& m = *ctx.mesh;
  const Vec3& p = m.points[seed];
  double far2 = 0;
  for (int32_t v : verts) far2 = std::max(far2, (m.points[v] - p).squaredNorm());
  const double reach = params.coarse_start_edges * ctx.edge;
  if (!(far2 > reach * reach)) return {};
  const double lim = params.coarse_start_irc * ctx.icc.irc[seed], lim2 = lim * lim;
  std::vector<int32_t> near(verts.begin(), verts.begin() + ring1);
  for (size_t i = ring1; i < verts.size(); ++i)
    if ((m.points[verts[i]] - p).squaredNorm() <= lim2) near.push_back(verts[i]);
  if (near.size() == verts.size()) return {};
  return near;
}

}  // namespace

GrowResult grow_tip(const TipContext& ctx, Workspace& ws, int32_t seed,
                    const OutletParams& params) {
  size_t ring1 = 0;
  std::vector<int32_t> verts = two_ring(ctx, ws, seed, &ring1);
  GrowResult first = grow_from(ctx, ws, seed, params, verts);
  if (first.accepted) return first;
  std::vector<int32_t> near = coarse_start(ctx, seed, params, verts, ring1);
  if (near.empty()) return first;
  GrowResult second = grow_from(ctx, ws, seed, params, std::move(near));
  second.coarse_start = true;
  return second.accepted ? second : first;
}

GrowResult grow_tip_from_coarse_start(const TipContext& ctx, Workspace& ws, int32_t seed,
                                      const OutletParams& params) {
  size_t ring1 = 0;
  const std::vector<int32_t> verts = two_ring(ctx, ws, seed, &ring1);
  std::vector<int32_t> near = coarse_start(ctx, seed, params, verts, ring1);
  if (near.empty()) {
    GrowResult none;
    none.reason = "no smaller start";
    return none;
  }
  GrowResult g = grow_from(ctx, ws, seed, params, std::move(near));
  g.coarse_start = true;
  return g;
}

}  // namespace arbor
