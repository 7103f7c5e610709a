#include "core/atomic_file.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "core/errors.h"

namespace fs = std::filesystem;

namespace arbor {

std::string path_extension(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string ext = fs::path(name).extension().string();
  if (ext == ".gz") {
    const std::string stem = fs::path(name).stem().string();
    ext = fs::path(stem).extension().string() + ext;
  }
  return ext;
}

AtomicOutput::AtomicOutput(const std::string& final_path) : final_(final_path) {
  static std::atomic<int> counter{0};
  const fs::path p(final_path);
  const std::string ext = path_extension(final_path);
  std::string name = p.filename().string();
  const std::string stem = name.substr(0, name.size() - ext.size());
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  // Missing folders on the way are created (as `mkdir -p`), so `-o out/case/x.vtp` works.
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir))
    throw IoError(final_path + ": cannot create the output folder " + dir.string() +
                  (ec ? ": " + ec.message() : ""));
  temp_ = (dir / ("." + stem + ".tmp" + std::to_string(::getpid()) + "_" +
                  std::to_string(counter++) + ext))
              .string();
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicOutput::commit() {
  std::error_code ec;
  if (!fs::exists(temp_, ec)) throw IoError(final_ + ": the writer produced no file");
  fs::rename(temp_, final_, ec);
  if (ec) throw IoError(final_ + ": cannot rename the finished output into place: " + ec.message());
  committed_ = true;
}

void ensure_directory(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw IoError(dir + ": cannot create the folder: " + ec.message());
}

void write_text_file(const std::string& path, const std::string& text) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    if (!f) throw IoError(path + ": cannot open for writing");
    f << text;
    if (!f.good()) throw IoError(path + ": write failed");
  }
  out.commit();
}

}  // namespace arbor
