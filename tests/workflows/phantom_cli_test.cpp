// `arbormesh phantom` options for the end shapes, anisotropic voxels and label noise.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "segmentation/image_io.h"

namespace fs = std::filesystem;
using namespace arbor;

namespace {

struct CliResult {
  int status = -1;
  std::string out, err;
};

CliResult run(const std::string& args) {
  const fs::path base = fs::path(ARBOR_TEST_TMP) / ("phantom-cli-" + std::to_string(::getpid()));
  const std::string cmd = std::string(ARBORMESH_EXE) + " " + args + " > " + base.string() +
                          ".out 2> " + base.string() + ".err";
  const int rc = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream o(base.string() + ".out"), e(base.string() + ".err");
  r.out.assign(std::istreambuf_iterator<char>(o), {});
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "phantom_cli" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(PhantomCli, EndShapesAnisotropicVoxelsAndLabelNoise) {
  const fs::path d = scratch("shapes");
  const std::string mask = (d / "mask.nii.gz").string(), truth = (d / "truth.json").string();
  const CliResult r =
      run("phantom -o " + mask + " --binary --truth " + truth +
          " --generations 3 --seed 4 --stub-share 0.5 --flat-end-share 0.5 --root-end flared"
          " --spacing 0.2,0.25,0.3 --label-noise 0.1 --length-factor 6");
  ASSERT_EQ(r.status, 0) << r.err;
  const MaskImage m = read_mask(mask);
  EXPECT_NEAR(m.geometry.spacing.x(), 0.2, 1e-6);
  EXPECT_NEAR(m.geometry.spacing.y(), 0.25, 1e-6);
  EXPECT_NEAR(m.geometry.spacing.z(), 0.3, 1e-6);
  std::ifstream in(truth);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["tips"].size(), 9u);
  EXPECT_EQ(j["tips"][0]["kind"], "flared");
  EXPECT_EQ(j["tips"][0]["flat"], true);
  int stubs = 0, flats = 0;
  for (const auto& t : j["tips"]) {
    const std::string k = t["kind"];
    stubs += k == "stub" || k == "tapered_stub";
    flats += t["flat"].get<bool>();
  }
  EXPECT_GT(stubs, 0);
  EXPECT_GT(flats, 1);
  // The same without noise differs (the noise flipped voxels), and the noise is seeded.
  const std::string clean = (d / "clean.nii.gz").string(), again = (d / "again.nii.gz").string();
  const std::string common =
      " --binary --generations 3 --seed 4 --stub-share 0.5 --flat-end-share 0.5 --root-end flared"
      " --spacing 0.2,0.25,0.3 --length-factor 6";
  ASSERT_EQ(run("phantom -o " + clean + common).status, 0);
  ASSERT_EQ(run("phantom -o " + again + common + " --label-noise 0.1").status, 0);
  EXPECT_NE(read_mask(clean).voxels, m.voxels);
  EXPECT_EQ(read_mask(again).voxels, m.voxels);
  // One spacing for every axis still works.
  const std::string iso = (d / "iso.nii.gz").string();
  ASSERT_EQ(run("phantom -o " + iso + " --binary --generations 1 --spacing 0.3").status, 0);
  EXPECT_NEAR(read_mask(iso).geometry.spacing.z(), 0.3, 1e-6);
}

TEST(PhantomCli, BadOptionsAreOneLineExit2) {
  const fs::path d = scratch("bad");
  const std::string o = " -o " + (d / "x.nii.gz").string();
  struct Case {
    std::string args, message;
  };
  for (const Case& c :
       {Case{"--spacing 0.2,0.3",
             "arbormesh: error: --spacing: '0.2,0.3' is not a voxel size X or X,Y,Z\n"},
        Case{"--spacing 0.2,a,0.3",
             "arbormesh: error: --spacing: '0.2,a,0.3' is not a voxel size X or X,Y,Z\n"},
        Case{"--root-end square",
             "arbormesh: error: --root-end: 'square' is not an end shape (round, flat, flared or "
             "bulbous)\n"},
        Case{"--stub-share 0.7 --flat-end-share 0.7",
             "arbormesh: error: phantom: stub_share + flat_end_share = 1.4 must be ≤ 1\n"},
        Case{"--label-noise 0.9",
             "arbormesh: error: phantom: label_noise = 0.9 must be in [0, 0.5]\n"},
        Case{"--spacing 0.2,0,0.2",
             "arbormesh: error: phantom: spacing_xyz = 0.2,0,0.2 must be positive on every axis "
             "(or all zero)\n"}}) {
    const CliResult r = run("--quiet phantom" + o + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_EQ(r.err, c.message) << c.args;
  }
  EXPECT_FALSE(fs::exists(d / "x.nii.gz"));
  // --help lists the new options.
  const CliResult h = run("phantom --help");
  EXPECT_EQ(h.status, 0);
  for (const char* opt :
       {"--stub-share", "--stub-min-radii", "--stub-max-radii", "--stub-taper-share",
        "--stub-taper", "--flat-end-share", "--flare-ratio", "--bulb-ratio", "--root-end",
        "--label-noise", "--spacing", "--length-factor"})
    EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
}
