#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/errors.h"

namespace fs = std::filesystem;
using namespace arbor;

TEST(AtomicFile, ExtensionKeepsGz) {
  EXPECT_EQ(path_extension("a/b.NII.gz"), ".nii.gz");
  EXPECT_EQ(path_extension("x.vtp"), ".vtp");
  EXPECT_EQ(path_extension("noext"), "");
}

TEST(AtomicFile, UncommittedOutputLeavesNothing) {
  const fs::path dir = fs::path(ARBOR_TEST_TMP) / "atomic";
  fs::create_directories(dir);
  const std::string target = (dir / "out.nii.gz").string();
  fs::remove(target);
  std::string temp;
  {
    AtomicOutput out(target);
    temp = out.temp_path();
    EXPECT_EQ(path_extension(temp), ".nii.gz");
    std::ofstream(temp) << "partial";
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_FALSE(fs::exists(target));
  write_text_file(target, "done");
  std::ifstream in(target);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "done");
  // Missing folders are created; a path through a regular file cannot be.
  fs::remove_all(dir / "made");
  { AtomicOutput made((dir / "made" / "deeper" / "x.vtp").string()); }
  EXPECT_TRUE(fs::is_directory(dir / "made" / "deeper"));
  EXPECT_THROW(AtomicOutput((dir / "out.nii.gz" / "x.vtp").string()), IoError);
}
