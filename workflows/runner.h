// Runs a resolved workflow (workflows/config.h) stage by stage, writing every
// intermediate into output_dir and a report.json; skips stages whose inputs and settings
// are unchanged since their outputs were written.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace arbor {

struct RunOptions {
  bool force = false;  ///< re-run every stage even when its digest is unchanged
};

/// Executes the stages in order (segmentation, surface, …; a stage is skipped when the
/// configuration starts after it). Writes output_dir/report.json after every stage (also
/// when one fails, with the error) and, when the run finishes, report.html beside it
/// (workflows/report_html.h; a picture that cannot be made is a warning). Throws the failing
/// stage's error, prefixed with the stage name; outputs of finished stages are kept. Returns the
/// report.
nlohmann::json run_workflow(const nlohmann::json& config, const RunOptions& options = {});

/// The built-in demo: writes a CT-like phantom tree (9 tips) and its truth into `dir`,
/// a workflow `demo.yaml` for it, and runs that workflow through every stage with its
/// outputs in `dir`. Returns the run report.
nlohmann::json run_demo(const std::string& dir);

/// 64-bit FNV-1a digest of a file's bytes, or of every file in a folder (sorted by name),
/// as 16 hex digits. Throws IoError if it cannot be read.
std::string digest_path(const std::string& path);

/// Digest of text.
std::string digest_text(const std::string& text);

}  // namespace arbor
