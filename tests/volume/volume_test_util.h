// Shared pieces of the writer tests: a small labelled tet mesh and a scratch folder.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/log.h"
#include "fixtures.h"
#include "volume/tetrahedralize.h"

namespace arbor::test {

/// A scratch folder under ARBOR_TEST_TMP, emptied.
inline std::string scratch(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(ARBOR_TEST_TMP) / "volume" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

/// The capped cylinder (ids 1 wall, 2 and 3 caps) meshed once per process.
inline const TetMesh& small_cylinder_mesh() {
  static const TetMesh m = [] {
    set_verbosity(Verbosity::quiet);
    return tetrahedralize_surface(make_capped_cylinder(1.0, 2.0, 16, 6), {});
  }();
  return m;
}

/// Number of boundary faces with this id.
inline int64_t count_id(const TetMesh& m, int32_t id) {
  int64_t n = 0;
  for (int32_t l : m.boundary_labels) n += l == id;
  return n;
}

/// The XML of a VTK XML file up to its appended data (the text before "<AppendedData"
/// and that tag), or the whole file when it has none.
inline std::string vtk_xml_head(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = s.find("<AppendedData");
  return at == std::string::npos ? s : s.substr(0, s.find('>', at) + 1);
}

}  // namespace arbor::test
