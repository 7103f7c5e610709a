// The OpenFOAM polyMesh: face order, orientation, patches, files.
#include "volume/write_openfoam.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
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

// The corners of tet t other than corner `local`, sorted.
std::array<int32_t, 3> sorted_face(const TetMesh& m, int32_t t, int local) {
  std::array<int32_t, 3> f{m.tets[t][(local + 1) % 4], m.tets[t][(local + 2) % 4],
                           m.tets[t][(local + 3) % 4]};
  std::sort(f.begin(), f.end());
  return f;
}

TEST(FoamMesh, InternalFacesAreThoseTheTwoTetsShare) {
  const TetMesh& m = test::small_cylinder_mesh();
  const FoamMesh fm = foam_mesh(m, 3);
  // Brute force: for every pair of tets owner < neighbour sharing three corners, the
  // face must be listed once, between those two tets.
  std::map<std::array<int32_t, 3>, std::vector<int32_t>> tets_of;
  for (int32_t t = 0; t < m.num_tets(); ++t)
    for (int i = 0; i < 4; ++i) tets_of[sorted_face(m, t, i)].push_back(t);
  std::map<std::pair<int32_t, int32_t>, std::array<int32_t, 3>> expected;
  for (const auto& [face, ts] : tets_of) {
    ASSERT_LE(ts.size(), 2u);
    if (ts.size() == 2) expected[{ts[0], ts[1]}] = face;
  }
  ASSERT_EQ(fm.neighbour.size(), expected.size());
  size_t f = 0;
  for (const auto& [pair, face] : expected) {  // std::map: by owner, then neighbour
    EXPECT_EQ(fm.owner[f], pair.first) << f;
    EXPECT_EQ(fm.neighbour[f], pair.second) << f;
    std::array<int32_t, 3> got = fm.faces[f];
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, face) << f;
    ++f;
  }
}

TEST(FoamMesh, SameForAnyThreadCount) {
  const TetMesh& m = test::small_cylinder_mesh();
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const FoamMesh a = foam_mesh(m, 2);
  omp_set_num_threads(2);
  const FoamMesh b = foam_mesh(m, 2);
  omp_set_num_threads(saved);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.owner, b.owner);
  EXPECT_EQ(a.neighbour, b.neighbour);
}

TEST(FoamMesh, FaceOfThreeTetsIsInvalidInput) {
  // Three tets on the triangle (0, 1, 2): a face shared by more than two tets.
  TetMesh m;
  m.points = {Vec3(0, 0, 0), Vec3(1, 0, 0),  Vec3(0, 1, 0),
              Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(0.2, 0.2, 2)};
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}};
  try {
    foam_mesh(m, -1);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), "openfoam: a face is shared by 3 tets (tet 0)");
  }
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
