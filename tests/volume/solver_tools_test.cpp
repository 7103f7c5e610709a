// The meshes checked by the solvers' own tools (issue 15): OpenFOAM's checkMesh on the
// written case and on gmshToFoam's conversion of mesh.msh, and dolfinx reading mesh.msh.
// The cases are made once by make_solver_cases.sh (CTest fixture "solver_cases").
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Shell {
  int status = -1;
  std::string out;
};

// Runs a shell command with stderr merged into stdout.
Shell run(const std::string& cmd) {
  Shell r;
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// A Debian tool the test needs: a missing one is a failure naming its package.
bool have_tool(const std::string& exe, const std::string& package) {
  if (run("command -v " + exe).status == 0) return true;
  ADD_FAILURE() << exe << " not found: install the Debian package " << package
                << " (scripts/install-deps.sh does, in its solver-tools group)";
  return false;
}

// Debian's openfoam needs its project folder for the global etc/controlDict.
void openfoam_env() {
  if (!std::getenv("WM_PROJECT_DIR")) ::setenv("WM_PROJECT_DIR", "/usr/share/openfoam", 1);
}

fs::path case_dir(const std::string& name) { return fs::path(ARBOR_SOLVER_CASES) / name; }

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) {
    ADD_FAILURE() << p << ": missing (did the fixture volume_solver_cases run?)";
    return json::object();
  }
  return json::parse(in);
}

// The patch names the outlets report implies: wall, inlet, outlet_<id>.
std::set<std::string> expected_patches(const json& outlets) {
  std::set<std::string> names{"wall"};
  for (const auto& o : outlets["outlets"])
    names.insert(o["role"] == "inlet" ? std::string("inlet")
                                      : "outlet_" + std::to_string(o["id"].get<int>()));
  return names;
}

// The patch names of a polyMesh boundary file.
std::set<std::string> patch_names(const fs::path& boundary) {
  std::ifstream in(boundary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::set<std::string> names;
  const std::regex re(R"(\n\s+([A-Za-z_][A-Za-z0-9_]*)\s*\n\s*\{)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it)
    names.insert((*it)[1]);
  return names;
}

// checkMesh's verdict: "Mesh OK.", no failed check, no severely non-orthogonal face; and
// its maximum non-orthogonality and skewness are the ones mesh-quality.json says (when
// `quality` is given: the same mesh).
void expect_check_mesh_ok(const fs::path& foam_case, size_t patches,
                          const json* quality = nullptr) {
  const Shell r = run("checkMesh -case '" + foam_case.string() + "'");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("\nMesh OK."), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("***"), std::string::npos) << "a failed check:\n" << r.out;
  EXPECT_EQ(r.out.find("severely non-orthogonal"), std::string::npos) << r.out;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(r.out, m, std::regex(R"(Mesh non-orthogonality Max: ([0-9.eE+-]+))")))
      << r.out;
  EXPECT_LT(std::stod(m[1]), 70.0);
  if (quality) {
    const json& of = (*quality)["openfoam"];
    const double ortho = of["max_non_orthogonality_deg"];
    EXPECT_NEAR(std::stod(m[1]), ortho, 1e-6 * ortho) << "non-orthogonality";
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(Max skewness = ([0-9.eE+-]+))")))
        << r.out;
    const double skew = of["max_skewness"];
    EXPECT_NEAR(std::stod(m[1]), skew, 1e-6 * skew) << "skewness";
  }
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(boundary patches: (\d+))"))) << r.out;
  EXPECT_EQ(std::stoul(m[1]), patches);
  std::fprintf(stderr, "checkMesh %s: Mesh OK, max non-orthogonality %s\n", foam_case.c_str(),
               std::regex_search(r.out, m, std::regex(R"(non-orthogonality Max: ([0-9.]+))"))
                   ? m[1].str().c_str()
                   : "?");
}

class SolverCase : public testing::TestWithParam<std::string> {
 protected:
  fs::path dir() const { return case_dir(GetParam()); }
  json outlets() const { return read_json(dir() / "outlets.json"); }
};

TEST_P(SolverCase, CheckMeshOnTheOpenFoamCase) {
  if (!have_tool("checkMesh", "openfoam")) return;
  openfoam_env();
  const json o = outlets();
  const std::set<std::string> want = expected_patches(o);
  EXPECT_EQ(patch_names(dir() / "openfoam" / "constant" / "polyMesh" / "boundary"), want);
  const json q = read_json(dir() / "mesh-quality.json");
  expect_check_mesh_ok(dir() / "openfoam", want.size(), &q);
}

