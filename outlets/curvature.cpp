#include "outlets/curvature.h"

#include <omp.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace arbor {
namespace {

int thread_count(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

// Orthonormal tangent pair for a unit normal.
void tangent_frame(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 a = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : (std::abs(n.y()) < 0.6 ? Vec3::UnitY() : Vec3::UnitZ());
  t1 = a.cross(n).normalized();
  t2 = n.cross(t1);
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
  size_t grow_full(const TriMesh& m, const Topology& topo, size_t from) {
    const size_t end = ring.size();
    for (size_t i = from; i < end; ++i)
      for_each_outgoing(m, topo, ring[i], [&](int32_t h) {
        add(he_target(m, h));
        // On a border the last fan triangle's far vertex is only reached this way.
        if (topo.opposite[he_prev(h)] < 0) add(he_target(m, he_next(h)));
      });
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
        if (ia && !ib) add(b);
        else if (ib && !ia) add(a);
      });
    return end;
  }
};

struct Fit {
  bool quadratic = false;
  double a = 0, b = 0, c = 0, d = 0, e = 0;
  int points = 0;
};

// Weighted least squares in the frame (t1, t2, n0) at p0 over ring[1..].
Fit fit_height(const TriMesh& m, const std::vector<Vec3>& wn, const std::vector<int32_t>& ring,
               const Vec3& p0, const Vec3& t1, const Vec3& t2, const Vec3& n0) {
  Fit f;
  double s2 = 0;
  int cnt = 0;
  for (size_t i = 1; i < ring.size(); ++i) {
    const Vec3 dlt = m.points[ring[i]] - p0;
    s2 += dlt.dot(t1) * dlt.dot(t1) + dlt.dot(t2) * dlt.dot(t2);
    ++cnt;
  }
  if (cnt == 0 || s2 <= 0) return f;
  const double s = std::sqrt(s2 / cnt), inv = 1.0 / s;
  // Normal equations accumulated by hand (upper triangle): Eigen's generic rank update
  // costs several times more for a 5×5 matrix.
  double S[15] = {0}, r[5] = {0};
  for (size_t i = 1; i < ring.size(); ++i) {
    const int32_t j = ring[i];
    const double w = std::max(0.0, wn[j].dot(n0));
    if (w <= 0) continue;
    const Vec3 dlt = m.points[j] - p0;
    const double u = dlt.dot(t1) * inv, v = dlt.dot(t2) * inv, h = dlt.dot(n0) * inv;
    const double phi[5] = {u, v, u * u, u * v, v * v};
    int k = 0;
    for (int a = 0; a < 5; ++a) {
      const double wa = w * phi[a];
      r[a] += wa * h;
      for (int b = a; b < 5; ++b) S[k++] += wa * phi[b];
    }
    ++f.points;
  }
  Eigen::Matrix<double, 5, 5> A;
  Eigen::Matrix<double, 5, 1> rhs;
  for (int a = 0, k = 0; a < 5; ++a) {
    rhs(a) = r[a];
    for (int b = a; b < 5; ++b, ++k) A(a, b) = A(b, a) = S[k];
  }
  Eigen::Matrix2d A2;
  Eigen::Vector2d r2;
  if (f.points >= 5) {
    Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(A);
    const auto D = ldlt.vectorD();
    const double dmax = D.cwiseAbs().maxCoeff(), dmin = D.minCoeff();
    if (ldlt.info() == Eigen::Success && dmax > 0 && dmin > 1e-9 * dmax) {
      const Eigen::Matrix<double, 5, 1> x = ldlt.solve(rhs);
      // Unscale: h/s = a·u/s + ... ⇒ a = x0, c = x2/s.
      f.quadratic = true;
      f.a = x(0), f.b = x(1), f.c = x(2) * inv, f.d = x(3) * inv, f.e = x(4) * inv;
      return f;
    }
  }
  A2 = A.topLeftCorner<2, 2>();
  r2 = rhs.head<2>();
  const double det = A2.determinant();
  if (f.points >= 2 && std::abs(det) > 1e-12 * A2.squaredNorm()) {
    const Eigen::Vector2d x = A2.inverse() * r2;
    f.a = x(0), f.b = x(1);
  }
  return f;
}

}  // namespace

std::vector<Vec3> area_weighted_normals(const TriMesh& mesh, const Topology& topo, int threads) {
  const int32_t nv = mesh.num_vertices();
  // Face normals are recomputed per fan (three cross products per triangle) rather than
  // stored: a T-sized array costs more in first-touch page faults than it saves.
  auto fn = [&](int32_t t) {
    const Tri& f = mesh.triangles[t];
    const Vec3& a = mesh.points[f[0]];
    return Vec3((mesh.points[f[1]] - a).cross(mesh.points[f[2]] - a));
  };
  std::vector<Vec3> n(nv);
#pragma omp parallel for schedule(static) num_threads(thread_count(threads))
  for (int32_t v = 0; v < nv; ++v) {
    Vec3 s = Vec3::Zero();
    for_each_outgoing(mesh, topo, v, [&](int32_t h) { s += fn(he_face(h)); });
    const double len = s.norm();
    n[v] = len > 0 ? Vec3(s / len) : Vec3::Zero();
  }
  return n;
}

Curvatures compute_curvatures(const TriMesh& mesh, const Topology& topo, int threads) {
  const int32_t nv = mesh.num_vertices();
  const std::vector<Vec3> wn = area_weighted_normals(mesh, topo, threads);
  Curvatures c;
  // Filled by the parallel loop (first touch there, no zero-fill pass).
  c.normals.resize(nv);
  c.k1.resize(nv);
  c.k2.resize(nv);
  c.d1.resize(nv);
  c.d2.resize(nv);
  const int nt = thread_count(threads);
#pragma omp parallel num_threads(nt)
  {
    RingCollector rc;
    rc.stamp.assign(nv, 0u);
    rc.ring.reserve(64);
#pragma omp for schedule(dynamic, 4096)
    for (int32_t v = 0; v < nv; ++v) {
      if (topo.vertex_out[v] < 0 || wn[v].squaredNorm() == 0) {
        c.normals[v] = c.d1[v] = c.d2[v] = Vec3::Zero();
        c.k1[v] = c.k2[v] = 0.0;
        continue;
      }
      rc.begin(v);
      size_t from = 0;
      from = rc.grow_full(mesh, topo, from);  // 1-ring
      from = rc.grow_full(mesh, topo, from);  // 2-ring
      // Too few points: grow by half a ring at a time (a few times at most).
      for (int g = 0; g < 4 && rc.ring.size() < 9; ++g) from = rc.grow_half(mesh, topo, from);
      const Vec3& p0 = mesh.points[v];
      Vec3 n0 = wn[v], t1 = Vec3::UnitX(), t2 = Vec3::UnitY();
      Fit f;
      for (int pass = 0; pass < 2; ++pass) {
        tangent_frame(n0, t1, t2);
        f = fit_height(mesh, wn, rc.ring, p0, t1, t2, n0);
        for (int g = 0; g < 3 && !f.quadratic; ++g) {  // rank-deficient: more points
          from = rc.grow_half(mesh, topo, from);
          f = fit_height(mesh, wn, rc.ring, p0, t1, t2, n0);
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
        c.d1[v] = t1, c.d2[v] = t2;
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
