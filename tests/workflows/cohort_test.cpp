// The cohort workflow (workflows/snakemake/Snakefile) run by Debian's snakemake on phantom
// scans: one row per scan with the outlet count of its truth, a failed scan as a row of
// its own, reruns that run nothing, job sizes from the image size, configuration errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "segmentation/image_io.h"
#include "workflows/stages.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace arbor;

namespace {

struct Shell {
  int status = -1;
  std::string out;  // stdout and stderr
};

// Runs a shell command in `dir` with the arbormesh under test first on PATH.
Shell sh(const fs::path& dir, const std::string& command) {
  const fs::path log = dir / ("shell-" + std::to_string(::getpid()) + ".txt");
  const std::string exe_dir = fs::path(ARBORMESH_EXE).parent_path().string();
  const std::string cmd = "cd '" + dir.string() + "' && PATH='" + exe_dir + "':\"$PATH\" " +
                          command + " > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  Shell r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(log);
  r.out.assign(std::istreambuf_iterator<char>(in), {});
  fs::remove(log);
  return r;
}

std::string snakemake(const std::string& config, const std::string& extra = "") {
  return "snakemake -s '" + std::string(ARBOR_SOURCE_DIR) +
         "/workflows/snakemake/Snakefile' --cores 2 " + extra + " --config " + config;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "cohort" / name;
  fs::remove_all(d);
  fs::create_directories(d / "scans");
  return d;
}

// A small phantom (about 0.1-0.4 million voxels, a few seconds through every stage);
// returns its number of tips from the truth file.
int phantom(const fs::path& d, const std::string& file, PhantomParams p, bool dicom = false) {
  p.root_radius = 1.5;
  p.spacing = 0.3;
  PhantomConfig c;
  c.params = p;
  (dicom ? c.dicom_dir : c.output) = (d / "scans" / file).string();
  c.truth = (d / (file + ".truth.json")).string();
  run_phantom(c);
  std::ifstream in(c.truth);
  return static_cast<int>(json::parse(in)["tips"].size());
}

void write_template(const fs::path& d) {
  std::ofstream(d / "template.yaml")
      << "segmentation: {lower: 200}\nvolume: {edge_length: 0.6, formats: [vtu]}\n";
}

using Row = std::map<std::string, std::string>;

std::vector<Row> read_csv(const fs::path& p, std::string* header = nullptr) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  if (header) *header = line;
  std::vector<std::string> cols;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    Row r;
    size_t i = 0;
    for (std::string v; i < cols.size(); ++i) {
      if (!std::getline(ls, v, ',')) v.clear();
      r[cols[i]] = v;
    }
    rows.push_back(r);
  }
  return rows;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// "resources: ..., mem_mb=N, ..., runtime=M" of each job of a dry run, by scan.
std::map<std::string, std::pair<long, long>> dry_run_resources(const std::string& out) {
  std::map<std::string, std::pair<long, long>> r;
  const std::regex job(R"(wildcards: scan=(\S+)\s+resources: ([^\n]*))");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), job); it != std::sregex_iterator();
       ++it) {
    const std::string res = (*it)[2];
    std::smatch m1, m2;
    std::regex_search(res, m1, std::regex(R"(\bmem_mb=(\d+))"));
    std::regex_search(res, m2, std::regex(R"(\bruntime=(\d+))"));
    r[(*it)[1]] = {m1.empty() ? -1 : std::stol(m1[1]), m2.empty() ? -1 : std::stol(m2[1])};
  }
  return r;
}

}  // namespace

