// report.html beside report.json: the picture (made without a display), the outlet table,
// the dihedral histogram, and a page without picture (and a warning) when rendering is
// impossible.
#include "workflows/report_html.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/errors.h"
#include "surface/render.h"
#include "workflows/config.h"
#include "workflows/dihedral_histogram.h"
#include "workflows/runner.h"
#include "workflows/stages.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace arbor;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// Sets an environment variable for the scope (nullptr: unset).
class EnvVar {
 public:
  EnvVar(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~EnvVar() {
    if (had_)
      ::setenv(name_.c_str(), old_.c_str(), 1);
    else
      ::unsetenv(name_.c_str());
  }

 private:
  std::string name_, old_;
  bool had_ = false;
};

// One run of a 5-tip phantom through every stage, shared by the tests (about 5 s).
class ReportHtml : public ::testing::Test {
 protected:
  // Per process: CTest runs every test of this suite as a process of its own, in parallel.
  static fs::path dir() {
    return fs::path(ARBOR_TEST_TMP) / "report-html" / ("run-" + std::to_string(::getpid()));
  }

  static void SetUpTestSuite() {
    fs::remove_all(dir());
    fs::create_directories(dir());
    PhantomConfig ph;
    ph.params.generations = 2;
    ph.params.root_radius = 1.5;
    ph.params.spacing = 0.3;
    ph.params.asymmetry = 0.3;
    ph.output = (dir() / "phantom.nii.gz").string();
    run_phantom(ph);
    std::ofstream(dir() / "w.yaml")
        << "input: phantom.nii.gz\noutput_dir: .\nsegmentation: {lower: 200}\n"
           "volume: {edge_length: 0.6, formats: [vtu]}\n";
    // No display: the report must still get its picture (a private Xvfb).
    EnvVar no_display("DISPLAY", nullptr);
    RunOptions opt;
    opt.force = true;
    try {
      report_ = new json(run_workflow(load_workflow((dir() / "w.yaml").string()), opt));
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  void SetUp() override { ASSERT_NE(report_, nullptr) << "the shared run failed: " << error_; }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir(), ec);
    fs::remove_all(
        fs::path(ARBOR_TEST_TMP) / "report-html" / ("no-display-" + std::to_string(::getpid())),
        ec);
    delete report_;
    report_ = nullptr;
  }
  static json* report_;
  static std::string error_;
};
json* ReportHtml::report_ = nullptr;
std::string ReportHtml::error_;

}  // namespace

TEST_F(ReportHtml, PictureShowsTheSurfaceWithoutADisplay) {
  ASSERT_EQ((*report_)["status"], "done");
  const fs::path png = dir() / report_picture_name();
  ASSERT_TRUE(fs::exists(png)) << (*report_)["warnings"].dump();
  EXPECT_EQ((*report_)["report_html"]["picture"], report_picture_name());
  EXPECT_TRUE((*report_)["warnings"].empty()) << (*report_)["warnings"].dump();

  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(png.string().c_str());
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  ReportHtmlParams defaults;
  EXPECT_EQ(dims[0], defaults.picture_width);
  EXPECT_EQ(dims[1], defaults.picture_height);
  const int comps = img->GetNumberOfScalarComponents();
  ASSERT_GE(comps, 3);
  // Not an empty frame: the share of pixels that are not the white background, and
  // pixels of the outlet colours (caps and number boxes) besides the grey wall.
  const auto* px = static_cast<const unsigned char*>(img->GetScalarPointer());
  const int64_t n = static_cast<int64_t>(dims[0]) * dims[1];
  int64_t drawn = 0, coloured = 0;
  for (int64_t i = 0; i < n; ++i) {
    const unsigned char r = px[comps * i], g = px[comps * i + 1], b = px[comps * i + 2];
    if (r < 250 || g < 250 || b < 250) ++drawn;
    if (std::max({r, g, b}) - std::min({r, g, b}) > 80) ++coloured;
  }
  const double share = static_cast<double>(drawn) / static_cast<double>(n);
  EXPECT_GT(share, 0.05) << "non-background share " << share;
  EXPECT_LT(share, 0.9) << "non-background share " << share;
  EXPECT_GT(coloured, 500) << "pixels in outlet colours";
}

// The picture `run` starts before the volume stage: finished, it is the page's picture;
// dropped unfinished (a stage failed), it leaves no file behind.
TEST_F(ReportHtml, PictureStartedEarlyIsFinishedOrLeavesNothing) {
  const fs::path d = dir().parent_path() / ("early-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  for (const char* f : {"capped.vtp", "outlets.json"}) fs::copy_file(dir() / f, d / f);
  EnvVar no_display("DISPLAY", nullptr);
  { ReportPicture dropped(*report_, d.string()); }
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(d)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"capped.vtp", "outlets.json"}));

  ReportPicture early(*report_, d.string());
  json warnings = json::array();
  EXPECT_EQ(early.finish(warnings), report_picture_name());
  EXPECT_TRUE(warnings.empty()) << warnings.dump();
  EXPECT_GT(fs::file_size(d / report_picture_name()), 10000u);
  fs::remove_all(d);
}

