#include "core/volume_smooth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "core/errors.h"

namespace arbor {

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
constexpr int kMaxRing = 64;          // edges at a vertex of higher valence are skipped
// Edges per chunk: the unit of parallel work. A constant, so the chunks, their colours
// and hence the result do not depend on the number of threads.
constexpr int64_t kChunk = 1024;

// Squared quality (2·area/(longest edge)²)² without square roots.
double quality2(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n2) {
  const double l = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return l > 0 ? n2.squaredNorm() / (l * l) : 0.0;
}

// Per-thread work space for one edge move: the local copy of the edge's neighbourhood.
struct EdgeScratch {
  std::array<int32_t, 2 * kMaxRing + 2> sid;
  std::array<int32_t, kMaxRing> sa, sb;
  std::array<Vec3, 2 * kMaxRing + 2> X, Y;
  std::array<std::array<int, 3>, 2 * kMaxRing> tri;
  std::array<double, 2 * kMaxRing> weight;
  std::array<Vec3, 2 * kMaxRing> n_old;
};

enum class Move { skipped, moved, undone };

// One predictor–corrector move of the edge (a, b) (see volume_conserving_smooth). Reads
// the positions of a, b and their 1-rings, writes those of a and b only.
Move move_edge(std::vector<Vec3>& P, const int32_t* ring, const int32_t* ring_start, int32_t a,
               int32_t b, double relaxation, EdgeScratch& w) {
  const int32_t *ra = ring + ring_start[a], *rb = ring + ring_start[b];
  const int32_t ka = ring_start[a + 1] - ring_start[a];
  const int32_t kb = ring_start[b + 1] - ring_start[b];
  if (ka < 3 || kb < 3 || ka > kMaxRing || kb > kMaxRing) return Move::skipped;
  auto& sid = w.sid;
  auto &sa = w.sa, &sb = w.sb;
  auto &X = w.X, &Y = w.Y;

  // Local copy of the neighbourhood: slot 0 = a, slot 1 = b, then the other ring
  // vertices; positions relative to the old a (round-off stays local).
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
    w.tri[nt] = {0, s1, s2};
    w.weight[nt++] = (s1 == 1 || s2 == 1) ? 2.0 : 1.0;
  }
  for (int32_t i = 0; i < kb; ++i) {
    const int s1 = sb[i], s2 = sb[(i + 1) % kb];
    if (s1 == 0 || s2 == 0) continue;
    w.tri[nt] = {1, s1, s2};
    w.weight[nt++] = 1.0;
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
    const auto& f = w.tri[t];
    const Vec3 &x0 = X[f[0]], &x1 = X[f[1]], &x2 = X[f[2]];
    const Vec3 &y0 = Y[f[0]], &y1 = Y[f[1]], &y2 = Y[f[2]];
    w.n_old[t] = (x1 - x0).cross(x2 - x0);
    // The old volume of a fan(a) triangle is 0: a is the origin.
    dv6 += y0.dot(y1.cross(y2));
    if (f[0] != 0) dv6 -= x0.dot(x1.cross(x2));
    area2 += w.weight[t] * (y1 - y0).cross(y2 - y0);
  }
  const double an = area2.norm();  // = 2|A|
  if (!(an > 0)) return Move::skipped;
  // V(s) = V_pred + s·|A|/3 = V_pred + s·an/6 exactly, so dv6/6 + s·an/6 = 0.
  const Vec3 shift = (-dv6 / an) * (area2 / an);
  Y[0] = qa + shift, Y[1] = qb + shift;

  // Undo a move that flips or nearly degenerates a triangle.
  for (int t = 0; t < nt; ++t) {
    const auto& f = w.tri[t];
    const Vec3 &y0 = Y[f[0]], &y1 = Y[f[1]], &y2 = Y[f[2]];
    const Vec3 n_new = (y1 - y0).cross(y2 - y0);
    if (!(n_new.dot(w.n_old[t]) > 0)) return Move::undone;
    if (quality2(y0, y1, y2, n_new) < kMinQuality * kMinQuality &&
        quality2(y0, y1, y2, n_new) < quality2(X[f[0]], X[f[1]], X[f[2]], w.n_old[t]))
      return Move::undone;
  }
  P[a] = o + Y[0], P[b] = o + Y[1];
  return Move::moved;
}

}  // namespace