TEST(Cohort, ThreePhantomsOfDifferentShapesGiveTheirTruthAndARerunDoesNothing) {
  const fs::path d = scratch("three");
  PhantomParams fork, lung, bent;
  fork.generations = 1, fork.seed = 3;                         // a Y: 3 tips
  lung.generations = 2, lung.asymmetry = 0.35, lung.seed = 5;  // unequal split
  bent.generations = 2, bent.curvature = 0.6, bent.seed = 7;   // curved segments
  std::map<std::string, int> truth = {{"fork", phantom(d, "fork.nii.gz", fork)},
                                      {"lung", phantom(d, "lung.mha", lung)},
                                      {"bent", phantom(d, "bent", bent, /*dicom=*/true)}};
  write_template(d);
  const std::string cfg = "scans=scans results=out template=template.yaml";

  // Job sizes from the image size: 1024 MB + 64 B per voxel, 10 min + 2 min per million voxels.
  const Shell dry = sh(d, snakemake(cfg, "-n"));
  ASSERT_EQ(dry.status, 0) << dry.out;
  const auto res = dry_run_resources(dry.out);
  ASSERT_EQ(res.size(), 3u) << dry.out;
  for (const std::string& scan : {"fork", "lung"}) {
    const std::string file = scan == "fork" ? "fork.nii.gz" : "lung.mha";
    const double voxels =
        static_cast<double>(read_image((d / "scans" / file).string()).geometry.num_voxels());
    EXPECT_EQ(res.at(scan).first, 1024 + static_cast<long>(std::ceil(voxels * 64 / 1048576.0)))
        << scan;
    EXPECT_EQ(res.at(scan).second, 10 + static_cast<long>(std::ceil(voxels / 1e6 * 2.0))) << scan;
  }
  EXPECT_GT(res.at("lung").first, res.at("fork").first);

  const Shell first = sh(d, snakemake(cfg));
  ASSERT_EQ(first.status, 0) << first.out;
  std::string header;
  const auto rows = read_csv(d / "out" / "cohort.csv", &header);
  EXPECT_EQ(header, "scan,status,outlets,tets,seconds");
  ASSERT_EQ(rows.size(), 3u);
  std::vector<std::string> order;
  for (const Row& r : rows) {
    const std::string scan = r.at("scan");
    order.push_back(scan);
    ASSERT_TRUE(truth.count(scan)) << scan;
    EXPECT_EQ(r.at("status"), "ok") << scan << ": " << slurp(d / "out" / scan / "arbormesh.log");
    EXPECT_EQ(r.at("outlets"), std::to_string(truth[scan])) << scan;
    const json quality = read_json(d / "out" / scan / "mesh-quality.json");
    EXPECT_EQ(r.at("tets"), std::to_string(quality["tets"].get<int64_t>())) << scan;
    EXPECT_GT(std::stod(r.at("seconds")), 0.0) << scan;
    EXPECT_TRUE(fs::exists(d / "out" / scan / "report.html")) << scan;
  }
  EXPECT_EQ(order, (std::vector<std::string>{"bent", "fork", "lung"}));
  const std::string html = slurp(d / "out" / "cohort.html");
  for (const auto& [scan, tips] : truth) {
    EXPECT_NE(html.find("<tr id=\"scan-" + scan + "\">"), std::string::npos) << scan;
    if (fs::exists(d / "out" / scan / "report-surface.png"))
      EXPECT_NE(html.find("<img src=\"" + scan + "/report-surface.png\""), std::string::npos)
          << scan;
  }

  // A rerun runs nothing, and leaves every scan's status untouched.
  const auto status_time = fs::last_write_time(d / "out" / "fork" / "scan-status.json");
  const Shell again = sh(d, snakemake(cfg));
  EXPECT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("Nothing to be done"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find("rule mesh"), std::string::npos) << again.out;
  EXPECT_EQ(fs::last_write_time(d / "out" / "fork" / "scan-status.json"), status_time);

  // A scan whose image changed is the only one a rerun would mesh again.
  fs::last_write_time(d / "scans" / "lung.mha", fs::file_time_type::clock::now());
  const Shell changed = sh(d, snakemake(cfg, "-n"));
  EXPECT_EQ(changed.status, 0) << changed.out;
  const auto jobs = dry_run_resources(changed.out);
  ASSERT_EQ(jobs.size(), 1u) << changed.out;
  EXPECT_EQ(jobs.begin()->first, "lung");
}

