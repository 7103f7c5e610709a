// The workflow file (YAML): its schema, validation and the fully resolved configuration.
// One schema drives validation, defaults, `arbormesh run --help` and the report, so the
// YAML loader and the CLI fill the same stage structs (DESIGN.md §1).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace arbor {

enum class KeyType { string, path, boolean, integer, number, point, point_list, string_list };

/// One leaf key of the workflow schema.
struct KeySpec {
  std::string path;          ///< dotted, e.g. "surface.smoothing.iterations"
  KeyType type;
  nlohmann::json fallback;   ///< default value (null = unset/optional)
  std::string doc;           ///< one line
  double min = -1e300, max = 1e300;   ///< inclusive range for numbers
  std::vector<std::string> choices;   ///< allowed strings (string / string_list)
};

/// The schema, in the order keys are documented.
const std::vector<KeySpec>& workflow_schema();

/// Reads and validates a workflow file, applies `overrides` ("key.path=value", the value
/// parsed as YAML), fills every default, and resolves paths relative to the YAML file's
/// folder. Returns the resolved configuration as JSON (every schema key present).
/// Throws InvalidInput with one line per problem ("FILE:LINE: key 'a.b': what"), with a
/// "did you mean" suggestion for unknown keys. Does no work beyond reading the file.
nlohmann::json load_workflow(const std::string& yaml_path, const std::vector<std::string>& overrides = {});

/// The same from YAML text (for tests); `base_dir` resolves relative paths, `name`
/// names the source in messages.
nlohmann::json load_workflow_text(const std::string& yaml_text, const std::string& base_dir,
                                  const std::string& name, const std::vector<std::string>& overrides = {});

/// Closest candidate by edit distance, or "" when none is close (≤ max(2, length/3) edits).
std::string did_you_mean(const std::string& key, const std::vector<std::string>& candidates);

/// Text listing every key, its type, default and doc (for `arbormesh run --help`).
std::string workflow_keys_help();

}  // namespace arbor
