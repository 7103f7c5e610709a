#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "workflows/config.h"

namespace fs = std::filesystem;
using namespace arbor;
using nlohmann::json;

namespace {
fs::path dir() {
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "config";
  fs::create_directories(d);
  std::ofstream(d / "scan.nii.gz") << "x";
  return d;
}
std::string error_of(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    load_workflow_text(yaml, dir().string(), "wf.yaml", sets);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(WorkflowConfig, DefaultsFilledAndPathsRelativeToFile) {
  const json c = load_workflow_text("input: scan.nii.gz\nsurface: {smoothing: {iterations: 5}}\n",
                                    dir().string(), "wf.yaml");
  EXPECT_EQ(c["input"], (dir() / "scan.nii.gz").lexically_normal().string());
  EXPECT_EQ(c["surface"]["smoothing"]["iterations"], 5);
  EXPECT_EQ(c["surface"]["smoothing"]["method"], "volume_conserving");
  EXPECT_DOUBLE_EQ(c["surface"]["smoothing"]["relaxation"].get<double>(), 0.5);
  EXPECT_TRUE(c["segmentation"]["lower"].is_null());
  EXPECT_EQ(c["segmentation"]["largest_component"], true);
}

TEST(WorkflowConfig, UnknownKeyNamesLineAndSuggests) {
  const std::string e = error_of("input: scan.nii.gz\nsurface:\n  smothing: {iterations: 5}\n");
  EXPECT_EQ(e, "wf.yaml:3: surface.smothing: unknown key (did you mean 'surface.smoothing'?)");
  EXPECT_EQ(error_of("inptu: scan.nii.gz\n").substr(0, 55),
            "wf.yaml:1: inptu: unknown key (did you mean 'input'?)\nw");
}

TEST(WorkflowConfig, WrongTypesAndRangesOneLineEach) {
  const std::string e = error_of(
      "input: scan.nii.gz\n"
      "surface:\n"
      "  smoothing:\n"
      "    iterations: many\n"
      "    relaxation: 3\n"
      "    method: gaussian\n"
      "segmentation: {seeds: [[1, 2]], fill_holes: maybe}\n");
  EXPECT_NE(e.find("wf.yaml:4: surface.smoothing.iterations: expected a whole number, got 'many'"), std::string::npos) << e;
  EXPECT_NE(e.find("wf.yaml:5: surface.smoothing.relaxation: value 3 is out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("wf.yaml:6: surface.smoothing.method: 'gaussian' is not one of"), std::string::npos) << e;
  EXPECT_NE(e.find("wf.yaml:7: segmentation.seeds: expected a list of points"), std::string::npos) << e;
  EXPECT_NE(e.find("wf.yaml:7: segmentation.fill_holes: expected true or false"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 4) << e;  // five lines
}

TEST(WorkflowConfig, MissingInputIsReported) {
  EXPECT_NE(error_of("output_dir: out\n").find("input: missing"), std::string::npos);
  EXPECT_NE(error_of("input: nothere.nii\n").find("wf.yaml:1: input: "), std::string::npos);
  EXPECT_NE(error_of("input: [1, 2\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of("- a\n- b\n").find("must be a mapping"), std::string::npos);
}

TEST(WorkflowConfig, SetOverridesAnyKey) {
  const json c = load_workflow_text("input: scan.nii.gz\n", dir().string(), "wf.yaml",
                                    {"surface.smoothing.iterations=7", "segmentation.seeds=[[1,2,3]]",
                                     "segmentation.lower=100"});
  EXPECT_EQ(c["surface"]["smoothing"]["iterations"], 7);
  EXPECT_EQ(c["segmentation"]["seeds"], json::parse("[[1.0,2.0,3.0]]"));
  EXPECT_DOUBLE_EQ(c["segmentation"]["lower"].get<double>(), 100.0);
  EXPECT_EQ(error_of("input: scan.nii.gz\n", {"surface.smoothing.iteration=7"}),
            "--set: surface.smoothing.iteration: unknown key (did you mean 'surface.smoothing.iterations'?)");
  EXPECT_EQ(error_of("input: scan.nii.gz\n", {"surface.smoothing.iterations=x"}),
            "--set: surface.smoothing.iterations: expected a whole number, got 'x'");
}

TEST(WorkflowConfig, LowerAboveUpper) {
  EXPECT_NE(error_of("input: scan.nii.gz\nsegmentation: {lower: 5, upper: 1}\n").find("segmentation.lower: lower threshold is above"),
            std::string::npos);
}

TEST(WorkflowConfig, DidYouMean) {
  EXPECT_EQ(did_you_mean("outptu_dir", {"input", "output_dir"}), "output_dir");
  EXPECT_EQ(did_you_mean("zzzzzz", {"input", "output_dir"}), "");
}

TEST(WorkflowConfig, SeedCurvatureRatioDefaultAndRange) {
  const json c = load_workflow_text("input: scan.nii.gz\n", dir().string(), "wf.yaml");
  EXPECT_DOUBLE_EQ(c["outlets"]["seed_curvature_ratio"].get<double>(), 0.15);
  const json d = load_workflow_text("input: scan.nii.gz\noutlets: {seed_curvature_ratio: 0}\n",
                                    dir().string(), "wf.yaml");
  EXPECT_DOUBLE_EQ(d["outlets"]["seed_curvature_ratio"].get<double>(), 0.0);
  const std::string e = error_of("input: scan.nii.gz\noutlets: {seed_curvature_ratio: 1.5}\n");
  EXPECT_NE(e.find("wf.yaml:2: outlets.seed_curvature_ratio: value 1.5 is out of range"), std::string::npos) << e;
}