SmoothReport volume_conserving_smooth(TriMesh& mesh, const Topology& topo, int iterations,
                                      double relaxation, const std::vector<char>* pinned) {
  if (!(relaxation > 0 && relaxation <= 1))
    throw InvalidInput("smoothing: relaxation " + std::to_string(relaxation) + " is not in (0, 1]");
  if (iterations < 0)
    throw InvalidInput("smoothing: iterations " + std::to_string(iterations) + " is negative");
  SmoothReport rep;
  const int32_t nv = mesh.num_vertices();
  const int32_t nh = 3 * mesh.num_triangles();
  if (pinned && static_cast<int64_t>(pinned->size()) != nv)
    throw InvalidInput("smoothing: " + std::to_string(pinned->size()) + " pinned flags for " +
                       std::to_string(nv) + " vertices");

  // Border vertices stay fixed: their fans are open, so no local volume is defined.
  std::vector<char> fixed(nv, 0);
  for (int32_t h = 0; h < nh; ++h)
    if (topo.opposite[h] < 0) fixed[he_origin(mesh, h)] = fixed[he_target(mesh, h)] = 1;
  for (int32_t v = 0; v < nv; ++v)
    if (topo.vertex_out[v] < 0 || (pinned && (*pinned)[v])) fixed[v] = 1;

  // Interior edges, in half-edge (memory) order, so consecutive edges are close in space;
  // he_edge: the edge of each half-edge (−1: none).
  std::vector<int32_t> edge_a, edge_b, he_edge(nh, -1);
  edge_a.reserve(nh / 2), edge_b.reserve(nh / 2);
  for (int32_t h = 0; h < nh; ++h) {
    const int32_t o = topo.opposite[h];
    if (o < h) continue;  // border (−1) or seen from the other side
    const int32_t a = he_origin(mesh, h), b = he_target(mesh, h);
    if (fixed[a] || fixed[b]) continue;
    he_edge[h] = he_edge[o] = static_cast<int32_t>(edge_a.size());
    edge_a.push_back(a), edge_b.push_back(b);
  }
  const int64_t ne = static_cast<int64_t>(edge_a.size());
  rep.edges = ne;
  if (ne == 0 || iterations == 0) return rep;

  // 1-rings in counter-clockwise order (CSR): fan triangles are (v, r_i, r_i+1);
  // ring_chunk: the chunk of the edge (v, r_i) (−1: not an interior edge).
  std::vector<int32_t> ring_start(nv + 1, 0), ring, ring_chunk;
  ring.reserve(nh), ring_chunk.reserve(nh);
  for (int32_t v = 0; v < nv; ++v) {
    if (!fixed[v])
      for_each_outgoing(mesh, topo, v, [&](int32_t h) {
        ring.push_back(he_target(mesh, h));
        ring_chunk.push_back(he_edge[h] < 0 ? -1 : static_cast<int32_t>(he_edge[h] / kChunk));
      });
    ring_start[v + 1] = static_cast<int32_t>(ring.size());
  }
  std::vector<int32_t>().swap(he_edge);

  // Chunks of kChunk consecutive edges. A move of edge (a, b) writes a and b and reads
  // their closed 1-rings, so two chunks conflict when one writes a vertex of the other's
  // closed 1-rings (a symmetric relation). Chunks of one colour of a greedy colouring of
  // that graph share no such vertex: run in any order or at once, they give the same
  // positions. A sweep runs the colours in turn.
  const int64_t nchunks = (ne + kChunk - 1) / kChunk;
  std::vector<std::vector<int32_t>> conflicts(nchunks);
#pragma omp parallel
  {
    // Stamps of the current chunk: conflicting chunks found, vertices read, vertices
    // whose closed 1-ring was read.
    std::vector<int32_t> stamp(nchunks, -1), seen(nv, -1), centre(nv, -1);
#pragma omp for schedule(dynamic, 4)
    for (int64_t c = 0; c < nchunks; ++c) {
      auto& out = conflicts[c];
      const int32_t cc = static_cast<int32_t>(c);
      // The chunks writing r, once per vertex r read by chunk c.
      auto add_writers = [&](int32_t r) {
        if (seen[r] == cc) return;
        seen[r] = cc;
        for (int32_t i = ring_start[r]; i < ring_start[r + 1]; ++i) {
          const int32_t d = ring_chunk[i];
          if (d >= 0 && d != cc && stamp[d] != cc) stamp[d] = cc, out.push_back(d);
        }
      };
      for (int64_t e = c * kChunk; e < std::min(ne, (c + 1) * kChunk); ++e)
        for (const int32_t x : {edge_a[e], edge_b[e]}) {
          if (centre[x] == cc) continue;
          centre[x] = cc;
          add_writers(x);
          for (int32_t i = ring_start[x]; i < ring_start[x + 1]; ++i) add_writers(ring[i]);
        }
    }
  }
  std::vector<int32_t> colour(nchunks, -1);
  int32_t ncolours = 0;
  {
    std::vector<int64_t> used;  // used[k] == c: colour k taken by a neighbour of chunk c
    for (int64_t c = 0; c < nchunks; ++c) {
      for (const int32_t d : conflicts[c])
        if (colour[d] >= 0) used[colour[d]] = c;
      int32_t k = 0;
      while (k < ncolours && used[k] == c) ++k;
      if (k == ncolours) ++ncolours, used.push_back(-1);
      colour[c] = k;
    }
  }
  std::vector<std::vector<int32_t>>().swap(conflicts);
  // Chunks by colour (ascending index within a colour).
  std::vector<int32_t> colour_start(ncolours + 1, 0), by_colour(nchunks);
  for (int64_t c = 0; c < nchunks; ++c) ++colour_start[colour[c] + 1];
  for (int32_t k = 0; k < ncolours; ++k) colour_start[k + 1] += colour_start[k];
  {
    std::vector<int32_t> fill(colour_start.begin(), colour_start.end() - 1);
    for (int64_t c = 0; c < nchunks; ++c) by_colour[fill[colour[c]]++] = static_cast<int32_t>(c);
  }
  rep.chunks = nchunks;
  rep.colours = ncolours;

  // Inside a chunk, a fixed scrambled order (a stride permutation), so that consecutive
  // moves are not neighbours.
  std::vector<int32_t> order(ne);
#pragma omp parallel for schedule(static)
  for (int64_t c = 0; c < nchunks; ++c) {
    const int64_t first = c * kChunk, m = std::min(kChunk, ne - first);
    const int64_t s = scramble_stride(m);
    for (int64_t j = 0; j < m; ++j)
      order[first + j] = static_cast<int32_t>(first + (j * s + 7) % m);
  }

  std::vector<Vec3>& P = mesh.points;
  int64_t moves = 0, undone = 0;
#pragma omp parallel reduction(+ : moves, undone)
  {
    EdgeScratch w;
    for (int it = 0; it < iterations; ++it)
      for (int32_t k = 0; k < ncolours; ++k) {
        // The implied barrier at the end of the loop separates the colours.
#pragma omp for schedule(dynamic, 1)
        for (int32_t ci = colour_start[k]; ci < colour_start[k + 1]; ++ci) {
          const int64_t c = by_colour[ci];
          const int64_t first = c * kChunk, last = std::min(ne, first + kChunk);
          for (int64_t oi = first; oi < last; ++oi) {
            const int32_t e = order[oi];
            const Move r =
                move_edge(P, ring.data(), ring_start.data(), edge_a[e], edge_b[e], relaxation, w);
            moves += r == Move::moved;
            undone += r == Move::undone;
          }
        }
      }
  }
  rep.moves = moves;
  rep.undone = undone;
  return rep;
}

}  // namespace arbor
