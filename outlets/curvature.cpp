#include "outlets/curvature.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace arbor {
namespace {

int thread_count(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

// Orthonormal tangent pair for a unit normal.
void tangent_frame(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 a = std::abs(n.x()) < 0.6 ? Vec3::UnitX()
                                       : (std::abs(n.y()) < 0.6 ? Vec3::UnitY() : Vec3::UnitZ());
  t1 = a.cross(n).normalized();
  t2 = n.cross(t1);
}

// The 1-ring of every vertex in fan order (compressed rows): the targets of its
// outgoing half-edges and, at a border, the far vertex of the last fan triangle.
struct OneRings {
  std::vector<int32_t> offset, vertex;
};

// Unit area-weighted normal of vertex v, summed around its fan. Face normals are
// recomputed per fan (three cross products per triangle) rather than stored: a T-sized
// array costs more in first-touch page faults than it saves.
Vec3 fan_normal(const TriMesh& m, const Topology& topo, int32_t v) {
  Vec3 s = Vec3::Zero();
  for_each_outgoing(m, topo, v, [&](int32_t h) {
    const Tri& f = m.triangles[he_face(h)];
    const Vec3& a = m.points[f[0]];
    s += (m.points[f[1]] - a).cross(m.points[f[2]] - a);
  });
  const double len = s.norm();
  return len > 0 ? Vec3(s / len) : Vec3::Zero();
}

// The rows, and the area-weighted normals while each fan is in cache.
OneRings one_rings(const TriMesh& m, const Topology& topo, int threads,
                   std::vector<Vec3>& normals) {
  const int32_t nv = m.num_vertices();
  OneRings r;
  r.offset.assign(nv + 1, 0);
  normals.resize(nv);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int32_t v = 0; v < nv; ++v) {
    int32_t n = 0;
    for_each_outgoing(m, topo, v, [&](int32_t h) { n += 1 + (topo.opposite[he_prev(h)] < 0); });
    r.offset[v + 1] = n;
    normals[v] = fan_normal(m, topo, v);
  }
  for (int32_t v = 0; v < nv; ++v) r.offset[v + 1] += r.offset[v];
  r.vertex.resize(r.offset[nv]);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int32_t v = 0; v < nv; ++v) {
    int32_t k = r.offset[v];
    for_each_outgoing(m, topo, v, [&](int32_t h) {
      r.vertex[k++] = he_target(m, h);
      if (topo.opposite[he_prev(h)] < 0) r.vertex[k++] = he_target(m, he_next(h));
    });
  }
  return r;
}

// Collects rings around one vertex with a per-thread stamp array, no sets.
struct RingCollector {
  std::vector<uint32_t> stamp;
  uint32_t epoch = 0;
  std::vector<int32_t> ring;  // ring[0] is the centre vertex

  void begin(int32_t v) {
    if (++epoch == 0) {  // wrapped: clear
      std::fill(stamp.begin(), stamp.end(), 0u);
      epoch = 1;
    }
    ring.clear();
    add(v);
  }
  bool add(int32_t v) {
    if (stamp[v] == epoch) return false;
    stamp[v] = epoch;
    ring.push_back(v);
    return true;
  }
  // Adds all neighbours of ring[from..end); returns the old end.
  // Branch-free: whether a neighbour is new is close to a coin toss.
  size_t grow_full(const OneRings& r, size_t from) {
    const size_t end = ring.size();
    size_t n = end;
    for (size_t i = from; i < end; ++i) {
      const int32_t v = ring[i];
      const int32_t k0 = r.offset[v], k1 = r.offset[v + 1];
      if (ring.size() < n + (k1 - k0)) ring.resize(n + (k1 - k0) + 32);
      int32_t* out = ring.data();
      for (int32_t k = k0; k < k1; ++k) {
        const int32_t w = r.vertex[k];
        out[n] = w;
        n += stamp[w] != epoch;
        stamp[w] = epoch;
      }
    }
    ring.resize(n);
    return end;
  }
  // Half a ring: the third vertex of every triangle with an edge inside the set and a
  // vertex in ring[from..end).
  size_t grow_half(const TriMesh& m, const Topology& topo, size_t from) {
    const size_t end = ring.size();
    for (size_t i = from; i < end; ++i)
      for_each_outgoing(m, topo, ring[i], [&](int32_t h) {
        const int32_t a = he_target(m, h), b = he_target(m, he_next(h));
        const bool ia = stamp[a] == epoch, ib = stamp[b] == epoch;
        if (ia && !ib)
          add(b);
        else if (ib && !ia)
          add(a);
      });
    return end;
  }
};

struct Fit {
  bool quadratic = false;
  double a = 0, b = 0, c = 0, d = 0, e = 0;
  int points = 0;
};

