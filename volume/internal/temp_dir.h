// Private to the volume module: a temporary folder beside a target folder, renamed onto
// it when complete, so a folder output is either whole or unchanged.
#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace arbor::detail {

namespace fs = std::filesystem;

// A temporary folder that is removed unless it was renamed into place.
class TempDir {
 public:
  explicit TempDir(const fs::path& target) {
    static std::atomic<int> counter{0};  // one per process
    const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
    ensure_directory(parent.string());  // missing folders on the way are created, as for files
    path_ = parent / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                      std::to_string(counter++));
    std::error_code ec;
    fs::remove_all(path_, ec);
    ensure_directory(path_.string());
  }
  ~TempDir() {
    if (!path_.empty()) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

  // Renames the folder onto `target`, replacing an existing folder of that name.
  void commit(const fs::path& target) {
    std::error_code ec;
    fs::path old;
    if (fs::exists(target, ec)) {
      old = path_.string() + ".old";
      fs::rename(target, old, ec);
      if (ec)
        throw IoError(target.string() + ": cannot move the existing folder aside: " + ec.message());
    }
    fs::rename(path_, target, ec);
    if (ec) {
      std::error_code ec2;
      if (!old.empty()) fs::rename(old, target, ec2);
      throw IoError(target.string() +
                    ": cannot rename the finished folder into place: " + ec.message());
    }
    path_.clear();
    if (!old.empty()) fs::remove_all(old, ec);
  }

 private:
  fs::path path_;
};

}  // namespace arbor::detail
