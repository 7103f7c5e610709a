// libFuzzer target: read_surface() (surface/mesh_io.h) on a file of one format, chosen at
// build time by ARBOR_FUZZ_EXT (".stl", ".vtp", ".vtk", ".obj", ".ply"); VTK's readers
// need a path, so each input is written to a scratch file first. A surface that reads is
// then checked as the stages check it (core/mesh_check.h: topology, components, volume).
#include <cstddef>
#include <cstdint>

#include "core/mesh_check.h"
#include "fuzz_common.h"
#include "surface/mesh_io.h"

#ifndef ARBOR_FUZZ_EXT
#error "ARBOR_FUZZ_EXT must name the extension, e.g. \".stl\""
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = arbor::fuzz::write_input(data, size, ARBOR_FUZZ_EXT);
  arbor::fuzz::expect_clean(
      [&] {
        const arbor::TriMesh mesh = arbor::read_surface(path);
        if (mesh.triangles.empty()) arbor::fuzz::finding("read_surface returned no triangles");
        (void)arbor::check_mesh(mesh, path);
      },
      path + ": ");
  return 0;
}