// Solves the symmetric 5×5 system A x = r by LDLᵀ without pivoting. False when a pivot
// is not positive or below 1e-9 of the largest (rank-deficient: lower the degree).
bool solve5(double A[5][5], double r[5], double x[5]) {
  double L[5][5] = {}, D[5];
  double dmax = 0;
  for (int j = 0; j < 5; ++j) {
    double dj = A[j][j];
    for (int k = 0; k < j; ++k) dj -= L[j][k] * L[j][k] * D[k];
    if (!(dj > 0) || !(dj > 1e-9 * dmax)) return false;
    D[j] = dj;
    dmax = std::max(dmax, dj);
    for (int i = j + 1; i < 5; ++i) {
      double lij = A[i][j];
      for (int k = 0; k < j; ++k) lij -= L[i][k] * L[j][k] * D[k];
      L[i][j] = lij / dj;
    }
  }
  for (int j = 0; j < 5; ++j) {
    if (!(D[j] > 1e-9 * dmax)) return false;
  }
  double y[5];
  for (int i = 0; i < 5; ++i) {
    y[i] = r[i];
    for (int k = 0; k < i; ++k) y[i] -= L[i][k] * y[k];
  }
  for (int i = 4; i >= 0; --i) {
    x[i] = y[i] / D[i];
    for (int k = i + 1; k < 5; ++k) x[i] -= L[k][i] * x[k];
  }
  return true;
}

// Weighted least squares of h = a·u + b·v + c·u² + d·uv + e·v² in the frame (t1, t2, n0)
// over the offsets `dlt` (neighbour − centre) with weights max(0, wn_j·n0). One pass
// accumulates the weighted moments; the system is then scaled by the RMS tangential
// distance s (u, v → u/s, v/s) before it is solved, which keeps it well conditioned.
Fit fit_height(const std::vector<Vec3>& dlt, const std::vector<Vec3>& nrm, const Vec3& t1,
               const Vec3& t2, const Vec3& n0) {
  Fit f;
  const size_t n = dlt.size();
  if (n == 0) return f;
  double s2 = 0;
  double uu = 0, uv = 0, vv = 0, uuu = 0, uuv = 0, uvv = 0, vvv = 0;
  double u4 = 0, u3v = 0, u2v2 = 0, uv3 = 0, v4 = 0;
  double hu = 0, hv = 0, huu = 0, huv = 0, hvv = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3& d = dlt[i];
    const double u = d.dot(t1), v = d.dot(t2);
    s2 += u * u + v * v;
    const double w = nrm[i].dot(n0);
    if (!(w > 0)) continue;
    const double h = d.dot(n0);
    const double wu = w * u, wv = w * v, wuu = wu * u, wuv = wu * v, wvv = wv * v;
    uu += wuu, uv += wuv, vv += wvv;
    uuu += wuu * u, uuv += wuu * v, uvv += wuv * v, vvv += wvv * v;
    u4 += wuu * u * u, u3v += wuu * u * v, u2v2 += wuu * v * v, uv3 += wuv * v * v,
        v4 += wvv * v * v;
    const double wh = w * h;
    hu += wh * u, hv += wh * v, huu += wh * u * u, huv += wh * u * v, hvv += wh * v * v;
    ++f.points;
  }
  if (!(s2 > 0)) return f;
  const double s = std::sqrt(s2 / static_cast<double>(n)), i1 = 1.0 / s, i2 = i1 * i1;
  const double sc[5] = {i1, i1, i2, i2, i2};
  double A[5][5] = {{uu, uv, uuu, uuv, uvv},
                    {uv, vv, uuv, uvv, vvv},
                    {uuu, uuv, u4, u3v, u2v2},
                    {uuv, uvv, u3v, u2v2, uv3},
                    {uvv, vvv, u2v2, uv3, v4}};
  double r[5] = {hu, hv, huu, huv, hvv};
  for (int i = 0; i < 5; ++i) {
    r[i] *= sc[i] * i1;
    for (int j = 0; j < 5; ++j) A[i][j] *= sc[i] * sc[j];
  }
  double x[5];
  if (f.points >= 5 && solve5(A, r, x)) {
    // Unscale: h/s = x0·u/s + … + x2·(u/s)² + … ⇒ a = x0, c = x2/s.
    f.quadratic = true;
    f.a = x[0], f.b = x[1], f.c = x[2] * i1, f.d = x[3] * i1, f.e = x[4] * i1;
    return f;
  }
  const double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
  const double scale2 = A[0][0] * A[0][0] + A[1][1] * A[1][1] + 2 * A[0][1] * A[0][1];
  if (f.points >= 2 && std::abs(det) > 1e-12 * scale2) {
    f.a = (A[1][1] * r[0] - A[0][1] * r[1]) / det;
    f.b = (A[0][0] * r[1] - A[1][0] * r[0]) / det;
  }
  return f;
}

}  // namespace

std::vector<Vec3> area_weighted_normals(const TriMesh& mesh, const Topology& topo, int threads) {
  const int32_t nv = mesh.num_vertices();
  std::vector<Vec3> n(nv);
#pragma omp parallel for schedule(static) num_threads(thread_count(threads))
  for (int32_t v = 0; v < nv; ++v) n[v] = fan_normal(mesh, topo, v);
  return n;
}

