// Errors thrown by every arbormesh module. Messages read "<where>: <what>", naming
// the file, key, vertex or element concerned, so the CLI can print them as one line.
#pragma once

#include <stdexcept>
#include <string>

namespace arbor {

/// Bad usage, configuration or input data (CLI exit status 2).
class InvalidInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A surface whose connectivity is not a manifold (non-manifold edge, bow-tie vertex,
/// inconsistent orientation). A kind of bad input (exit status 2).
class TopologyError : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// A file that cannot be read or written (missing, unreadable, wrong format): exit 2.
class IoError : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// A stage that could not produce its result from valid input (exit status 3).
class StageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit status the CLI uses for an exception: 2 for bad input, 3 for stage failures.
inline int exit_status_for(const std::exception& e) {
  if (dynamic_cast<const InvalidInput*>(&e) != nullptr) return 2;
  return 3;
}

}  // namespace arbor
