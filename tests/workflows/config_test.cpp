#include "workflows/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/errors.h"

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
  EXPECT_NE(e.find("wf.yaml:4: surface.smoothing.iterations: expected a whole number, got 'many'"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("wf.yaml:5: surface.smoothing.relaxation: value 3 is out of range"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("wf.yaml:6: surface.smoothing.method: 'gaussian' is not one of"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("wf.yaml:7: segmentation.seeds: expected a list of points"), std::string::npos)
      << e;
  EXPECT_NE(e.find("wf.yaml:7: segmentation.fill_holes: expected true or false"), std::string::npos)
      << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 4) << e;  // five lines
}

// One test per bad input (docs/errors.md), each with its exact message.
TEST(WorkflowConfigBadInput, MissingInput) {
  EXPECT_EQ(error_of("output_dir: out\n"),
            "wf.yaml: input: missing: give input (an image), segmentation.input (a mask) or "
            "surface.input (a surface)");
}

TEST(WorkflowConfigBadInput, InputNotFound) {
  EXPECT_EQ(error_of("input: nothere.nii\n"),
            "wf.yaml:1: input: " + (dir() / "nothere.nii").string() + ": no such file or folder");
}

TEST(WorkflowConfigBadInput, NotValidYaml) {
  EXPECT_EQ(error_of("input: [1, 2\n"),
            "wf.yaml:2: not valid YAML: end of sequence flow not found");
}

TEST(WorkflowConfigBadInput, NotAMapping) {
  EXPECT_EQ(error_of("- a\n- b\n"),
            "wf.yaml:1: the workflow must be a mapping of keys (input:, output_dir:, …)");
}

TEST(WorkflowConfigBadInput, WrongType) {
  EXPECT_EQ(error_of("input: scan.nii.gz\nsurface: {smoothing: {iterations: many}}\n"),
            "wf.yaml:2: surface.smoothing.iterations: expected a whole number, got 'many'");
}

TEST(WorkflowConfigBadInput, OutOfRange) {
  EXPECT_EQ(error_of("input: scan.nii.gz\nsurface: {smoothing: {relaxation: 3}}\n"),
            "wf.yaml:2: surface.smoothing.relaxation: value 3 is out of range [1e-06, 1]");
}

TEST(WorkflowConfigBadInput, SectionThatIsNotAMapping) {
  EXPECT_EQ(error_of("input: scan.nii.gz\nsurface: 5\n").substr(0, 48),
            "wf.yaml:2: surface: expected a mapping of keys (");
}

TEST(WorkflowConfig, SetOverridesAnyKey) {
  const json c = load_workflow_text(
      "input: scan.nii.gz\n", dir().string(), "wf.yaml",
      {"surface.smoothing.iterations=7", "segmentation.seeds=[[1,2,3]]", "segmentation.lower=100"});
  EXPECT_EQ(c["surface"]["smoothing"]["iterations"], 7);
  EXPECT_EQ(c["segmentation"]["seeds"], json::parse("[[1.0,2.0,3.0]]"));
  EXPECT_DOUBLE_EQ(c["segmentation"]["lower"].get<double>(), 100.0);
  EXPECT_EQ(error_of("input: scan.nii.gz\n", {"surface.smoothing.iteration=7"}),
            "--set: surface.smoothing.iteration: unknown key (did you mean "
            "'surface.smoothing.iterations'?)");
  EXPECT_EQ(error_of("input: scan.nii.gz\n", {"surface.smoothing.iterations=x"}),
            "--set: surface.smoothing.iterations: expected a whole number, got 'x'");
}

TEST(WorkflowConfig, LowerAboveUpper) {
  EXPECT_NE(error_of("input: scan.nii.gz\nsegmentation: {lower: 5, upper: 1}\n")
                .find("segmentation.lower: lower threshold is above"),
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
  EXPECT_NE(e.find("wf.yaml:2: outlets.seed_curvature_ratio: value 1.5 is out of range"),
            std::string::npos)
      << e;
}

// Found by fuzzing (tests/fuzz/workflow_fuzz.cpp) or review; each was a foreign exception
// (exit 3, unclear message) or undefined behaviour before the fix in workflows/config.cpp.
TEST(WorkflowConfigBadInput, KeyThatIsAList) {
  EXPECT_EQ(error_of("input: scan.nii.gz\n[a, b]: 1\n"),
            "wf.yaml:2: a key must be a plain name, got a list");
}

TEST(WorkflowConfigBadInput, NestedKeyThatIsAMapping) {
  EXPECT_EQ(error_of("input: scan.nii.gz\nsurface:\n  {a: 1}: 2\n"),
            "wf.yaml:3: surface: a key must be a plain name, got a mapping");
}

TEST(WorkflowConfigBadInput, NotANumber) {
  EXPECT_EQ(error_of("input: scan.nii.gz\noutlets: {growth_factor: .nan}\n"),
            "wf.yaml:2: outlets.growth_factor: expected a finite number, got '.nan'");
}

TEST(WorkflowConfigBadInput, InfinitePointCoordinate) {
  EXPECT_EQ(error_of("input: scan.nii.gz\nsegmentation: {seeds: [[.inf, 0, 0]]}\n"),
            "wf.yaml:2: segmentation.seeds: expected a list of points [[x, y, z], …]");
}

TEST(WorkflowConfigBadInput, WholeNumberTooLargeToConvert) {
  EXPECT_EQ(error_of("input: scan.nii.gz\nthreads: 1e300\n"),
            "wf.yaml:2: threads: expected a whole number, got '1e300'");
}

TEST(WorkflowConfigBadInput, TextThatIsNotUtf8) {
  EXPECT_EQ(error_of("input: scan.nii.gz\nseries_uid: a\xc3\n"),
            "wf.yaml:2: series_uid: the text is not valid UTF-8");
}

TEST(WorkflowConfigBadInput, KeyWithALineBreakStaysOneLine) {
  // Found by tests/fuzz/workflow_fuzz.cpp: the key was quoted as it was, a two-line message.
  EXPECT_EQ(error_of("input: scan.nii.gz\n\"in\\nput\": 1\n"),
            "wf.yaml:2: in?put: unknown key (did you mean 'input'?)");
}