Curvatures compute_curvatures(const TriMesh& mesh, const Topology& topo, int threads,
                              bool with_directions) {
  const int32_t nv = mesh.num_vertices();
  const int nt = thread_count(threads);
  std::vector<Vec3> wn;  // area-weighted normals, from the same fan walk as the rows
  const OneRings rings = one_rings(mesh, topo, nt, wn);
  Curvatures c;
  // Filled by the parallel loop (first touch there, no zero-fill pass).
  c.normals.resize(nv);
  c.k1.resize(nv);
  c.k2.resize(nv);
  if (with_directions) {
    c.d1.resize(nv);
    c.d2.resize(nv);
  }
#pragma omp parallel num_threads(nt)
  {
    RingCollector rc;
    rc.stamp.assign(nv, 0u);
    rc.ring.reserve(64);
    std::vector<Vec3> dlt, nrm;  // ring offsets from the centre and their normals
    dlt.reserve(64);
    nrm.reserve(64);
#pragma omp for schedule(dynamic, 4096)
    for (int32_t v = 0; v < nv; ++v) {
      if (topo.vertex_out[v] < 0 || wn[v].squaredNorm() == 0) {
        c.normals[v] = Vec3::Zero();
        if (with_directions) c.d1[v] = c.d2[v] = Vec3::Zero();
        c.k1[v] = c.k2[v] = 0.0;
        continue;
      }
      rc.begin(v);
      size_t from = 0;
      from = rc.grow_full(rings, from);  // 1-ring
      from = rc.grow_full(rings, from);  // 2-ring
      // Too few points: grow by half a ring at a time (a few times at most).
      for (int g = 0; g < 4 && rc.ring.size() < 9; ++g) from = rc.grow_half(mesh, topo, from);
      const Vec3& p0 = mesh.points[v];
      size_t gathered = 1;
      auto gather = [&] {  // offsets and normals of the ring points not yet gathered
        for (; gathered < rc.ring.size(); ++gathered) {
          const int32_t j = rc.ring[gathered];
          dlt.push_back(mesh.points[j] - p0);
          nrm.push_back(wn[j]);
        }
      };
      dlt.clear();
      nrm.clear();
      gather();
      Vec3 n0 = wn[v], t1 = Vec3::UnitX(), t2 = Vec3::UnitY();
      Fit f;
      for (int pass = 0; pass < 2; ++pass) {
        tangent_frame(n0, t1, t2);
        f = fit_height(dlt, nrm, t1, t2, n0);
        for (int g = 0; g < 3 && !f.quadratic; ++g) {  // rank-deficient: more points
          from = rc.grow_half(mesh, topo, from);
          gather();
          f = fit_height(dlt, nrm, t1, t2, n0);
        }
        // Refit in the frame of the refined normal only when the frame was tilted by
        // more than about 2°: below that the change is far under the fit's own error.
        if (pass == 1 || f.a * f.a + f.b * f.b < 1e-3) break;
        n0 = (n0 - f.a * t1 - f.b * t2).normalized();
      }
      // The normal from the gradient of the last fit.
      const Vec3 nn = (n0 - f.a * t1 - f.b * t2).normalized();
      c.normals[v] = nn;
      if (!f.quadratic) {
        c.k1[v] = c.k2[v] = 0.0;
        if (with_directions) c.d1[v] = t1, c.d2[v] = t2;
        continue;
      }
      // First and second fundamental forms of the graph h(u, v) at the origin.
      const double E = 1 + f.a * f.a, F = f.a * f.b, G = 1 + f.b * f.b;
      const double q = 1.0 / std::sqrt(1 + f.a * f.a + f.b * f.b);
      const double L = 2 * f.c * q, M = f.d * q, N = 2 * f.e * q;
      const double det1 = E * G - F * F;
      const double H = (L * G + N * E - 2 * M * F) / (2 * det1);
      const double K = (L * N - M * M) / det1;
      const double disc = std::sqrt(std::max(0.0, H * H - K));
      const double ka = H - disc, kb = H + disc;
      c.k1[v] = ka, c.k2[v] = kb;
      if (!with_directions) continue;
      // Eigenvector of (II − κ I) x = 0 for κ = ka, in parameter coordinates.
      const Eigen::Vector2d x1(M - ka * F, -(L - ka * E)), x2(N - ka * G, -(M - ka * F));
      Eigen::Vector2d x = x1.squaredNorm() >= x2.squaredNorm() ? x1 : x2;
      Vec3 d1;
      if (x.squaredNorm() < 1e-24 * (L * L + N * N + M * M + 1e-300)) {
        d1 = t1;  // umbilic: any tangent direction
      } else {
        d1 = x(0) * (t1 + f.a * n0) + x(1) * (t2 + f.b * n0);
      }
      d1 -= d1.dot(nn) * nn;
      if (d1.squaredNorm() < 1e-30) d1 = t1 - t1.dot(nn) * nn;
      d1.normalize();
      c.d1[v] = d1;
      c.d2[v] = nn.cross(d1);
    }
  }
  return c;
}

}  // namespace arbor
