#include "core/log.h"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace arbor {
namespace {
Verbosity g_verbosity = Verbosity::normal;

void emit(const std::string& line) {
  std::fputs(("arbormesh: " + line + "\n").c_str(), stderr);
  std::fflush(stderr);
}

std::string fmt_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}
}  // namespace

void set_verbosity(Verbosity v) { g_verbosity = v; }
Verbosity verbosity() { return g_verbosity; }

void log_info(const std::string& msg) {
  if (g_verbosity >= Verbosity::normal) emit(msg);
}
void log_detail(const std::string& msg) {
  if (g_verbosity >= Verbosity::verbose) emit(msg);
}
void log_warning(const std::string& msg) { emit("warning: " + msg); }

StageLog::StageLog(std::string name) : name_(std::move(name)) { log_info(name_ + " ..."); }

double StageLog::finish(const std::string& summary) {
  const double s = clock_.seconds();
  if (!done_) {
    done_ = true;
    log_info(name_ + " done in " + fmt_seconds(s) + (summary.empty() ? "" : " (" + summary + ")"));
  }
  return s;
}

Progress::Progress(std::string label, int64_t total) : label_(std::move(label)), total_(total) {}

void Progress::update(int64_t done) {
  if (g_verbosity < Verbosity::normal || total_ <= 0) return;
  const int pct = static_cast<int>(100 * done / total_);
  if (pct / 10 == last_percent_ / 10 || clock_.seconds() < 1.0) return;
  last_percent_ = pct;
  emit(label_ + " " + std::to_string(pct) + " %");
}

int64_t peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream is(line.substr(6));
      int64_t kb = 0;
      is >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

void reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  if (out) out << "5";
}

}  // namespace arbor