// gmshToFoam and dolfinx read mesh.msh of the demo only: on the 1.6 M-tet phantom each
// takes about two minutes (measured 117 s and 116 s beside the rest of the suite), which
// the suite's time budget does not allow; checkMesh and the quality bars cover it.
class MshCase : public SolverCase {};

TEST_P(MshCase, GmshToFoamOfMeshMshThenCheckMesh) {
  if (!have_tool("gmshToFoam", "openfoam") || !have_tool("checkMesh", "openfoam")) return;
  openfoam_env();
  const fs::path c = fs::path(ARBOR_SOLVER_CASES) / ("gmshToFoam-" + GetParam());
  fs::remove_all(c);
  fs::create_directories(c / "system");
  for (const char* f : {"controlDict", "fvSchemes", "fvSolution"})
    fs::copy_file(dir() / "openfoam" / "system" / f, c / "system" / f);
  const Shell r =
      run("gmshToFoam -case '" + c.string() + "' '" + (dir() / "mesh.msh").string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::set<std::string> want = expected_patches(outlets());
  EXPECT_EQ(patch_names(c / "constant" / "polyMesh" / "boundary"), want);
  expect_check_mesh_ok(c, want.size());
}

TEST_P(MshCase, DolfinxReadsMeshMshFacetAreasEqualCapAreas) {
  if (!have_tool("/usr/bin/python3", "python3")) return;
  const Shell r =
      run("/usr/bin/python3 '" ARBOR_DOLFINX_SCRIPT "' '" + (dir() / "mesh.msh").string() + "'");
  ASSERT_EQ(r.status, 0) << "dolfinx (python3-dolfinx, python3-gmsh, libgmsh-dev) failed:\n"
                         << r.out;
  std::map<int, double> area;
  long long cells = -1;
  std::istringstream is(r.out);
  for (std::string line; std::getline(is, line);) {
    std::smatch m;
    if (std::regex_match(line, m, std::regex(R"((\d+) ([0-9.eE+-]+) (\d+))")))
      area[std::stoi(m[1])] = std::stod(m[2]);
    if (std::regex_match(line, m, std::regex(R"(cells (\d+))"))) cells = std::stoll(m[1]);
  }
  const json q = read_json(dir() / "mesh-quality.json");
  EXPECT_EQ(cells, q["tets"].get<long long>());
  const json o = outlets();
  ASSERT_EQ(area.size(), o["outlets"].size() + 1) << r.out;  // the wall and every outlet
  EXPECT_GT(area[1], 0.0);
  for (const auto& out : o["outlets"]) {
    const int id = out["id"];
    const double want = out["area"];
    ASSERT_TRUE(area.count(id)) << "no facet tag " << id;
    EXPECT_NEAR(area[id], want, 1e-6 * want) << "outlet " << id;
  }
}

TEST_P(SolverCase, QualityBars) {
  const json q = read_json(dir() / "mesh-quality.json");
  EXPECT_GE(q["min_dihedral_deg"].get<double>(), 10.0);
  EXPECT_EQ(q["tets_below_10_deg"].get<long long>(), 0);
  EXPECT_EQ(q["openfoam"]["severely_non_orthogonal_faces"].get<long long>(), 0);
  EXPECT_LT(q["openfoam"]["max_non_orthogonality_deg"].get<double>(), 70.0);
  EXPECT_LT(q["openfoam"]["max_skewness"].get<double>(), 4.0);
  EXPECT_EQ(q["frame"], "LPS");
  EXPECT_EQ(read_json(dir() / "report.json")["frame"], "LPS");
  std::fprintf(stderr, "%s: %lld tets, min dihedral %.3f deg, max non-orthogonality %.2f deg\n",
               GetParam().c_str(), q["tets"].get<long long>(), q["min_dihedral_deg"].get<double>(),
               q["openfoam"]["max_non_orthogonality_deg"].get<double>());
}

TEST(SolverCases, PhantomHasAtLeastAHundredOutlets) {
  const json o = read_json(case_dir("p108") / "outlets.json");
  EXPECT_GE(o["outlets"].size(), 100u);
}

INSTANTIATE_TEST_SUITE_P(Cases, SolverCase, testing::Values("demo", "p108"),
                         [](const testing::TestParamInfo<std::string>& i) { return i.param; });
INSTANTIATE_TEST_SUITE_P(Cases, MshCase, testing::Values("demo"),
                         [](const testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
