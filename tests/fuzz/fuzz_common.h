// Shared helpers of the libFuzzer targets (tests/fuzz/*_fuzz.cpp): a per-process scratch
// file for readers that need a path, and the rules every target checks on each input.
//
// A target returns normally when the input is accepted or refused with an arbormesh error
// (InvalidInput / IoError / TopologyError / StageError) whose message is the clean one-line
// "<where>: <what>" the CLI prints. Anything else is a finding: abort(), so libFuzzer
// saves the input as a crash (as it does for ASan/UBSan reports, leaks and timeouts).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.h"

namespace arbor::fuzz {

/// Aborts with a message on stderr (libFuzzer then saves the input).
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "arbormesh fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Writes the input to <tmp>/arbormesh-fuzz-<pid>/input<ext> (the same file every run of
/// this process) and returns the path. The folder is removed when the process exits.
inline std::string write_input(const uint8_t* data, size_t size, const std::string& ext) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("arbormesh-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(
          std::filesystem::temp_directory_path() / ("arbormesh-fuzz-" + std::to_string(::getpid())),
          ec);
    });
    return d;
  }();
  const std::string path = (dir / ("input" + ext)).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) finding("cannot write the scratch file " + path);
  return path;
}

/// The message of an arbormesh error must be one non-empty line starting with `prefix`.
inline void check_one_line(const std::exception& e, const std::string& prefix) {
  const std::string msg = e.what();
  if (msg.rfind(prefix, 0) != 0) finding("message does not start with \"" + prefix + "\": " + msg);
  if (msg.size() <= prefix.size()) finding("empty message after the prefix: " + msg);
  if (msg.find('\n') != std::string::npos || msg.find('\r') != std::string::npos)
    finding("message spans several lines: " + msg);
}

/// Runs f(); arbormesh errors must carry a one-line message starting with `prefix`; any
/// other exception is a finding (it would reach the CLI as an unclear message).
template <class F>
void expect_clean(F&& f, const std::string& prefix) {
  try {
    f();
  } catch (const InvalidInput& e) {
    check_one_line(e, prefix);
  } catch (const StageError& e) {
    check_one_line(e, prefix);
  } catch (const std::exception& e) {
    finding(std::string("foreign exception (not an arbormesh error): ") + e.what());
  } catch (...) {
    finding("exception of unknown type");
  }
}

}  // namespace arbor::fuzz
