#include "volume/write_gmsh.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "checks.h"
#include "core/errors.h"
#include "volume_test_util.h"

namespace arbor {
namespace {

// A reader of the parts of Gmsh 4.1 ASCII the writer produces, written from the format
// description (not from the writer), strict about counts.
struct Msh {
  std::string version;
  std::map<std::pair<int, int>, std::string> names;  // (dim, tag) -> name
  std::vector<std::string> sections;
  int n_points = -1, n_curves = -1, n_surfaces = -1, n_volumes = -1;
  std::map<int, int> surface_physical;  // entity tag -> physical tag
  std::vector<int> volume_physical, volume_bounds;
  std::vector<Vec3> nodes;                     // by tag - 1
  std::vector<std::array<int32_t, 4>> tets;    // 0-based nodes
  std::vector<std::pair<int, Tri>> triangles;  // (entity tag, 0-based nodes)
  std::vector<long long> element_tags;
};

Msh read_msh(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  Msh m;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    EXPECT_EQ(line[0], '$') << "stray line " << line;
    const std::string sec = line.substr(1);
    m.sections.push_back(sec);
    if (sec == "MeshFormat") {
      std::getline(in, line);
      m.version = line;
    } else if (sec == "PhysicalNames") {
      int n;
      in >> n;
      for (int i = 0; i < n; ++i) {
        int dim, tag;
        std::string name;
        in >> dim >> tag;
        std::getline(in, name);
        const size_t a = name.find('"'), b = name.rfind('"');
        m.names[{dim, tag}] = name.substr(a + 1, b - a - 1);
      }
    } else if (sec == "Entities") {
      in >> m.n_points >> m.n_curves >> m.n_surfaces >> m.n_volumes;
      EXPECT_EQ(m.n_points, 0);
      EXPECT_EQ(m.n_curves, 0);
      for (int i = 0; i < m.n_surfaces; ++i) {
        int tag, nphys, phys, nb;
        double box[6];
        in >> tag;
        for (double& v : box) in >> v;
        in >> nphys;
        EXPECT_EQ(nphys, 1);
        in >> phys >> nb;
        EXPECT_EQ(nb, 0);
        m.surface_physical[tag] = phys;
      }
      for (int i = 0; i < m.n_volumes; ++i) {
        int tag, nphys, nb;
        double box[6];
        in >> tag;
        for (double& v : box) in >> v;
        in >> nphys;
        m.volume_physical.resize(nphys);
        for (int& p : m.volume_physical) in >> p;
        in >> nb;
        m.volume_bounds.resize(nb);
        for (int& s : m.volume_bounds) in >> s;
      }
    } else if (sec == "Nodes") {
      long long blocks, n, lo, hi;
      in >> blocks >> n >> lo >> hi;
      m.nodes.resize(n);
      for (long long b = 0; b < blocks; ++b) {
        int dim, tag, param;
        long long cnt;
        in >> dim >> tag >> param >> cnt;
        EXPECT_EQ(param, 0);
        std::vector<long long> tags(cnt);
        for (auto& t : tags) in >> t;
        for (auto t : tags) {
          EXPECT_GE(t, 1);
          EXPECT_LE(t, n);
          in >> m.nodes[t - 1].x() >> m.nodes[t - 1].y() >> m.nodes[t - 1].z();
        }
      }
    } else if (sec == "Elements") {
      long long blocks, n, lo, hi;
      in >> blocks >> n >> lo >> hi;
      EXPECT_EQ(lo, 1);
      EXPECT_EQ(hi, n);
      for (long long b = 0; b < blocks; ++b) {
        int dim, tag, type;
        long long cnt;
        in >> dim >> tag >> type >> cnt;
        for (long long e = 0; e < cnt; ++e) {
          long long et;
          in >> et;
          m.element_tags.push_back(et);
          if (type == 4) {
            EXPECT_EQ(dim, 3);
            std::array<int32_t, 4> t;
            for (auto& v : t) in >> v, --v;
            m.tets.push_back(t);
          } else {
            EXPECT_EQ(type, 2);
            EXPECT_EQ(dim, 2);
            Tri t;
            for (auto& v : t) in >> v, --v;
            m.triangles.push_back({tag, t});
          }
        }
      }
      EXPECT_EQ(static_cast<long long>(m.element_tags.size()), n);
    } else {
      ADD_FAILURE() << "unexpected section " << sec;
    }
    std::getline(in, line);  // rest of the last data line
    while (line.empty() && std::getline(in, line)) {
    }
    EXPECT_EQ(line, "$End" + sec);
  }
  return m;
}

TEST(WriteGmsh, SectionsCountsNamesAndTags) {
  const TetMesh& m = test::small_cylinder_mesh();
  const std::string path = test::scratch("msh") + "/mesh.msh";
  write_gmsh(m, path, 2);
  const Msh g = read_msh(path);
  EXPECT_EQ(g.version, "4.1 0 8");
  const std::vector<std::string> order{"MeshFormat", "PhysicalNames", "Entities", "Nodes",
                                       "Elements"};
  EXPECT_EQ(g.sections, order);

  // Physical names: wall 1, inlet 2, outlet_3 3 (2-D) and fluid (3-D, tag 4).
  EXPECT_EQ(g.names.size(), 4u);
  EXPECT_EQ(g.names.at({2, 1}), "wall");
  EXPECT_EQ(g.names.at({2, 2}), "inlet");
  EXPECT_EQ(g.names.at({2, 3}), "outlet_3");
  EXPECT_EQ(g.names.at({3, 4}), "fluid");
  EXPECT_EQ(gmsh_fluid_tag(m), 4);

  EXPECT_EQ(g.n_surfaces, 3);
  EXPECT_EQ(g.n_volumes, 1);
  for (int id = 1; id <= 3; ++id) EXPECT_EQ(g.surface_physical.at(id), id);
  EXPECT_EQ(g.volume_physical, std::vector<int>{4});
  EXPECT_EQ(g.volume_bounds, (std::vector<int>{1, 2, 3}));

  ASSERT_EQ(static_cast<int64_t>(g.nodes.size()), m.num_points());
  for (int64_t v = 0; v < m.num_points(); ++v)
    ASSERT_EQ(g.nodes[v], m.points[v]) << "node " << v + 1 << " (%.17g round trip)";
  ASSERT_EQ(static_cast<int64_t>(g.tets.size()), m.num_tets());
  EXPECT_TRUE(g.tets == m.tets);
  ASSERT_EQ(static_cast<int64_t>(g.triangles.size()), m.num_boundary_faces());
  // Element tags are 1..N, each once.
  std::vector<long long> tags = g.element_tags;
  std::sort(tags.begin(), tags.end());
  for (size_t i = 0; i < tags.size(); ++i) ASSERT_EQ(tags[i], static_cast<long long>(i + 1));

  // The triangles are the boundary faces with their ids, orientation kept, each once.
  std::vector<std::pair<int, Tri>> want;
  for (int64_t f = 0; f < m.num_boundary_faces(); ++f)
    want.push_back({m.boundary_labels[f], m.boundary_faces[f]});
  std::vector<std::pair<int, Tri>> got = g.triangles;
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  EXPECT_TRUE(want == got);
  for (int id = 1; id <= 3; ++id) EXPECT_GT(test::count_id(m, id), 0);
}

// Gmsh itself (when installed: Debian package gmsh) reads the file, finds valid (positive
// Jacobian) tetrahedra and keeps the physical groups when it saves it again as msh 2.2.
TEST(WriteGmsh, GmshLoadsIt) {
  const char* gmsh = "/usr/bin/gmsh";
  if (!std::filesystem::exists(gmsh)) GTEST_SKIP() << "gmsh is not installed";
  const TetMesh& m = test::small_cylinder_mesh();
  const std::string dir = test::scratch("msh_gmsh");
  write_gmsh(m, dir + "/mesh.msh", 2);
  {
    std::ofstream geo(dir + "/check.geo");
    geo << "Merge \"" << dir << "/mesh.msh\";\n"
        << "Plugin(AnalyseMeshQuality).JacobianDeterminant = 1;\n"
        << "Plugin(AnalyseMeshQuality).DimensionOfElements = 3;\n"
        << "Plugin(AnalyseMeshQuality).CreateView = 0;\n"
        << "Plugin(AnalyseMeshQuality).Run;\n"
        << "Save \"" << dir << "/resaved.msh\";\n";
  }
  const std::string cmd = std::string(gmsh) + " -nopopup -format msh22 " + dir +
                          "/check.geo -0 > " + dir + "/gmsh.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream log(dir + "/gmsh.log");
  std::string line, all;
  double worst = -1;
  while (std::getline(log, line)) {
    all += line + "\n";
    const size_t at = line.find("minJ/maxJ =");
    if (at != std::string::npos) worst = std::stod(line.substr(at + 11));
  }
  EXPECT_EQ(all.find("Error"), std::string::npos) << all;
  EXPECT_GT(worst, 0) << all;
  // The msh 2.2 copy: every element keeps its physical tag (1..3 triangles, 4 tets).
  std::ifstream re(dir + "/resaved.msh");
  int64_t count[5] = {0, 0, 0, 0, 0};
  bool in_elements = false;
  while (std::getline(re, line)) {
    if (line == "$Elements") {
      std::getline(re, line);
      in_elements = true;
      continue;
    }
    if (line == "$EndElements") break;
    if (!in_elements) continue;
    std::istringstream is(line);
    int tag, type, ntags, phys;
    is >> tag >> type >> ntags >> phys;
    ASSERT_GE(phys, 1);
    ASSERT_LE(phys, 4);
    ++count[phys];
  }
  EXPECT_EQ(count[4], m.num_tets());
  for (int id = 1; id <= 3; ++id) EXPECT_EQ(count[id], test::count_id(m, id)) << id;
}

TEST(WriteGmsh, NoInletNamesEveryCapOutlet) {
  const TetMesh& m = test::small_cylinder_mesh();
  const std::string path = test::scratch("msh_noinlet") + "/mesh.msh";
  write_gmsh(m, path, -1);
  const Msh g = read_msh(path);
  EXPECT_EQ(g.names.at({2, 2}), "outlet_2");
  EXPECT_EQ(g.names.at({2, 3}), "outlet_3");
}

TEST(WriteGmsh, BadInletAndUnwritablePath) {
  const TetMesh& m = test::small_cylinder_mesh();
  const std::string dir = test::scratch("msh_bad");
  EXPECT_THROW(write_gmsh(m, dir + "/mesh.msh", 7), InvalidInput);
  EXPECT_THROW(write_gmsh(m, dir + "/mesh.msh", 1), InvalidInput);
  { std::ofstream(dir + "/plain-file") << "x"; }  // a folder cannot be made through a file
  EXPECT_THROW(write_gmsh(m, dir + "/plain-file/mesh.msh", 2), IoError);
  std::filesystem::remove(dir + "/plain-file");
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

}  // namespace
}  // namespace arbor
