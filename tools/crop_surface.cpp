// Writes the triangles of a surface within a ball to a new file, to look at one place
// (a developer tool): build/tools/crop_surface IN OUT X Y Z RADIUS
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "core/select.h"
#include "surface/mesh_io.h"

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: crop_surface IN OUT X Y Z RADIUS\n");
    return 2;
  }
  try {
    const arbor::TriMesh m = arbor::read_surface(argv[1]);
    const arbor::Vec3 c(std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5]));
    const double r = std::atof(argv[6]);
    std::vector<char> keep(m.triangles.size(), 0);
    for (int32_t t = 0; t < m.num_triangles(); ++t) {
      const arbor::Tri& f = m.triangles[t];
      keep[t] = ((m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0 - c).norm() < r;
    }
    arbor::write_surface(arbor::select_triangles(m, keep), argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crop_surface: %s\n", e.what());
    return 1;
  }
  return 0;
}
