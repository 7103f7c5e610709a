// End-to-end tests of the arbormesh executable: exit codes, one-line errors, no partial
// outputs, and the demo on the built-in phantom.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/mesh_check.h"
#include "core/select.h"
#include "core/shapes.h"
#include "segmentation/image_io.h"
#include "surface/mesh_io.h"

namespace fs = std::filesystem;
using namespace arbor;

namespace {

struct CliRun {
  int status = -1;
  std::string err;  // stderr
};

// Runs arbormesh with `args`, capturing stderr.
CliRun run(const std::string& args) {
  const fs::path errf =
      fs::path(ARBOR_TEST_TMP) / ("stderr-" + std::to_string(::getpid()) + ".txt");
  const std::string cmd =
      std::string(ARBORMESH_EXE) + " " + args + " 2> " + errf.string() + " > /dev/null";
  const int rc = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(errf);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "cli" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Lines of stderr that are errors (progress lines may precede them).
int count_error_lines(const std::string& s) {
  int n = 0;
  for (size_t p = s.find("arbormesh: error: "); p != std::string::npos;
       p = s.find("arbormesh: error: ", p + 1))
    ++n;
  return n;
}

// No file left under the folder other than `allowed` (temporary names included).
std::vector<std::string> files_in(const fs::path& d) {
  std::vector<std::string> v;
  for (auto& e : fs::directory_iterator(d)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

TEST(Cli, VersionAndHelp) {
  EXPECT_EQ(run("--version").status, 0);
  EXPECT_EQ(run("segment --help").status, 0);
  EXPECT_EQ(run("").status, 2);  // a command is required
  const CliRun r = run("frobnicate");
  EXPECT_EQ(r.status, 2);
}

TEST(Cli, MissingInputIsExit2WithOneLine) {
  const fs::path d = scratch("missing");
  const CliRun r =
      run("segment " + (d / "nope.nii.gz").string() + " -o " + (d / "m.nii.gz").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_error_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("nope.nii.gz"), std::string::npos) << r.err;
  EXPECT_TRUE(files_in(d).empty());
}

TEST(Cli, UnsupportedExtensionIsExit2) {
  const fs::path d = scratch("ext");
  std::ofstream(d / "image.xyz") << "not an image";
  const CliRun r =
      run("segment " + (d / "image.xyz").string() + " -o " + (d / "m.nii.gz").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("image.xyz"), std::string::npos) << r.err;
  EXPECT_EQ(files_in(d), std::vector<std::string>{"image.xyz"});
}

TEST(Cli, PhantomSegmentSurfaceChain) {
  const fs::path d = scratch("chain");
  const std::string img = (d / "ph.nii.gz").string(), mask = (d / "mask.nii.gz").string(),
                    surf = (d / "surf.vtp").string(), truth = (d / "truth.json").string();
  ASSERT_EQ(run("phantom -o " + img + " --truth " + truth + " --generations 1 --seed 3").status, 0);
  std::ifstream tin(truth);
  const auto tj = nlohmann::json::parse(tin);
  EXPECT_EQ(tj["tips"].size(), 3u);
  const CliRun s = run("segment " + img + " -o " + mask);
  ASSERT_EQ(s.status, 0) << s.err;
  const CliRun f = run("surface " + mask + " -o " + surf + " --smoothing-iterations 10");
  ASSERT_EQ(f.status, 0) << f.err;
  const TriMesh m = read_surface(surf);
  const MeshReport rep = check_mesh(m, surf);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.outward);
  EXPECT_EQ(rep.components, 1);
  EXPECT_EQ(rep.euler, 2);
  // Quiet runs print nothing.
  EXPECT_EQ(run("--quiet surface " + mask + " -o " + (d / "s2.vtp").string()).err, "");
}

TEST(Cli, AllZeroMaskIsExit3AndLeavesNoOutput) {
  const fs::path d = scratch("zero");
  MaskImage z;
  z.geometry.size = {8, 8, 8};
  z.voxels.assign(512, 0);
  write_mask(z, (d / "zero.nii.gz").string());
  const CliRun r = run("surface " + (d / "zero.nii.gz").string() + " -o " + (d / "s.vtp").string());
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_EQ(count_error_lines(r.err), 1) << r.err;
  EXPECT_EQ(files_in(d), std::vector<std::string>{"zero.nii.gz"});
}

// A label of two separate objects and a speck: `surface` keeps the largest component, as
// documented, and says what it left out (largest first, where, what share of the kept
// one's area) instead of dropping a second tree in silence.
TEST(Cli, SurfaceSaysWhichComponentsItLeftOut) {
  const fs::path d = scratch("left-out");
  MaskImage m;
  m.geometry.size = {40, 20, 20};
  m.voxels.assign(40 * 20 * 20, 0);
  auto box = [&](int x0, int x1, int y0, int y1, int z0, int z1) {
    for (int z = z0; z < z1; ++z)
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) m.voxels[m.geometry.index(x, y, z)] = 1;
  };
  box(2, 18, 2, 18, 2, 18);     // the kept object: 16 voxels a side
  box(24, 32, 6, 14, 6, 14);    // a second object: 8 a side, a quarter of its area
  box(36, 37, 10, 11, 10, 11);  // a speck
  write_mask(m, (d / "two.nii.gz").string());
  const std::string out = (d / "s.vtp").string();
  const CliRun r = run("surface " + (d / "two.nii.gz").string() + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("the largest of its 3 components kept (surface.largest_component), 2 "
                       "left out: at (27.5"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(check_mesh(read_surface(out), "kept").components, 1);
  // Turned off, all three are kept (the outlet stage leaves out islands among them).
  const CliRun all =
      run("surface " + (d / "two.nii.gz").string() + " -o " + out + " --no-largest-component");
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_EQ(all.err.find("left out"), std::string::npos) << all.err;
  EXPECT_EQ(check_mesh(read_surface(out), "all").components, 3);
  // A cavity inside an object, kept so, faces inward: refused, saying so.
  box(6, 10, 6, 10, 6, 10);
  for (int z = 7; z < 9; ++z)
    for (int y = 7; y < 9; ++y)
      for (int x = 7; x < 9; ++x) m.voxels[m.geometry.index(x, y, z)] = 0;
  write_mask(m, (d / "cavity.nii.gz").string());
  const CliRun cav =
      run("surface " + (d / "cavity.nii.gz").string() + " -o " + out + " --no-largest-component");
  EXPECT_EQ(cav.status, 3) << cav.err;
  EXPECT_NE(cav.err.find("faces inward (the surface of a cavity"), std::string::npos) << cav.err;
  std::fill(m.voxels.begin(), m.voxels.end(), 0);
  box(2, 18, 2, 18, 2, 18);
  write_mask(m, (d / "one.nii.gz").string());
  const CliRun one = run("surface " + (d / "one.nii.gz").string() + " -o " + out);
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(one.err.find("left out"), std::string::npos) << one.err;
}

TEST(Cli, SeedOutsideImageIsExit2) {
  const fs::path d = scratch("seed");
  const std::string img = (d / "ph.nii.gz").string();
  ASSERT_EQ(run("--quiet phantom -o " + img + " --generations 1").status, 0);
  const CliRun r = run("segment " + img + " -o " + (d / "m.nii.gz").string() + " --seed 1e4,0,0");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("seed"), std::string::npos) << r.err;
  EXPECT_EQ(files_in(d), std::vector<std::string>{"ph.nii.gz"});
  EXPECT_EQ(run("segment " + img + " -o " + (d / "m.nii.gz").string() + " --seed 1,2").status, 2);
}

TEST(Cli, OutputMayNotOverwriteInput) {
  const fs::path d = scratch("overwrite");
  const std::string img = (d / "ph.nii.gz").string();
  ASSERT_EQ(run("--quiet phantom -o " + img + " --generations 1").status, 0);
  const auto size = fs::file_size(img);
  EXPECT_EQ(run("segment " + img + " -o " + img).status, 2);
  EXPECT_EQ(fs::file_size(img), size);
}

TEST(Cli, DemoProducesMaskAndClosedSmoothedSurface) {
  const fs::path d = scratch("demo");
  const CliRun r = run("demo " + d.string());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f :
       {"phantom.nii.gz", "phantom-truth.json", "demo.yaml", "mask.nii.gz", "surface.vtp",
        "capped.vtp", "outlets.json", "mesh.vtu", "mesh.msh",
        "mesh-complete/mesh-complete.exterior.vtp", "mesh-quality.json", "report.json"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  const TriMesh m = read_surface((d / "surface.vtp").string());
  const MeshReport rep = check_mesh(m, "demo surface");
  EXPECT_TRUE(rep.closed && rep.outward);
  EXPECT_EQ(rep.components, 1);
  // The smoothed surface encloses the mask's volume within 3 %, and the phantom's analytic
  // volume within 8 %: the image blur (σ = 0.3 mm) moves the half-maximum contour of the
  // 1 mm end tubes inwards by about σ²/(2R), some 5 % of the tree's volume.
  const MaskImage mask = read_mask((d / "mask.nii.gz").string());
  int64_t voxels = 0;
  for (uint8_t v : mask.voxels) voxels += v != 0;
  EXPECT_NEAR(rep.volume / (voxels * mask.geometry.voxel_volume()), 1.0, 0.03);
  std::ifstream tin(d / "phantom-truth.json");
  const auto truth = nlohmann::json::parse(tin);
  EXPECT_NEAR(rep.volume / truth["volume_mm3"].get<double>(), 0.95, 0.03);
  // Every tip of the phantom became one outlet of the capped surface.
  const TriMesh capped = read_surface((d / "capped.vtp").string());
  EXPECT_TRUE(check_mesh(capped, "capped").closed);
  EXPECT_EQ(*std::max_element(capped.face_labels.begin(), capped.face_labels.end()),
            static_cast<int32_t>(truth["tips"].size()) + 1);
  // One line per stage start and end on stderr.
  EXPECT_NE(r.err.find("segment"), std::string::npos);
  EXPECT_NE(r.err.find("surface"), std::string::npos);
}

// Running outlets on its own capped output keeps every cap: same ids, places and areas,
// and not one triangle added (nothing capped twice).
TEST(Cli, OutletsOnItsOwnOutputFindsTheSameOutlets) {
  const fs::path d = scratch("again");
  const std::string img = (d / "ph.nii.gz").string(), mask = (d / "m.nii.gz").string(),
                    surf = (d / "s.vtp").string(), cap1 = (d / "c1.vtp").string(),
                    cap2 = (d / "c2.vtp").string();
  ASSERT_EQ(run("--quiet phantom -o " + img + " --generations 2 --seed 5").status, 0);
  ASSERT_EQ(run("--quiet segment " + img + " -o " + mask + " --lower 200").status, 0);
  ASSERT_EQ(run("--quiet surface " + mask + " -o " + surf).status, 0);
  ASSERT_EQ(run("--quiet outlets " + surf + " -o " + cap1 + " --report " + (d / "o1.json").string())
                .status,
            0);
  const CliRun again =
      run("outlets " + cap1 + " -o " + cap2 + " --report " + (d / "o2.json").string());
  ASSERT_EQ(again.status, 0) << again.err;
  std::ifstream i1(d / "o1.json"), i2(d / "o2.json");
  const auto a = nlohmann::json::parse(i1), b = nlohmann::json::parse(i2);
  ASSERT_EQ(a["outlets"].size(), 5u);
  ASSERT_EQ(b["outlets"].size(), a["outlets"].size());
  for (size_t k = 0; k < a["outlets"].size(); ++k) {
    const auto &o = a["outlets"][k], &p = b["outlets"][k];
    EXPECT_EQ(o["id"], p["id"]);
    EXPECT_EQ(o["role"], p["role"]);
    const Eigen::Vector3d c1(o["center"][0], o["center"][1], o["center"][2]);
    const Eigen::Vector3d c2(p["center"][0], p["center"][1], p["center"][2]);
    const Eigen::Vector3d n1(o["normal"][0], o["normal"][1], o["normal"][2]);
    const Eigen::Vector3d n2(p["normal"][0], p["normal"][1], p["normal"][2]);
    EXPECT_LT((c1 - c2).norm(), 0.1 * o["radius"].get<double>()) << "outlet " << o["id"];
    EXPECT_GT(n1.dot(n2), std::cos(2.0 * M_PI / 180)) << "outlet " << o["id"];
    EXPECT_NEAR(o["area"].get<double>(), p["area"].get<double>(), 1e-9 * o["area"].get<double>());
  }
  EXPECT_EQ(read_surface(cap1).num_triangles(), read_surface(cap2).num_triangles());
}

// Open-ended input (the shared VMTK aorta with its three ends clipped open): `outlets`
// caps each hole, and `run` from that surface meshes it.
TEST(Cli, OpenEndedSurfaceBecomesOutletsAndAMesh) {
  const fs::path data = fs::path(ARBOR_DATA_DIR) / "vmtk-aorta" / "aorta-surface-open-ends.stl";
  if (!fs::exists(data))
    GTEST_SKIP() << "no real data at " << data << " (../shared/data is absent)";
  const fs::path d = scratch("open-ends");
  const CliRun r = run("--quiet outlets " + data.string() + " -o " + (d / "c.vtp").string() +
                       " --report " + (d / "o.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(d / "o.json");
  const auto o = nlohmann::json::parse(in);
  EXPECT_EQ(o["outlets"].size(), 3u);
  EXPECT_EQ(o["summary"]["n_open_ends"], 3);
  EXPECT_TRUE(check_mesh(read_surface((d / "c.vtp").string()), "capped").closed);
  std::ofstream(d / "w.yaml") << "surface: {input: " << data.string() << "}\n"
                              << "output_dir: " << (d / "out").string() << "\n"
                              << "volume: {edge_length: 1.5, formats: [msh]}\n";
  const CliRun w = run("--quiet run " + (d / "w.yaml").string());
  ASSERT_EQ(w.status, 0) << w.err;
  std::ifstream min(d / "out" / "mesh.msh");
  const std::string msh((std::istreambuf_iterator<char>(min)), std::istreambuf_iterator<char>());
  for (const char* name : {"\"wall\"", "\"inlet\"", "\"outlet_3\"", "\"outlet_4\"", "\"fluid\""})
    EXPECT_NE(msh.find(name), std::string::npos) << name;
}

// A hole in the side of a wall cannot be an outlet: exit 2, one line naming its position,
// no output written.
TEST(Cli, HoleInTheSideOfAWallIsExit2NamingIt) {
  const fs::path d = scratch("wall-hole");
  TriMesh caps = make_capsule(1.0, 10.0, 32);
  std::vector<char> keep(caps.triangles.size(), 1);
  for (int32_t t = 0; t < caps.num_triangles(); ++t) {
    const Tri& f = caps.triangles[t];
    const Vec3 c = (caps.points[f[0]] + caps.points[f[1]] + caps.points[f[2]]) / 3.0;
    keep[t] = (c - Vec3(1.0, 0, 5.0)).norm() > 0.4;
  }
  write_surface(select_triangles(caps, keep), (d / "holed.stl").string());
  const CliRun r = run("outlets " + (d / "holed.stl").string() + " -o " + (d / "c.vtp").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_error_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("holed.stl: hole at (0.96"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a hole in the side of a wall"), std::string::npos) << r.err;
  EXPECT_EQ(files_in(d), std::vector<std::string>{"holed.stl"});
}

// An STL with islands beside the vessel (a closed blob, and an open fragment whose holes
// could not be outlets): both are left out, named in the report and in one warning line,
// and the vessel is cut and capped as it is alone: one closed component, two outlets.
TEST(Cli, IslandsBesideAVesselAreLeftOutAndNamed) {
  const fs::path d = scratch("islands");
  TriMesh m = make_capsule(1.0, 10.0, 32);
  auto append_at = [&](const TriMesh& b, const Vec3& at) {
    const int32_t base = m.num_vertices();
    for (const Vec3& x : b.points) m.points.push_back(x + at);
    for (const Tri& t : b.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  };
  append_at(make_capsule(0.1, 0.8, 16), Vec3(4.0, 0.0, 5.0));             // area 0.63: 0.8 %
  append_at(make_open_cylinder(0.15, 0.5, 12, 2), Vec3(-4.0, 1.0, 2.0));  // area 0.47
  const std::string in = (d / "vessel.stl").string(), out = (d / "c.vtp").string();
  write_surface(m, in);
  const CliRun r = run("outlets " + in + " -o " + out + " --report " + (d / "o.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("2 of its 3 components left out"), std::string::npos) << r.err;
  std::ifstream is(d / "o.json");
  const auto o = nlohmann::json::parse(is);
  ASSERT_EQ(o["input"]["components_left_out"].size(), 2u);
  const auto& first = o["input"]["components_left_out"][0];  // the larger: the blob
  EXPECT_NEAR(first["center"][0].get<double>(), 4.0, 1e-6);
  EXPECT_NEAR(first["center"][2].get<double>(), 5.4, 1e-6);
  EXPECT_EQ(o["outlets"].size(), 2u);
  EXPECT_EQ(o["summary"]["n_open_ends"], 0);
  const MeshReport capped = check_mesh(read_surface(out), "capped");
  EXPECT_TRUE(capped.closed);
  EXPECT_EQ(capped.components, 1);
}

// Two separate vessels, capped, mesh as two fluid regions: meshed, and said (a warning and
// mesh-quality.json's fluid_regions), since they share no face.
TEST(Cli, SeparateVesselsMeshAsSeparateRegionsAndSaySo) {
  const fs::path d = scratch("two-regions");
  TriMesh m = make_capsule(1.0, 6.0, 24);
  const TriMesh second = make_capsule(1.0, 6.0, 24);
  const int32_t base = m.num_vertices();
  for (const Vec3& x : second.points) m.points.push_back(x + Vec3(4.0, 0.0, 0.0));
  for (const Tri& t : second.triangles)
    m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const std::string in = (d / "two.vtp").string(), out = (d / "c.vtp").string();
  write_surface(m, in);
  ASSERT_EQ(run("--quiet outlets " + in + " -o " + out).status, 0);
  const CliRun r = run("volume " + out + " -o " + (d / "mesh").string() + " --edge-length 0.5");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("the surface has 2 components: the mesh has 2 fluid regions"),
            std::string::npos)
      << r.err;
  std::ifstream q(d / "mesh" / "mesh-quality.json");
  EXPECT_EQ(nlohmann::json::parse(q)["fluid_regions"], 2);
  write_surface(second, in);  // one vessel: one region, no warning
  ASSERT_EQ(run("--quiet outlets " + in + " -o " + out).status, 0);
  const CliRun one = run("volume " + out + " -o " + (d / "one").string() + " --edge-length 0.5");
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(one.err.find("fluid regions"), std::string::npos) << one.err;
  std::ifstream q1(d / "one" / "mesh-quality.json");
  EXPECT_EQ(nlohmann::json::parse(q1)["fluid_regions"], 1);
}

// --quiet and --verbose are taken after the command word too, as before it.
TEST(Cli, VerbosityFlagsAfterTheCommandWord) {
  const fs::path d = scratch("verbosity");
  const std::string surf = (d / "capsule.vtp").string();
  write_surface(make_capsule(1.0, 10.0, 32), surf);
  const std::string cmd = "outlets " + surf + " --tips-only --report " + (d / "tips.json").string();
  const CliRun normal = run(cmd);
  ASSERT_EQ(normal.status, 0) << normal.err;
  ASSERT_FALSE(normal.err.empty());  // progress lines
  for (const std::string& quiet : {cmd + " --quiet", cmd + " -q", "--quiet " + cmd}) {
    const CliRun r = run(quiet);
    EXPECT_EQ(r.status, 0) << quiet << "\n" << r.err;
    EXPECT_EQ(r.err, "") << quiet;
  }
  for (const std::string& verbose : {cmd + " --verbose", "--verbose " + cmd}) {
    const CliRun r = run(verbose);
    EXPECT_EQ(r.status, 0) << verbose << "\n" << r.err;
    EXPECT_GT(r.err.size(), normal.err.size()) << verbose << "\n" << r.err;
  }
  std::ifstream in(d / "tips.json");
  EXPECT_EQ(nlohmann::json::parse(in)["outlets"].size(), 2u);  // the capsule's two ends
}
