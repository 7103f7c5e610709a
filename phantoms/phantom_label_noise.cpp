#include "phantoms/phantom_label_noise.h"

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.h"
#include "phantoms/phantom_detail.h"

namespace arbor {
namespace {

// The 26 neighbours of the centre of a 3×3×3 block, as offsets and adjacency lists.
struct Neighbourhood {
  std::array<std::array<int, 3>, 26> offset;
  std::array<int, 26> order;  // |dx| + |dy| + |dz|: 1 face, 2 edge, 3 corner
  std::vector<int> adj6[26], adj18[26], adj26[26];

  Neighbourhood() {
    int n = 0;
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
          if (x == 0 && y == 0 && z == 0) continue;
          offset[n] = {x, y, z};
          order[n] = std::abs(x) + std::abs(y) + std::abs(z);
          ++n;
        }
    for (int a = 0; a < 26; ++a)
      for (int b = 0; b < 26; ++b) {
        if (a == b) continue;
        const int d = std::abs(offset[a][0] - offset[b][0]) +
                      std::abs(offset[a][1] - offset[b][1]) + std::abs(offset[a][2] - offset[b][2]);
        const int m =
            std::max({std::abs(offset[a][0] - offset[b][0]), std::abs(offset[a][1] - offset[b][1]),
                      std::abs(offset[a][2] - offset[b][2])});
        if (d == 1) adj6[a].push_back(b);
        if (m == 1 && d <= 2) adj18[a].push_back(b);
        if (m == 1) adj26[a].push_back(b);
      }
  }
};

const Neighbourhood& nbh() {
  static const Neighbourhood n;
  return n;
}

// Components of the cells in `set` (bit c = neighbour c), within the cells of order ≤
// `max_order` (2: N18*, 3: N26*), under the adjacency `adj`, that contain a cell of order
// ≤ `touch` (1: 6-adjacent to the centre, 2: 18-adjacent, 3: any).
int components(uint32_t set, int max_order, const std::vector<int> (&adj)[26], int touch) {
  const Neighbourhood& N = nbh();
  uint32_t left = 0;
  for (int c = 0; c < 26; ++c)
    if ((set & (1u << c)) && N.order[c] <= max_order) left |= 1u << c;
  int comps = 0;
  int stack[26];
  for (int s = 0; s < 26; ++s) {
    if (N.order[s] > touch || !(left & (1u << s))) continue;
    int top = 0;
    left &= ~(1u << s);
    stack[top++] = s;
    while (top) {
      const int c = stack[--top];
      for (int b : adj[c])
        if (left & (1u << b)) left &= ~(1u << b), stack[top++] = b;
    }
    ++comps;
  }
  return comps;
}

// Bertrand & Malandain's topological numbers.
int t6(uint32_t set) {
  return components(set, 2, nbh().adj6, 1);
}  // 6-components of N18* ∩ X, 6-adjacent to x
int t6plus(uint32_t set) { return components(set, 3, nbh().adj6, 1); }  // the same in N26*
int t18(uint32_t set) {
  return components(set, 3, nbh().adj18, 2);
}  // 18-components of N26* ∩ X, 18-adjacent to x
int t26(uint32_t set) { return components(set, 3, nbh().adj26, 3); }  // 26-components of N26* ∩ X

// Simple for each of the pairs (6, 26), (26, 6), (6, 18) and (18, 6): whichever way
// marching cubes resolves an ambiguous cube, the flip changes no topology. The numbers do
// not depend on x itself, so the same test serves removal and addition.
bool simple_point(uint32_t fg) {
  const uint32_t bg = ~fg & ((1u << 26) - 1);
  return t6(fg) == 1 && t26(bg) == 1 &&      // (6, 26)
         t26(fg) == 1 && t6(bg) == 1 &&      // (26, 6)
         t6plus(fg) == 1 && t18(bg) == 1 &&  // (6, 18)
         t18(fg) == 1 && t6plus(bg) == 1;    // (18, 6)
}

}  // namespace

