// The OpenFOAM polyMesh: face order, orientation, patches, files.
#include "volume/write_openfoam.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/errors.h"
#include "volume_test_util.h"

namespace arbor {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Vec3 centroid(const TetMesh& m, int32_t t) {
  const auto& k = m.tets[t];
  return 0.25 * (m.points[k[0]] + m.points[k[1]] + m.points[k[2]] + m.points[k[3]]);
}

TEST(FoamMesh, UpperTriangularOrientedAndPatched) {
  const TetMesh& m = test::small_cylinder_mesh();
  const FoamMesh fm = foam_mesh(m, 3);
  const size_t ni = fm.neighbour.size();
  ASSERT_EQ(fm.faces.size(), fm.owner.size());
  // Each tet has 4 faces: 4T = 2·internal + boundary.
  EXPECT_EQ(4 * m.tets.size(), 2 * ni + m.boundary_faces.size());
  for (size_t f = 0; f < ni; ++f) {
    EXPECT_LT(fm.owner[f], fm.neighbour[f]);
    if (f > 0) {
      const bool ordered = fm.owner[f - 1] < fm.owner[f] || (fm.owner[f - 1] == fm.owner[f] &&
                                                             fm.neighbour[f - 1] < fm.neighbour[f]);
      EXPECT_TRUE(ordered) << "face " << f << " out of upper-triangular order";
    }
    const auto& t = fm.faces[f];
    const Vec3 n = (m.points[t[1]] - m.points[t[0]]).cross(m.points[t[2]] - m.points[t[0]]);
    EXPECT_GT(n.dot(centroid(m, fm.neighbour[f]) - centroid(m, fm.owner[f])), 0) << "face " << f;
  }
  // Patches: wall (type wall), outlet_2, inlet (id 3), contiguous after the internal faces.
  ASSERT_EQ(fm.patches.size(), 3u);
  EXPECT_EQ(fm.patches[0].name, "wall");
  EXPECT_EQ(fm.patches[0].type, "wall");
  EXPECT_EQ(fm.patches[1].name, "outlet_2");
  EXPECT_EQ(fm.patches[1].type, "patch");
  EXPECT_EQ(fm.patches[2].name, "inlet");
  int64_t next = static_cast<int64_t>(ni);
  for (const auto& p : fm.patches) {
    EXPECT_EQ(p.start, next);
    EXPECT_EQ(p.size, test::count_id(m, p.id));
    next += p.size;
    for (int64_t f = p.start; f < p.start + p.size; ++f) {
      const auto& t = fm.faces[f];
      const Vec3 n = (m.points[t[1]] - m.points[t[0]]).cross(m.points[t[2]] - m.points[t[0]]);
      EXPECT_LT(n.dot(centroid(m, fm.owner[f]) - m.points[t[0]]), 0)
          << "boundary face " << f << " not outward";
    }
  }
  EXPECT_EQ(next, static_cast<int64_t>(fm.faces.size()));
}

TEST(WriteOpenFoam, CaseFolderWithCounts) {
  const TetMesh& m = test::small_cylinder_mesh();
  const std::string dir = test::scratch("openfoam") + "/case";
  write_openfoam(m, dir, 2);
  const fs::path poly = fs::path(dir) / "constant" / "polyMesh";
  for (const char* f : {"points", "faces", "owner", "neighbour", "boundary"})
    EXPECT_TRUE(fs::is_regular_file(poly / f)) << f;
  for (const char* f : {"controlDict", "fvSchemes", "fvSolution"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / "system" / f)) << f;
  const FoamMesh fm = foam_mesh(m, 2);
  const std::string owner = slurp(poly / "owner");
  std::smatch mt;
  ASSERT_TRUE(std::regex_search(
      owner, mt, std::regex(R"(nPoints:(\d+)  nCells:(\d+)  nFaces:(\d+)  nInternalFaces:(\d+))")));
  EXPECT_EQ(std::stoll(mt[1]), m.num_points());
  EXPECT_EQ(std::stoll(mt[2]), m.num_tets());
  EXPECT_EQ(std::stoull(mt[3]), fm.faces.size());
  EXPECT_EQ(std::stoull(mt[4]), fm.neighbour.size());
  const std::string boundary = slurp(poly / "boundary");
  EXPECT_NE(boundary.find("    wall\n    {\n        type            wall;"), std::string::npos)
      << boundary;
  EXPECT_NE(boundary.find("    inlet\n    {\n        type            patch;"), std::string::npos)
      << boundary;
  EXPECT_NE(boundary.find("    outlet_3\n    {\n        type            patch;"), std::string::npos)
      << boundary;
  // Replaced as a whole on a second write; no temporary folder left beside it.
  write_openfoam(m, dir, 2);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir).parent_path())) (void)e, ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(WriteOpenFoamBadInput, InletAndMesh) {
  const TetMesh& m = test::small_cylinder_mesh();
  EXPECT_THROW(foam_mesh(m, 1), InvalidInput);  // the wall cannot be the inlet
  EXPECT_THROW(foam_mesh(m, 9), InvalidInput);  // no such id
  TetMesh empty;
  EXPECT_THROW(foam_mesh(empty, -1), InvalidInput);
}

}  // namespace
}  // namespace arbor
