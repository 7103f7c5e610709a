// The workflow file (YAML): its schema, validation and the fully resolved configuration.
// One schema drives validation, defaults, `arbormesh run --help` and the report, so the
// YAML loader and the CLI fill the same stage structs (DESIGN.md §1). The schema is the
// workflow's own keys (input, output_dir, the stages' input and enabled switches) and
// every stage parameter of the registry (workflows/parameters.h).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "workflows/parameters.h"

namespace arbor {

/// The schema, in the order keys are documented: per section (top level, segmentation,
/// surface, outlets, volume) its workflow keys, then its registry parameters.
const std::vector<KeySpec>& workflow_schema();

/// A CLI option's text as the value of `spec`, checked as the YAML loader checks it (type,
/// range, choices); e.g. "1.2" -> 1.2. Throws InvalidInput "<option>: <what>", e.g.
/// "--growth-factor: value 1 is out of range (1, 2]".
nlohmann::json parse_option_value(const KeySpec& spec, const std::string& text,
                                  const std::string& option);

/// Reads and validates a workflow file, applies `overrides` ("key.path=value", the value
/// parsed as YAML), fills every default, and resolves paths relative to the YAML file's
/// folder. Returns the resolved configuration as JSON (every schema key present).
/// Throws InvalidInput with one line per problem ("FILE:LINE: key 'a.b': what"), with a
/// "did you mean" suggestion for unknown keys. Does no work beyond reading the file.
nlohmann::json load_workflow(const std::string& yaml_path,
                             const std::vector<std::string>& overrides = {});

/// The same from YAML text (for tests); `base_dir` resolves relative paths, `name`
/// names the source in messages.
nlohmann::json load_workflow_text(const std::string& yaml_text, const std::string& base_dir,
                                  const std::string& name,
                                  const std::vector<std::string>& overrides = {});

/// Closest candidate by edit distance, or "" when none is close (≤ max(2, length/3) edits).
std::string did_you_mean(const std::string& key, const std::vector<std::string>& candidates);

/// Text listing every key, its default, doc, unit and range (for `arbormesh run --help`).
std::string workflow_keys_help();

}  // namespace arbor
