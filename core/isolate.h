// Running a third-party file reader in a child process, so that a reader that crashes,
// aborts or corrupts memory on a malformed file (VTK's readers do: see docs/errors.md)
// costs an error message instead of the program.
#pragma once

#include <functional>
#include <string>

namespace arbor {

/// Runs `work` in a forked child process and returns the bytes it returned (through a
/// pipe). An arbormesh error thrown by `work` (InvalidInput, TopologyError, IoError,
/// StageError) is rethrown here with its type and message; another exception becomes an
/// IoError "<what>: <its message>". A child that dies without a result (signal, abort(),
/// a sanitizer report, an exit) gives IoError "<what>: cannot read the file: the reader
/// crashed on it (a corrupt file, or not of its format)". The child's stderr is discarded
/// (set ARBOR_ISOLATE_STDERR=1 to keep it, e.g. to read a sanitizer report). A child
/// that hangs at its start on a lock another thread held at the fork (single-threaded and
/// blocked in futex for 2 s, seen in /proc) is killed and started again, up to 3 times.
/// Preconditions: `work` uses no OpenMP or other thread pool (a child of a threaded
/// process has one thread); `what` names the file. Cost: one fork (copying the page
/// tables) plus the result through a pipe.
std::string run_isolated(const std::function<std::string()>& work, const std::string& what);

}  // namespace arbor
