#include "core/components.h"

#include <algorithm>

#include "core/select.h"

namespace arbor {

Components connected_components(const TriMesh& mesh, const Topology& topo) {
  Components c;
  const int32_t nt = mesh.num_triangles();
  c.face_component.assign(nt, -1);
  std::vector<int32_t> queue;
  queue.reserve(nt);
  for (int32_t seed = 0; seed < nt; ++seed) {
    if (c.face_component[seed] >= 0) continue;
    const int32_t id = c.count++;
    queue.clear();
    queue.push_back(seed);
    c.face_component[seed] = id;
    for (size_t q = 0; q < queue.size(); ++q) {
      const int32_t t = queue[q];
      for (int k = 0; k < 3; ++k) {
        const int32_t o = topo.opposite[3 * t + k];
        if (o < 0) continue;
        const int32_t n = he_face(o);
        if (c.face_component[n] < 0) {
          c.face_component[n] = id;
          queue.push_back(n);
        }
      }
    }
  }
  return c;
}

std::vector<ComponentSize> component_sizes(const TriMesh& mesh, const Components& c) {
  std::vector<ComponentSize> out(c.count);
  for (int32_t t = 0; t < mesh.num_triangles(); ++t) {
    const Tri& f = mesh.triangles[t];
    const Vec3 &a = mesh.points[f[0]], &b = mesh.points[f[1]], &d = mesh.points[f[2]];
    const double area = 0.5 * (b - a).cross(d - a).norm();
    ComponentSize& s = out[c.face_component[t]];
    ++s.triangles;
    s.area += area;
    s.centroid += area * (a + b + d) / 3.0;
  }
  for (ComponentSize& s : out)
    if (s.area > 0) s.centroid /= s.area;
  return out;
}

TriMesh keep_largest_component(const TriMesh& mesh, const Topology& topo,
                               std::vector<ComponentSize>* left_out) {
  const Components c = connected_components(mesh, topo);
  if (c.count <= 1) return mesh;
  std::vector<int64_t> size(c.count, 0);
  for (int32_t id : c.face_component) ++size[id];
  int32_t best = 0;
  for (int32_t i = 1; i < c.count; ++i)
    if (size[i] > size[best]) best = i;
  if (left_out) {
    const std::vector<ComponentSize> sizes = component_sizes(mesh, c);
    for (int32_t i = 0; i < c.count; ++i)
      if (i != best) left_out->push_back(sizes[i]);
    std::stable_sort(
        left_out->begin(), left_out->end(),
        [](const ComponentSize& a, const ComponentSize& b) { return a.area > b.area; });
  }
  std::vector<char> keep(mesh.triangles.size());
  for (size_t t = 0; t < keep.size(); ++t) keep[t] = c.face_component[t] == best;
  return select_triangles(mesh, keep);
}

}  // namespace arbor
