// Outputs are written to a temporary name beside the target and renamed when complete,
// so a failure never leaves a partial file under the final name (DESIGN.md §4).
#pragma once

#include <string>

namespace arbor {

/// Usage: AtomicOutput out(path); write to out.temp_path(); out.commit();
/// The temporary name keeps the extension (".vtp", ".nii.gz", …) so writers that choose
/// the format by extension still work. Without commit() the temporary file is removed.
/// Missing parent folders are created; IoError when that is impossible.
class AtomicOutput {
 public:
  explicit AtomicOutput(const std::string& final_path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::string& temp_path() const { return temp_; }
  const std::string& final_path() const { return final_; }
  /// Renames the temporary file onto the final path; throws IoError on failure.
  void commit();

 private:
  std::string final_, temp_;
  bool committed_ = false;
};

/// The extension of a path in lower case, with ".gz" kept together with the one before
/// it: "a/b.NII.gz" → ".nii.gz", "x.vtp" → ".vtp", "noext" → "".
std::string path_extension(const std::string& path);

/// Creates the directory (and parents) if needed; throws IoError naming it on failure.
void ensure_directory(const std::string& dir);

/// Writes text to a file atomically; throws IoError naming the path.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace arbor