TEST(Cohort, AFailingScanIsAFailedRowTheOthersAreOkAndSnakemakeExitsZero) {
  const fs::path d = scratch("failing");
  PhantomParams a, b;
  a.generations = 1, a.seed = 21;
  b.generations = 1, b.branch_angle_deg = 55, b.seed = 22;
  const int tips_a = phantom(d, "a.nii.gz", a), tips_b = phantom(d, "b.nrrd", b);
  GrayImage empty;  // an image with no vessel in it: every voxel 0
  empty.geometry.size = {24, 24, 24};
  empty.geometry.spacing = Eigen::Vector3d::Constant(0.3);
  empty.voxels.assign(24 * 24 * 24, 0.0f);
  write_image(empty, (d / "scans" / "empty.nii.gz").string());
  write_template(d);
  const std::string cfg = "scans=scans results=out template=template.yaml";

  // Documented: a failed scan does not fail the workflow; it is a row of the table.
  const Shell run = sh(d, snakemake(cfg));
  ASSERT_EQ(run.status, 0) << run.out;
  const auto rows = read_csv(d / "out" / "cohort.csv");
  ASSERT_EQ(rows.size(), 3u);
  std::map<std::string, Row> by_scan;
  for (const Row& r : rows) by_scan[r.at("scan")] = r;
  EXPECT_EQ(by_scan.at("a").at("status"), "ok");
  EXPECT_EQ(by_scan.at("a").at("outlets"), std::to_string(tips_a));
  EXPECT_EQ(by_scan.at("b").at("status"), "ok");
  EXPECT_EQ(by_scan.at("b").at("outlets"), std::to_string(tips_b));
  EXPECT_EQ(by_scan.at("empty").at("status"), "failed");
  EXPECT_EQ(by_scan.at("empty").at("outlets"), "");
  EXPECT_EQ(by_scan.at("empty").at("tets"), "");

  // The failure is recorded with arbormesh's exit status (2 bad input / 3 stage failed)
  // and its one-line error, which cohort.html shows.
  const json st = read_json(d / "out" / "empty" / "scan-status.json");
  EXPECT_EQ(st["status"], "failed");
  ASSERT_TRUE(st["exit_status"].is_number()) << st.dump();
  EXPECT_TRUE(st["exit_status"] == 2 || st["exit_status"] == 3) << st.dump();
  const std::string error = st.value("error", "");
  EXPECT_EQ(error.rfind("stage segmentation: ", 0), 0u) << error;
  const std::string html = slurp(d / "out" / "cohort.html");
  EXPECT_NE(html.find("<td class=\"failed\">failed</td>"), std::string::npos);
  EXPECT_NE(html.find("3 scans: 2 ok, 1 failed"), std::string::npos);

  // A failed scan is finished too: a rerun does nothing, unless told to retry it.
  const Shell again = sh(d, snakemake(cfg, "-n"));
  EXPECT_NE(again.out.find("Nothing to be done"), std::string::npos) << again.out;
  const std::string status_file = (fs::absolute(d) / "out" / "empty" / "scan-status.json").string();
  const Shell retry = sh(d, snakemake(cfg, "-n --forcerun '" + status_file + "'"));
  const auto jobs = dry_run_resources(retry.out);
  ASSERT_EQ(jobs.size(), 1u) << retry.out;
  EXPECT_EQ(jobs.begin()->first, "empty");
}

TEST(Cohort, WrongConfigurationStopsBeforeAnyJobWithExit1) {
  const fs::path d = scratch("config");
  Shell r = sh(d, snakemake("scans=scans"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("--config results=... is required"), std::string::npos) << r.out;
  r = sh(d, snakemake("scans=nowhere results=out"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("scans=nowhere: no such folder"), std::string::npos) << r.out;
  r = sh(d, snakemake("scans=scans results=out"));  // an empty folder
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("scans=scans: no images"), std::string::npos) << r.out;
  std::ofstream(d / "scans" / "x.nii") << "not really";
  r = sh(d, snakemake("scans=scans results=out template=missing.yaml"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("template=missing.yaml: no such file"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "out" / "cohort.csv"));
}
