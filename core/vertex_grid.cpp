#include "core/vertex_grid.h"

#include "core/geometry.h"

namespace arbor {

VertexGrid build_vertex_grid(const TriMesh& m, double cell) {
  VertexGrid g;
  BoundingBox bb;
  for (const Vec3& p : m.points) bb.extend(p);
  const int64_t limit = std::max<int64_t>(int64_t(1) << 18, 4 * int64_t(m.points.size()));
  for (;;) {
    const Vec3 s = bb.size();
    g.nx = static_cast<int64_t>(s.x() / cell) + 1;
    g.ny = static_cast<int64_t>(s.y() / cell) + 1;
    g.nz = static_cast<int64_t>(s.z() / cell) + 1;
    if (g.nx * g.ny * g.nz <= limit) break;
    cell *= 1.25;
  }
  g.cell = cell;
  g.origin = bb.min;
  const int64_t nc = g.nx * g.ny * g.nz;
  g.start.assign(nc + 1, 0);
  std::vector<int32_t> key(m.points.size());
  for (size_t v = 0; v < m.points.size(); ++v) {
    const Vec3& p = m.points[v];
    const int64_t c =
        g.cell_of(p.x(), g.origin.x(), g.nx) +
        g.nx * (g.cell_of(p.y(), g.origin.y(), g.ny) + g.ny * g.cell_of(p.z(), g.origin.z(), g.nz));
    key[v] = static_cast<int32_t>(c);
    ++g.start[c + 1];
  }
  for (int64_t c = 0; c < nc; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(m.points.size());
  std::vector<int32_t> fill(g.start.begin(), g.start.end() - 1);
  for (size_t v = 0; v < m.points.size(); ++v) g.items[fill[key[v]]++] = static_cast<int32_t>(v);
  return g;
}

}  // namespace arbor
