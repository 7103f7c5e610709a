// scripts/test-slurm.sh: the cohort through a single-node Slurm it starts itself. It must
// exit 0 and leave no daemon behind (checked here from the outside, with pgrep).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Shell {
  int status = -1;
  std::string out;
};

Shell sh(const std::string& command) {
  const fs::path log = fs::path(ARBOR_TEST_TMP) / ("slurm-" + std::to_string(::getpid()) + ".txt");
  fs::create_directories(log.parent_path());
  const int rc = std::system((command + " > '" + log.string() + "' 2>&1").c_str());
  Shell r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(log);
  r.out.assign(std::istreambuf_iterator<char>(in), {});
  fs::remove(log);
  return r;
}

// Process ids of the Slurm and munge daemons running now, sorted, comma-separated.
std::string daemons() {
  return sh("pgrep -d, -x 'slurmctld|slurmd|slurmstepd|munged' || true").out;
}

}  // namespace

TEST(Slurm, TestScriptExitsZeroAndLeavesNoDaemonRunning) {
  const std::string before = daemons();
  const std::string build = fs::path(ARBORMESH_EXE).parent_path().string();
  const Shell r = sh("env -u ARBOR_SLURM_KEEP '" + std::string(ARBOR_SOURCE_DIR) +
                     "/scripts/test-slurm.sh' '" + build + "'");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("test-slurm: ok: two scans meshed as Slurm jobs"), std::string::npos)
      << r.out;
  EXPECT_EQ(daemons(), before) << "daemons before: " << before;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("test-slurm: folder (\\S+)"))) << r.out;
  const std::string folder = m[1];
  EXPECT_EQ(sh("pgrep -f '" + folder + "' || true").out, "") << "processes still naming " << folder;
  EXPECT_FALSE(fs::exists(folder)) << folder << " was not removed";
}
