// Prints what the pipeline's checks say of surface files: closed, manifold, components,
// crossing triangle pairs, labels and the smallest triangle angle (a developer tool).
//   build/tools/check_surface SURFACE [SURFACE ...]
#include <cstdio>
#include <exception>
#include <map>

#include "checks/self_intersection.h"
#include "core/geometry.h"
#include "core/mesh_check.h"
#include "surface/mesh_io.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: check_surface SURFACE [SURFACE ...]\n");
    return 2;
  }
  int status = 0;
  for (int i = 1; i < argc; ++i) {
    try {
      const arbor::TriMesh m = arbor::read_surface(argv[i]);
      const arbor::MeshReport r = arbor::check_mesh(m, argv[i]);
      const auto pairs = arbor::find_self_intersections(m, argv[i]);
      double amin = 180.0;
      for (int32_t t = 0; t < m.num_triangles(); ++t)
        amin = std::min(amin, arbor::min_triangle_angle_deg(m, t));
      std::map<int32_t, int64_t> labels;
      for (int32_t l : m.face_labels) ++labels[l];
      std::printf(
          "%s: %d vertices, %d triangles, %s, %d components, euler %lld, %s, volume %.6g, "
          "%zu crossing pairs, min angle %.3g deg, %zu labels\n",
          argv[i], r.vertices, r.triangles, r.closed ? "closed" : "open", r.components,
          static_cast<long long>(r.euler), r.outward ? "outward" : "not outward", r.volume,
          pairs.size(), amin, labels.size());
      for (size_t k = 0; k < pairs.size() && k < 5; ++k)
        std::printf("  crossing: triangles %d and %d\n", pairs[k].first, pairs[k].second);
    } catch (const std::exception& e) {
      std::printf("%s: %s\n", argv[i], e.what());
      status = 1;
    }
  }
  return status;
}
