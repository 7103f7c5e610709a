// Runs the volume stage's sizing and wall remesh on a capped surface and says where the
// remeshed wall crosses itself (a developer tool for locating bad walls).
//   build/tools/remesh_probe CAPPED.vtp [REMESHED.vtp [X Y Z]]
// Prints one line per crossing pair: its position, the target edge length and the local
// radius at the nearest input vertex, and the angle between the two triangles' normals.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "checks/self_intersection.h"
#include "core/geometry.h"
#include "surface/mesh_io.h"
#include "volume/remesh.h"
#include "volume/sizing.h"

namespace {

arbor::Vec3 normal(const arbor::TriMesh& m, int32_t t) {
  const arbor::Tri& f = m.triangles[t];
  return (m.points[f[1]] - m.points[f[0]]).cross(m.points[f[2]] - m.points[f[0]]).normalized();
}

arbor::Vec3 centroid(const arbor::TriMesh& m, int32_t t) {
  const arbor::Tri& f = m.triangles[t];
  return (m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: remesh_probe CAPPED.vtp [REMESHED.vtp]\n");
    return 2;
  }
  try {
    const arbor::TriMesh in = arbor::read_surface(argv[1]);
    const arbor::SizingField sizing = arbor::anatomy_sizing(in);
    std::vector<double> sizes = sizing.edge;
    arbor::match_rims(in, sizes, arbor::SizingParams{}.gradation);
    if (argc >= 6) {  // the sizing at the input vertex nearest to a point
      const arbor::Vec3 at(std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5]));
      int32_t best = 0;
      for (int32_t v = 1; v < in.num_vertices(); ++v)
        if ((in.points[v] - at).squaredNorm() < (in.points[best] - at).squaredNorm()) best = v;
      std::printf("nearest input vertex %d, %.3g away: radius %.4g, h %.4g, after the rims %.4g\n",
                  best, (in.points[best] - at).norm(), sizing.radius[best], sizing.edge[best],
                  sizes[best]);
    }
    const arbor::RemeshResult rm = arbor::remesh_wall(in, sizes);
    if (argc > 2) arbor::write_surface(rm.mesh, argv[2]);
    const auto pairs = arbor::find_self_intersections(rm.mesh, "remeshed");
    std::printf("%d → %d triangles, min wall angle %.2f deg, %zu crossing pairs\n",
                in.num_triangles(), rm.mesh.num_triangles(), rm.min_wall_angle_deg, pairs.size());
    std::vector<char> on_cap(rm.mesh.points.size(), 0);
    for (int32_t t = 0; t < rm.mesh.num_triangles(); ++t)
      if (rm.mesh.face_labels[t] != 1)
        for (int k = 0; k < 3; ++k) on_cap[rm.mesh.triangles[t][k]] = 1;
    int below[3] = {0, 0, 0};
    for (int32_t t = 0; t < rm.mesh.num_triangles(); ++t) {
      if (rm.mesh.face_labels[t] != 1) continue;
      const double a = arbor::min_triangle_angle_deg(rm.mesh, t);
      below[0] += a < 5, below[1] += a < 10, below[2] += a < 20;
      if (a < 5) {
        const arbor::Vec3 c = centroid(rm.mesh, t);
        const arbor::Tri& f = rm.mesh.triangles[t];
        std::printf("  sliver %.2f deg at (%.3f, %.3f, %.3f), %d rim corners\n", a, c.x(), c.y(),
                    c.z(), on_cap[f[0]] + on_cap[f[1]] + on_cap[f[2]]);
      }
    }
    std::printf("wall triangles below 5 / 10 / 20 deg: %d / %d / %d\n", below[0], below[1],
                below[2]);
    for (const auto& [a, b] : pairs) {
      const arbor::Vec3 c = 0.5 * (centroid(rm.mesh, a) + centroid(rm.mesh, b));
      int32_t near = 0;
      double best = 1e300;
      for (int32_t v = 0; v < in.num_vertices(); ++v) {
        const double d = (in.points[v] - c).squaredNorm();
        if (d < best) best = d, near = v;
      }
      const double ang =
          std::acos(std::clamp(normal(rm.mesh, a).dot(normal(rm.mesh, b)), -1.0, 1.0)) * 180.0 /
          M_PI;
      std::printf(
          "  (%.3f, %.3f, %.3f) labels %d/%d: h %.3g, radius %.3g, normals %.0f deg apart, "
          "nearest input vertex %.3g away\n",
          c.x(), c.y(), c.z(), rm.mesh.face_labels[a], rm.mesh.face_labels[b], sizes[near],
          sizing.radius[near], ang, std::sqrt(best));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "remesh_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}
