#include "surface/headless_render.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkPolyData.h>
#include <vtkSMPTools.h>
#include <vtkSmartPointer.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace arbor {
namespace {

using Clock = std::chrono::steady_clock;

// Appends what arrives on fd to `text` until EOF (true), `stop_at` appears in it (true),
// or the deadline passes (false).
bool read_fd(int fd, std::string& text, Clock::time_point deadline, char stop_at = '\0') {
  char buf[4096];
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return true;
    text.append(buf, static_cast<size_t>(n));
    if (stop_at != '\0' && text.find(stop_at) != std::string::npos) return true;
  }
}

void stop_child(pid_t pid, int first_signal) {
  if (pid <= 0) return;
  ::kill(pid, first_signal);
  for (int i = 0; i < 50; ++i) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return;
    ::usleep(100000);
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const char* name = ::strsignal(WTERMSIG(status));
    return "killed by signal " + std::to_string(WTERMSIG(status)) +
           (name ? std::string(" (") + name + ")" : "");
  }
  return "ended with status " + std::to_string(status);
}

// The line of the child's stderr that says most: the last one mentioning an error, else
// the last one; whitespace collapsed, at most 240 characters.
std::string telling_line(const std::string& text) {
  std::string best, last;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    start = end + 1;
    // Terminal colour codes (ESC [ ... letter) and VTK's log prefix ("date (time) [thread]
    // file:line ERR| ").
    for (size_t esc = line.find('\x1b'); esc != std::string::npos; esc = line.find('\x1b', esc)) {
      size_t stop = esc + 1;
      if (stop < line.size() && line[stop] == '[')
        while (++stop < line.size() && !std::isalpha(static_cast<unsigned char>(line[stop]))) {
        }
      line.erase(esc, std::min(line.size(), stop + 1) - esc);
    }
    for (const char* tag : {"ERR| ", "WARN| ", "INFO| "}) {
      const size_t at = line.find(tag);
      if (at != std::string::npos) line = line.substr(at + std::strlen(tag));
    }
    std::string clean;
    for (char c : line) {
      const bool space = c == ' ' || c == '\t' || c == '\r';
      if (space && (clean.empty() || clean.back() == ' ')) continue;
      clean += space ? ' ' : c;
    }
    while (!clean.empty() && clean.back() == ' ') clean.pop_back();
    if (clean.empty()) continue;
    last = clean;
    if (clean.find("ERR") != std::string::npos || clean.find("rror") != std::string::npos ||
        clean.find("bad X server") != std::string::npos)
      best = clean;
  }
  std::string s = best.empty() ? last : best;
  if (s.size() > 240) s = s.substr(0, 237) + "...";
  return s;
}

// A private X server on a free display number; stopped by the destructor.
class Xvfb {
 public:
  ~Xvfb() { stop_child(pid_, SIGTERM); }

  // Returns "" when the server is up (display() names it), else why not.
  std::string start(double timeout_s) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return std::string("pipe: ") + std::strerror(errno);
    const std::string fd_text = std::to_string(fds[1]);
    std::vector<std::string> args = {"Xvfb", "-displayfd",   fd_text,     "-screen",
                                     "0",    "1920x1200x24", "-nolisten", "tcp"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      return std::string("fork: ") + std::strerror(errno);
    }
    if (pid == 0) {
      // Only async-signal-safe calls until exec.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(126);
      const int null = ::open("/dev/null", O_RDWR);
      if (null >= 0) {
        ::dup2(null, 0);
        ::dup2(null, 1);
        ::dup2(null, 2);
      }
      ::fcntl(fds[1], F_SETFD, 0);  // the display number is written here
      ::execvp("Xvfb", argv.data());
      ::_exit(127);
    }
    pid_ = pid;
    ::close(fds[1]);
    std::string text;
    const bool in_time = read_fd(fds[0], text,
                                 Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                    std::chrono::duration<double>(timeout_s)),
                                 '\n');
    ::close(fds[0]);
    const size_t nl = text.find('\n');
    if (!in_time || nl == std::string::npos || nl == 0) {
      std::string why = in_time ? "it ended before naming its display" : "it did not start in time";
      // The pipe closes as the server exits; its status follows a moment later.
      for (int i = 0; i < 40 && in_time; ++i) {
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
          pid_ = -1;
          why = WIFEXITED(status) && WEXITSTATUS(status) == 127
                    ? "Xvfb is not installed (not found on PATH)"
                    : "Xvfb " + describe_status(status);
          break;
        }
        ::usleep(50000);
      }
      return "cannot start Xvfb: " + why;
    }
    display_ = ":" + text.substr(0, nl);
    return "";
  }

  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

// A drawing child started by start_drawing: its pid and the read end of its stderr.
struct Drawing {
  pid_t pid = -1;
  int err = -1;
};

