// The parameter registry: every stage parameter a user can set, described once (key,
// default, range, unit, doc) and bound to its field in the stage config structs. The YAML
// schema (workflows/config.h), `arbormesh run --help`, the CLI options of each command
// (workflows/cli.h), the runner's mapping (workflows/runner.cpp) and report.json's
// resolved config are all generated from it.
//
// Adding a field of a parameter struct (OutletParams, VolumeParams, SmoothParams, …) to
// the CLI and YAML is one line in the table of parameters.cpp, e.g.
//
//   outlet("rho_max", &OutletParams::rho_max, open_closed(0, 1), "", "largest sigma3/sigma2 of a
//   tube-like cut"),
//
// The default is read from a default-constructed config struct, so it cannot drift from
// the struct. The YAML key is "<section>.<name>", the CLI option "--<name>" with '_' and '.'
// written '-' (a boolean whose default is true becomes "--no-<name>"), on the command of
// its section. tests/workflows/parameters_test.cpp walks the table and checks every entry
// in the YAML, the CLI, both helps and the report.
#pragma once

#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "workflows/stages.h"

namespace arbor {

/// Type of a workflow value (YAML) and of its CLI option.
enum class KeyType { string, path, boolean, integer, number, point, point_list, string_list };

/// Allowed values of a number: an interval, each end closed or open.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< min itself is not allowed
  bool max_open = false;  ///< max itself is not allowed
  bool contains(double v) const;
  /// "[0, 1]", "(1, 2]", "[0, inf)".
  std::string text() const;
  bool bounded() const;  ///< either end finite
};
Range closed(double lo, double hi);       ///< [lo, hi]
Range closed_open(double lo, double hi);  ///< [lo, hi)
Range open_closed(double lo, double hi);  ///< (lo, hi]
Range at_least(double lo);                ///< [lo, inf)
Range any_value();                        ///< (-inf, inf)

/// The command (and config struct) a parameter belongs to.
enum class ParamStage { segment, surface, outlets, volume };

/// The CLI command of a stage: "segment", "surface", "outlets", "volume".
const char* stage_command(ParamStage s);

/// The config structs of the stage commands (what the CLI fills from its options and the
/// runner from the resolved workflow).
struct StageConfigs {
  SegmentConfig segment;
  SurfaceConfig surface;
  OutletsConfig outlets;
  VolumeConfig volume;
};

/// One workflow key: what the YAML loader validates (config.h).
struct KeySpec {
  std::string path;  ///< dotted, e.g. "surface.smoothing.iterations"
  KeyType type = KeyType::string;
  nlohmann::json fallback;           ///< default value (null = unset/optional)
  std::string doc;                   ///< one line
  Range range;                       ///< allowed numbers (number, integer)
  std::vector<std::string> choices;  ///< allowed strings (string, string_list)
  std::string unit;                  ///< "mm", "deg" or "" (a ratio, a count)
};

/// One parameter: its key and its field.
struct Param {
  KeySpec spec;
  ParamStage stage = ParamStage::outlets;
  /// CLI option names: the first is derived from the key (cli_option_name); then older
  /// spellings that stay accepted ("--orthogonality" for outlets.orthogonality_deg).
  std::vector<std::string> cli_names;
  /// The field's value as JSON (what the resolved config holds for it).
  std::function<nlohmann::json(const StageConfigs&)> get;
  /// Sets the field from a resolved JSON value (the type of spec.type; already range- and
  /// choice-checked by the loader). Throws InvalidInput for a value its parser refuses.
  std::function<void(StageConfigs&, const nlohmann::json&)> set;
};

/// Every parameter, in the order they are documented.
const std::vector<Param>& parameter_registry();

/// The entry for a dotted key, or nullptr.
const Param* find_param(const std::string& key);

/// "--" + the key below its section with '.' and '_' as '-', "--no-..." for a boolean whose
/// default is true: "outlets.growth_factor" -> "--growth-factor",
/// "volume.remesh" -> "--no-remesh", "threads" -> "--threads".
std::string cli_option_name(const KeySpec& spec);

/// Sets every registry field of `configs` from a resolved workflow configuration
/// (load_workflow's result; every key present). The runner's mapping.
void apply_parameters(const nlohmann::json& config, StageConfigs& configs);

}  // namespace arbor
