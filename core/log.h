// Progress and log lines on stderr: one line per stage, a percentage on long loops.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace arbor {

enum class Verbosity { quiet = 0, normal = 1, verbose = 2 };

void set_verbosity(Verbosity v);
Verbosity verbosity();

/// "arbormesh: <msg>" on stderr unless quiet.
void log_info(const std::string& msg);
/// Only with --verbose.
void log_detail(const std::string& msg);
/// Always printed (even when quiet): "arbormesh: warning: <msg>".
void log_warning(const std::string& msg);

/// Seconds since construction on a steady clock.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void restart() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Logs "<name> ..." when constructed and "<name> done in X s" when finish() is called.
class StageLog {
 public:
  explicit StageLog(std::string name);
  /// Logs the end line (with an optional summary) and returns the elapsed seconds.
  double finish(const std::string& summary = "");
  double seconds() const { return clock_.seconds(); }

 private:
  std::string name_;
  Stopwatch clock_;
  bool done_ = false;
};

/// A percentage for a long loop, printed at most every 10 % and only when the loop
/// runs longer than a second. Call update() from one thread.
class Progress {
 public:
  Progress(std::string label, int64_t total);
  void update(int64_t done);

 private:
  std::string label_;
  int64_t total_;
  int last_percent_ = -1;
  Stopwatch clock_;
};

/// Peak resident set size of this process in bytes (VmHWM), 0 if unknown.
int64_t peak_rss_bytes();

/// Resets the peak (Linux clear_refs 5) so the next peak_rss_bytes() measures from now;
/// does nothing where unsupported.
void reset_peak_rss();

}  // namespace arbor