LabelNoiseSummary add_label_noise(MaskImage& mask, double probability, uint32_t seed) {
  if (!(probability >= 0.0 && probability <= 1.0))
    throw InvalidInput("add_label_noise: probability " + phantom_detail::num(probability) +
                       " must be in [0, 1]");
  const ImageGeometry& g = mask.geometry;
  if (g.size[0] < 0 || g.size[1] < 0 || g.size[2] < 0 ||
      static_cast<int64_t>(mask.voxels.size()) != g.num_voxels())
    throw InvalidInput("add_label_noise: the mask has " + std::to_string(mask.voxels.size()) +
                       " voxels for a " + std::to_string(g.size[0]) + "x" +
                       std::to_string(g.size[1]) + "x" + std::to_string(g.size[2]) + " grid");
  LabelNoiseSummary out;
  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  if (nx < 3 || ny < 3 || nz < 3 || probability == 0.0) return out;
  for (uint8_t& v : mask.voxels) v = v != 0;
  const int64_t sx = 1, sy = nx, sz = nx * ny;
  const int64_t face[6] = {sx, -sx, sy, -sy, sz, -sz};
  // Boundary voxels of the input, and the draw (in parallel: both depend on the input only).
  std::vector<uint8_t> drawn(mask.voxels.size(), 0);
  int64_t boundary = 0, chosen = 0;
#pragma omp parallel for schedule(static) reduction(+ : boundary, chosen)
  for (int64_t k = 1; k < nz - 1; ++k)
    for (int64_t j = 1; j < ny - 1; ++j)
      for (int64_t i = 1; i < nx - 1; ++i) {
        const int64_t idx = i + nx * (j + ny * k);
        const uint8_t v = mask.voxels[idx];
        bool edge = false;
        for (int f = 0; f < 6 && !edge; ++f) edge = mask.voxels[idx + face[f]] != v;
        if (!edge) continue;
        ++boundary;
        if (phantom_detail::counter_uniform(seed, idx, 7) < probability) drawn[idx] = 1, ++chosen;
      }
  out.boundary = boundary, out.drawn = chosen;
  // Flips in index order, each only while it keeps the topology.
  const Neighbourhood& N = nbh();
  int64_t off[26];
  for (int c = 0; c < 26; ++c)
    off[c] = N.offset[c][0] * sx + N.offset[c][1] * sy + N.offset[c][2] * sz;
  for (int64_t idx = 0; idx < static_cast<int64_t>(drawn.size()); ++idx) {
    if (!drawn[idx]) continue;
    uint32_t fg = 0;
    for (int c = 0; c < 26; ++c)
      if (mask.voxels[idx + off[c]]) fg |= 1u << c;
    if (!simple_point(fg)) {
      ++out.refused;
      continue;
    }
    if (mask.voxels[idx])
      mask.voxels[idx] = 0, ++out.removed;
    else
      mask.voxels[idx] = 1, ++out.added;
  }
  return out;
}

LabelIslandsSummary add_label_islands(MaskImage& mask, int32_t count, uint32_t seed) {
  const ImageGeometry& g = mask.geometry;
  if (count < 0) throw InvalidInput("add_label_islands: count " + std::to_string(count) + " < 0");
  if (static_cast<int64_t>(mask.voxels.size()) != g.num_voxels())
    throw InvalidInput("add_label_islands: the mask does not match its grid");
  LabelIslandsSummary out;
  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  constexpr int64_t kGap = 3;  // voxels between an island and the object or the border
  if (count == 0 || nx <= 2 * kGap || ny <= 2 * kGap || nz <= 2 * kGap) return out;
  for (uint8_t& v : mask.voxels) v = v != 0;
  // near[idx]: a voxel of the object within kGap in each axis (a separable max filter).
  std::vector<uint8_t> near = mask.voxels, tmp(mask.voxels.size());
  const int64_t stride[3] = {1, nx, nx * ny}, n[3] = {nx, ny, nz};
  for (int a = 0; a < 3; ++a) {
    for (int64_t idx = 0; idx < static_cast<int64_t>(near.size()); ++idx) {
      const int64_t c = (idx / stride[a]) % n[a];
      uint8_t m = 0;
      for (int64_t d = -kGap; d <= kGap && !m; ++d)
        if (c + d >= 0 && c + d < n[a]) m = near[idx + d * stride[a]];
      tmp[idx] = m;
    }
    std::swap(near, tmp);
  }
  auto room = [&](int64_t i, int64_t j, int64_t k) {
    return i >= kGap && j >= kGap && k >= kGap && i < nx - kGap && j < ny - kGap &&
           k < nz - kGap && !near[i + nx * (j + ny * k)];
  };
  const int64_t steps[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  int64_t draw = 0;
  auto u = [&]() { return phantom_detail::counter_uniform(seed, draw++, 11); };
  for (int64_t tries = 0; out.placed < count && tries < 100 * int64_t{count}; ++tries) {
    int64_t i = static_cast<int64_t>(u() * nx), j = static_cast<int64_t>(u() * ny),
            k = static_cast<int64_t>(u() * nz);
    if (!room(i, j, k)) continue;
    const int size = 1 + static_cast<int>(u() * 20);
    for (int v = 0; v < size; ++v) {
      const int64_t idx = i + nx * (j + ny * k);
      if (!mask.voxels[idx]) mask.voxels[idx] = 1, ++out.voxels;
      const int64_t* s = steps[std::min(5, static_cast<int>(u() * 6))];
      if (room(i + s[0], j + s[1], k + s[2])) i += s[0], j += s[1], k += s[2];
    }
    ++out.placed;
  }
  return out;
}

}  // namespace arbor
