#include "surface/smooth.h"

#include <vtkPoints.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "core/errors.h"
#include "core/log.h"
#include "surface/undo_crossings.h"
#include "surface/vtk_convert.h"

namespace arbor {

SmoothingMethod parse_smoothing_method(const std::string& name) {
  if (name == "volume_conserving") return SmoothingMethod::volume_conserving;
  if (name == "windowed_sinc") return SmoothingMethod::windowed_sinc;
  if (name == "none") return SmoothingMethod::none;
  throw InvalidInput("smoothing method: \"" + name +
                     "\" is not one of volume_conserving, windowed_sinc, none");
}

std::string smoothing_method_name(SmoothingMethod m) {
  switch (m) {
    case SmoothingMethod::volume_conserving:
      return "volume_conserving";
    case SmoothingMethod::windowed_sinc:
      return "windowed_sinc";
    case SmoothingMethod::none:
      return "none";
  }
  return "none";
}

namespace {

// A stride coprime with n near n·0.618 (golden ratio): i → (i·stride + offset) mod n is a
// fixed permutation that scatters neighbours far apart.
int64_t scramble_stride(int64_t n) {
  if (n <= 2) return 1;
  int64_t s = std::max<int64_t>(1, static_cast<int64_t>(0.6180339887 * n));
  while (std::gcd(s, n) != 1) ++s;
  return s;
}

constexpr double kMinQuality = 0.05;  // 2·area/(longest edge)²; equilateral is 0.866

// Squared quality (2·area/(longest edge)²)² without square roots.
double quality2(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n2) {
  const double l = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return l > 0 ? n2.squaredNorm() / (l * l) : 0.0;
}

}  // namespace

SmoothReport volume_conserving_smooth(TriMesh& mesh, const Topology& topo, int iterations,
                                      double relaxation) {
  if (!(relaxation > 0 && relaxation <= 1))
    throw InvalidInput("smoothing: relaxation " + std::to_string(relaxation) + " is not in (0, 1]");
  if (iterations < 0)
    throw InvalidInput("smoothing: iterations " + std::to_string(iterations) + " is negative");
  SmoothReport rep;
  const int32_t nv = mesh.num_vertices();
  const int32_t nh = 3 * mesh.num_triangles();

  // Border vertices stay fixed: their fans are open, so no local volume is defined.
  std::vector<char> fixed(nv, 0);
  for (int32_t h = 0; h < nh; ++h)
    if (topo.opposite[h] < 0) fixed[he_origin(mesh, h)] = fixed[he_target(mesh, h)] = 1;
  for (int32_t v = 0; v < nv; ++v)
    if (topo.vertex_out[v] < 0) fixed[v] = 1;

  // 1-rings in counter-clockwise order (CSR): fan triangles are (v, r_i, r_i+1).
  std::vector<int32_t> ring_start(nv + 1, 0), ring;
  ring.reserve(nh);
  for (int32_t v = 0; v < nv; ++v) {
    if (!fixed[v])
      for_each_outgoing(mesh, topo, v, [&](int32_t h) { ring.push_back(he_target(mesh, h)); });
    ring_start[v + 1] = static_cast<int32_t>(ring.size());
  }

  // Interior edges, in half-edge (memory) order.
  std::vector<int32_t> edge_a, edge_b;
  edge_a.reserve(nh / 2), edge_b.reserve(nh / 2);
  for (int32_t h = 0; h < nh; ++h) {
    const int32_t o = topo.opposite[h];
    if (o < h) continue;  // border (−1) or seen from the other side
    const int32_t a = he_origin(mesh, h), b = he_target(mesh, h);
    if (fixed[a] || fixed[b]) continue;
    edge_a.push_back(a), edge_b.push_back(b);
  }
  const int64_t ne = static_cast<int64_t>(edge_a.size());
  rep.edges = ne;
  if (ne == 0 || iterations == 0) return rep;

  // Scrambled but fixed visiting order: blocks of kBlock consecutive edges (spatially
  // close, so the working set stays in cache) in a strided order, and a strided order
  // inside each block.
  constexpr int64_t kBlock = 256;
  const int64_t nblocks = (ne + kBlock - 1) / kBlock;
  std::vector<int32_t> order(ne);
  {
    const int64_t bs = scramble_stride(nblocks);
    int64_t w = 0;
    for (int64_t i = 0; i < nblocks; ++i) {
      const int64_t blk = (i * bs) % nblocks;
      const int64_t first = blk * kBlock, m = std::min(kBlock, ne - first);
      const int64_t s = scramble_stride(m);
      for (int64_t j = 0; j < m; ++j) order[w++] = static_cast<int32_t>(first + (j * s + 7) % m);
    }
  }

  std::vector<Vec3>& P = mesh.points;
  // Local copy of the neighbourhood of one edge: slot 0 = a, slot 1 = b, then the other
  // ring vertices; positions relative to the old a (round-off stays local).
  constexpr int kMaxRing = 64;
  std::vector<int32_t> sid(2 * kMaxRing + 2), sa(kMaxRing), sb(kMaxRing);
  std::vector<Vec3> X(2 * kMaxRing + 2), Y(2 * kMaxRing + 2);
  std::vector<std::array<int, 3>> tri(2 * kMaxRing);
  std::vector<double> weight(2 * kMaxRing);
  std::vector<Vec3> n_old(2 * kMaxRing);

  for (int it = 0; it < iterations; ++it) {
    for (int64_t oi = 0; oi < ne; ++oi) {
      const int32_t e = order[oi];
      const int32_t a = edge_a[e], b = edge_b[e];
      const int32_t *ra = ring.data() + ring_start[a], *rb = ring.data() + ring_start[b];
      const int32_t ka = ring_start[a + 1] - ring_start[a];
      const int32_t kb = ring_start[b + 1] - ring_start[b];
      if (ka < 3 || kb < 3 || ka > kMaxRing || kb > kMaxRing) continue;

      const Vec3 o = P[a];
      int ns = 2;
      sid[0] = a, sid[1] = b;
      X[0].setZero();
      X[1] = P[b] - o;
      for (int32_t i = 0; i < ka; ++i) {
        const int32_t v = ra[i];
        if (v == b) {
          sa[i] = 1;
          continue;
        }
        sid[ns] = v, X[ns] = P[v] - o, sa[i] = ns++;
      }
      const int ns_a = ns;
      for (int32_t i = 0; i < kb; ++i) {
        const int32_t v = rb[i];
        if (v == a) {
          sb[i] = 0;
          continue;
        }
        int slot = -1;
        // Only the two vertices opposite the edge are in both rings.
        if (rb[(i + 1) % kb] == a || rb[(i + kb - 1) % kb] == a)
          for (int j = 2; j < ns_a; ++j)
            if (sid[j] == v) slot = j;
        if (slot < 0) sid[ns] = v, X[ns] = P[v] - o, slot = ns++;
        sb[i] = slot;
      }
      // The neighbourhood: fan(a), plus the triangles of fan(b) not containing a. The
      // weight counts the moving vertices of each triangle (the two edge triangles: 2).
      int nt = 0;
      for (int32_t i = 0; i < ka; ++i) {
        const int s1 = sa[i], s2 = sa[(i + 1) % ka];
        tri[nt] = {0, s1, s2};
        weight[nt++] = (s1 == 1 || s2 == 1) ? 2.0 : 1.0;
      }
      for (int32_t i = 0; i < kb; ++i) {
        const int s1 = sb[i], s2 = sb[(i + 1) % kb];
        if (s1 == 0 || s2 == 0) continue;
        tri[nt] = {1, s1, s2};
        weight[nt++] = 1.0;
      }

      // Predictor: each end vertex towards its umbrella (1-ring mean) position.
      Vec3 la = Vec3::Zero(), lb = Vec3::Zero();
      for (int32_t i = 0; i < ka; ++i) la += X[sa[i]];
      for (int32_t i = 0; i < kb; ++i) lb += X[sb[i]];
      la /= ka, lb /= kb;
      const Vec3 qa = relaxation * la, qb = X[1] + relaxation * (lb - X[1]);

      // Volume change of the neighbourhood (its rim is fixed, so it is the change of the
      // whole enclosed volume), ×6, and the combined area vector 2(A_a + A_b) at the
      // predicted positions.
      // Y: the neighbourhood with a, b (slots 0, 1) at their predicted, later final, places.
      for (int j = 2; j < ns; ++j) Y[j] = X[j];
      Y[0] = qa, Y[1] = qb;
      double dv6 = 0;
      Vec3 area2 = Vec3::Zero();
      for (int t = 0; t < nt; ++t) {
        const auto& f = tri[t];
        const Vec3 &x0 = X[f[0]], &x1 = X[f[1]], &x2 = X[f[2]];
        const Vec3 &y0 = Y[f[0]], &y1 = Y[f[1]], &y2 = Y[f[2]];
        n_old[t] = (x1 - x0).cross(x2 - x0);
        // The old volume of a fan(a) triangle is 0: a is the origin.
        dv6 += y0.dot(y1.cross(y2));
        if (f[0] != 0) dv6 -= x0.dot(x1.cross(x2));
        area2 += weight[t] * (y1 - y0).cross(y2 - y0);
      }
      const double an = area2.norm();  // = 2|A|
      if (!(an > 0)) continue;
      // V(s) = V_pred + s·|A|/3 = V_pred + s·an/6 exactly, so dv6/6 + s·an/6 = 0.
      const Vec3 shift = (-dv6 / an) * (area2 / an);
      Y[0] = qa + shift, Y[1] = qb + shift;

      // Undo a move that flips or nearly degenerates a triangle.
      bool ok = true;
      for (int t = 0; t < nt && ok; ++t) {
        const auto& f = tri[t];
        const Vec3 &y0 = Y[f[0]], &y1 = Y[f[1]], &y2 = Y[f[2]];
        const Vec3 n_new = (y1 - y0).cross(y2 - y0);
        if (!(n_new.dot(n_old[t]) > 0))
          ok = false;
        else if (quality2(y0, y1, y2, n_new) < kMinQuality * kMinQuality &&
                 quality2(y0, y1, y2, n_new) < quality2(X[f[0]], X[f[1]], X[f[2]], n_old[t]))
          ok = false;
      }
      if (!ok) {
        ++rep.undone;
        continue;
      }
      P[a] = o + Y[0], P[b] = o + Y[1];
      ++rep.moves;
    }
  }
  return rep;
}

SmoothSummary smooth_surface(TriMesh& mesh, const SmoothParams& p) {
  if (p.iterations < 0)
    throw InvalidInput("smoothing: iterations " + std::to_string(p.iterations) + " is negative");
  if (!(p.relaxation > 0 && p.relaxation <= 1))
    throw InvalidInput("smoothing: relaxation " + std::to_string(p.relaxation) +
                       " is not in (0, 1]");
  if (!(p.passband > 0 && p.passband <= 2))
    throw InvalidInput("smoothing: passband " + std::to_string(p.passband) + " is not in (0, 2]");
  SmoothSummary out;
  if (p.method == SmoothingMethod::none || p.iterations == 0) return out;
  validate_mesh(mesh, "smoothing");
  StageLog log("smoothing (" + smoothing_method_name(p.method) + ")");
  const Topology topo = build_topology(mesh);
  const std::vector<Vec3> before = mesh.points;
  std::string detail;
  if (p.method == SmoothingMethod::volume_conserving) {
    out.moves = volume_conserving_smooth(mesh, topo, p.iterations, p.relaxation);
    detail = std::to_string(p.iterations) + " sweeps over " + std::to_string(out.moves.edges) +
             " edges, " + std::to_string(out.moves.undone) + " moves undone";
  } else {
    windowed_sinc_smooth(mesh, p);
    detail = std::to_string(p.iterations) + " iterations, pass band " + std::to_string(p.passband);
  }
  if (p.undo_crossings) {
    out.crossings = undo_crossings(mesh, topo, before, "smoothed surface");
    if (out.crossings.crossings > 0)
      detail += "; " + std::to_string(out.crossings.crossings) +
                " crossing triangle pairs undone by restoring " +
                std::to_string(out.crossings.vertices_restored) + " vertices";
  }
  log.finish(detail);
  return out;
}

void windowed_sinc_smooth(TriMesh& mesh, const SmoothParams& p) {
  vtkSmartPointer<vtkPolyData> poly = to_vtk(mesh);
  auto f = vtkSmartPointer<vtkWindowedSincPolyDataFilter>::New();
  auto obs = vtkSmartPointer<VtkErrorObserver>::New();
  obs->watch(f);
  f->SetInputData(poly);
  f->SetNumberOfIterations(p.iterations);
  f->SetPassBand(p.passband);
  f->NormalizeCoordinatesOn();
  f->BoundarySmoothingOff();
  f->FeatureEdgeSmoothingOff();
  f->NonManifoldSmoothingOn();
  f->Update();
  if (obs->failed()) throw StageError("smoothing (windowed_sinc): " + obs->message());
  vtkPoints* pts = f->GetOutput()->GetPoints();
  if (pts == nullptr || pts->GetNumberOfPoints() != mesh.num_vertices())
    throw StageError("smoothing (windowed_sinc): the filter changed the number of points");
  for (int32_t i = 0; i < mesh.num_vertices(); ++i) {
    double x[3];
    pts->GetPoint(i, x);
    mesh.points[i] = Vec3(x[0], x[1], x[2]);
  }
}

}  // namespace arbor