// Forks a child that draws `surface` into `temp_png` on `display` and returns at once;
// "" when it started, else why not.
std::string start_drawing(vtkPolyData& surface, const std::string& temp_png,
                          const RenderParams& params, const std::string& display, Drawing& child) {
  int err[2];
  if (::pipe2(err, O_CLOEXEC) != 0) return std::string("pipe: ") + std::strerror(errno);
  std::fflush(nullptr);  // nothing buffered is written twice
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(err[0]);
    ::close(err[1]);
    return std::string("fork: ") + std::strerror(errno);
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(126);
    ::dup2(err[1], 2);
    const int null = ::open("/dev/null", O_RDWR);
    if (null >= 0) ::dup2(null, 1);
    ::setenv("DISPLAY", display.c_str(), 1);
    // The parent's thread pools do not exist in this child: draw on this thread only.
    vtkSMPTools::SetBackend("Sequential");
    int code = 0;
    try {
      render_png_direct(surface, temp_png, params);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      code = 1;
    }
    std::fflush(stderr);
    ::_exit(code);
  }
  ::close(err[1]);
  child.pid = pid;
  child.err = err[0];
  return "";
}

// Waits (at most timeout_s from now) for a drawing child; "" when `temp_png` was written.
std::string finish_drawing(Drawing& child, const std::string& temp_png, double timeout_s) {
  std::string text;
  const bool in_time = read_fd(child.err, text,
                               Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(timeout_s)));
  ::close(child.err);
  const pid_t pid = child.pid;
  child = Drawing{};
  if (!in_time) {
    stop_child(pid, SIGKILL);
    return "the renderer did not finish within " + std::to_string(static_cast<int>(timeout_s)) +
           " s";
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  struct stat st {};
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && ::stat(temp_png.c_str(), &st) == 0 &&
      st.st_size > 0)
    return "";
  const std::string line = telling_line(text);
  return "the renderer failed (" + describe_status(status) + ")" +
         (line.empty() ? "" : ": " + line);
}

}  // namespace

struct BackgroundRender::State {
  vtkSmartPointer<vtkPolyData> surface;
  RenderParams params;
  HeadlessParams headless;
  AtomicOutput out;
  std::vector<std::string> reasons;
  int next = 0;  // the next way to try: 0 $DISPLAY, 1 a private Xvfb, 2 none left
  std::unique_ptr<Xvfb> server;
  Drawing child;
  bool done = false;
  State(vtkPolyData& s, const std::string& png, const RenderParams& p, const HeadlessParams& h)
      : surface(&s), params(p), headless(h), out(png) {}

  // Starts the next way that can be tried; false when none is left.
  bool start_next() {
    while (next < 2) {
      const int way = next++;
      if (way == 0) {
        const char* d = std::getenv("DISPLAY");
        if (!headless.try_display || d == nullptr || *d == '\0') continue;
        const std::string why = start_drawing(*surface, out.temp_path(), params, d, child);
        if (why.empty()) return true;
        reasons.push_back("on DISPLAY=" + std::string(d) + ": " + why);
      } else {
        if (!headless.try_xvfb) continue;
        server = std::make_unique<Xvfb>();
        std::string why = server->start(std::min(headless.timeout_s, 20.0));
        if (why.empty())
          why = start_drawing(*surface, out.temp_path(), params, server->display(), child);
        if (why.empty()) return true;
        reasons.push_back(why);
        server.reset();
      }
    }
    return false;
  }
};

BackgroundRender::BackgroundRender(vtkPolyData& surface, const std::string& png_path,
                                   const RenderParams& params, const HeadlessParams& headless) {
  if (surface.GetNumberOfCells() == 0)
    throw InvalidInput(png_path + ": the surface to render has no cells");
  state_ = std::make_unique<State>(surface, png_path, params, headless);
  state_->start_next();
}

BackgroundRender::~BackgroundRender() {
  if (state_ && state_->child.pid > 0) {
    ::close(state_->child.err);
    stop_child(state_->child.pid, SIGKILL);
  }
}

std::string BackgroundRender::finish() {
  State& st = *state_;
  if (st.done) return "already finished";
  st.done = true;
  while (st.child.pid > 0) {
    const bool on_display = st.server == nullptr;
    const std::string why = finish_drawing(st.child, st.out.temp_path(), st.headless.timeout_s);
    st.server.reset();  // the private server is stopped as soon as its drawing ends
    if (why.empty()) {
      st.out.commit();
      return "";
    }
    const char* d = std::getenv("DISPLAY");
    st.reasons.push_back(on_display ? "on DISPLAY=" + std::string(d ? d : "") + ": " + why : why);
    if (!st.start_next()) break;
  }
  if (st.reasons.empty()) return "no display to render on ($DISPLAY unset and Xvfb not allowed)";
  std::string all;
  for (const auto& r : st.reasons) all += (all.empty() ? "" : "; ") + r;
  return all;
}

std::string render_png_headless(vtkPolyData& surface, const std::string& png_path,
                                const RenderParams& params, const HeadlessParams& headless) {
  return BackgroundRender(surface, png_path, params, headless).finish();
}

}  // namespace arbor