TEST_F(ReportHtml, TableListsEveryOutletOfOutletsJson) {
  const std::string html = slurp(dir() / "report.html");
  const json outlets = read_json(dir() / "outlets.json");
  ASSERT_EQ(outlets["outlets"].size(), 5u);
  for (const auto& o : outlets["outlets"]) {
    const int id = o["id"];
    EXPECT_NE(html.find("<tr id=\"outlet-" + std::to_string(id) + "\">"), std::string::npos) << id;
    EXPECT_NE(html.find("<td class=\"outlet-id\">" + std::to_string(id) + "</td><td>" +
                        o["role"].get<std::string>()),
              std::string::npos)
        << id;
    EXPECT_NE(html.find("background:" + label_colour_hex(id)), std::string::npos) << id;
  }
  size_t rows = 0;
  for (size_t p = html.find("<tr id=\"outlet-"); p != std::string::npos;
       p = html.find("<tr id=\"outlet-", p + 1))
    ++rows;
  EXPECT_EQ(rows, outlets["outlets"].size());
  EXPECT_NE(html.find("<img class=\"surface\" src=\"report-surface.png\""), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);             // the dihedral histogram
  EXPECT_NE(html.find("<td>volume</td>"), std::string::npos);  // the stage-time table
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/2000/svg"));  // nothing fetched
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST_F(ReportHtml, HistogramCountsEveryTetAndHoldsTheExtremes) {
  const json q = read_json(dir() / "mesh-quality.json");
  const DihedralHistogram h = dihedral_histogram_vtu((dir() / "mesh.vtu").string(), 5);
  ASSERT_EQ(h.min_counts.size(), 36u);
  EXPECT_EQ(h.tets, q["tets"].get<int64_t>());
  int64_t sum_min = 0, sum_max = 0;
  size_t first_min = 99, last_max = 0;
  for (size_t i = 0; i < 36; ++i) {
    sum_min += h.min_counts[i];
    sum_max += h.max_counts[i];
    if (h.min_counts[i] > 0 && first_min == 99) first_min = i;
    if (h.max_counts[i] > 0) last_max = i;
  }
  EXPECT_EQ(sum_min, h.tets);
  EXPECT_EQ(sum_max, h.tets);
  EXPECT_EQ(first_min, static_cast<size_t>(q["min_dihedral_deg"].get<double>() / 5));
  EXPECT_EQ(last_max, static_cast<size_t>(q["max_dihedral_deg"].get<double>() / 5));
  EXPECT_THROW(dihedral_histogram_vtu((dir() / "nope.vtu").string()), IoError);
  EXPECT_THROW(dihedral_histogram_vtu((dir() / "mesh.vtu").string(), 0), InvalidInput);
}

TEST_F(ReportHtml, WithoutAnyDisplayThePageHasNoPictureAndAWarning) {
  const fs::path d =
      fs::path(ARBOR_TEST_TMP) / "report-html" / ("no-display-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::copy(dir(), d, fs::copy_options::recursive);
  fs::remove(d / report_picture_name());
  json report = *report_;
  report["warnings"] = json::array();
  {
    const fs::path empty_bin = d / "empty-bin";  // no Xvfb here
    fs::create_directories(empty_bin);
    EnvVar display("DISPLAY", ":4711");  // no such server
    EnvVar path("PATH", empty_bin.string().c_str());
    write_report_html(report, d.string());
  }
  EXPECT_FALSE(fs::exists(d / report_picture_name()));
  EXPECT_TRUE(report["report_html"]["picture"].is_null());
  ASSERT_EQ(report["warnings"].size(), 1u) << report["warnings"].dump();
  const std::string w = report["warnings"][0];
  EXPECT_EQ(
      w.rfind("report.html: no picture of the surface: on DISPLAY=:4711: the renderer failed", 0),
      0u)
      << w;
  EXPECT_NE(w.find("Xvfb is not installed"), std::string::npos) << w;
  const std::string html = slurp(d / "report.html");
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_NE(html.find("No picture (see the warnings)"), std::string::npos);
  EXPECT_NE(html.find("<li>" + html_escape(w) + "</li>"), std::string::npos);
  EXPECT_NE(html.find("<tr id=\"outlet-2\">"), std::string::npos);  // the rest of the page is there
}

TEST(ReportHtmlText, EscapesMarkup) {
  EXPECT_EQ(html_escape("a<b>&\"c\"'d'"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
}

TEST(LabelColour, WallGreyOutletsDistinct) {
  EXPECT_EQ(label_colour_hex(1), "#d1d1d1");
  for (int id = 2; id < 40; ++id) {
    EXPECT_NE(label_colour_hex(id), label_colour_hex(id + 1)) << id;
    const auto c = label_colour(id);
    EXPECT_GT(std::max({c[0], c[1], c[2]}) - std::min({c[0], c[1], c[2]}), 0.5)
        << id;  // saturated, not grey
  }
}
