#include "core/isolate.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "core/errors.h"

namespace arbor {
namespace {

// The first byte of the child's answer says what follows.
enum : char {
  kResult = 'R',
  kInvalid = 'I',
  kTopology = 'T',
  kIo = 'O',
  kStage = 'S',
  kOther = 'X'
};

void write_all(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) ::_exit(3);
    p += w;
    n -= static_cast<size_t>(w);
  }
}

[[noreturn]] void child(int fd, const std::function<std::string()>& work) {
  const char* keep = std::getenv("ARBOR_ISOLATE_STDERR");
  if (keep == nullptr || std::string(keep) != "1") {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, STDERR_FILENO);
  }
  std::string out;
  try {
    out = std::string(1, kResult) + work();
  } catch (const TopologyError& e) {
    out = std::string(1, kTopology) + e.what();
  } catch (const IoError& e) {
    out = std::string(1, kIo) + e.what();
  } catch (const InvalidInput& e) {
    out = std::string(1, kInvalid) + e.what();
  } catch (const StageError& e) {
    out = std::string(1, kStage) + e.what();
  } catch (const std::exception& e) {
    out = std::string(1, kOther) + e.what();
  } catch (...) {
    out = std::string(1, kOther) + "unknown exception";
  }
  write_all(fd, out.data(), out.size());
  ::close(fd);
  ::_exit(0);  // no destructors, no atexit handlers: the parent owns every resource
}

// A forked child has one thread. When another thread of the parent held a lock at the
// moment of the fork (an allocator's, e.g. AddressSanitizer's, which GCC 12's runtime does
// not take around fork), the child waits on it for ever: it is then single-threaded and
// blocked in futex(2), which nothing can wake. True when /proc shows exactly that.
bool deadlocked(pid_t pid) {
  const std::string dir = "/proc/" + std::to_string(pid);
  std::ifstream status(dir + "/status");
  std::string line;
  bool one_thread = false;
  while (std::getline(status, line))
    if (line.rfind("Threads:", 0) == 0) one_thread = std::atoi(line.c_str() + 8) == 1;
  if (!one_thread) return false;
  std::ifstream sc(dir + "/syscall");
  long nr = -1;
  if (!(sc >> nr)) return false;
#if defined(__x86_64__)
  return nr == 202;  // futex
#elif defined(__aarch64__)
  return nr == 98;  // futex
#else
  return false;
#endif
}

// One run of `work` in a child. Returns false when the child deadlocked at its start
// (it is then killed); otherwise fills `got` and `status`.
bool run_child(const std::function<std::string()>& work, const std::string& what, std::string& got,
               int& status) {
  int fds[2];
  if (::pipe(fds) != 0)
    throw IoError(what + ": cannot create a pipe for the reader: " + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw IoError(what + ": cannot start the reader process: " + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    child(fds[1], work);
  }
  ::close(fds[1]);
  got.clear();
  char buf[1 << 16];
  int stuck = 0;  // consecutive half-second checks that found the child deadlocked
  bool killed = false;
  for (;;) {
    pollfd pfd{fds[0], POLLIN, 0};
    const int ready = ::poll(&pfd, 1, 500);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      stuck = got.empty() && deadlocked(pid) ? stuck + 1 : 0;
      if (stuck >= 4) {
        ::kill(pid, SIGKILL);
        killed = true;
        break;
      }
      continue;
    }
    const ssize_t r = ::read(fds[0], buf, sizeof buf);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got.append(buf, static_cast<size_t>(r));
  }
  ::close(fds[0]);
  status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return !killed;
}

}  // namespace

std::string run_isolated(const std::function<std::string()>& work, const std::string& what) {
  std::string got;
  int status = 0;
  // A child that deadlocked at its start is started again (the lock it waited for was
  // only held at that moment); three tries.
  bool ran = false;
  for (int attempt = 0; attempt < 3 && !ran; ++attempt) ran = run_child(work, what, got, status);
  if (!ran)
    throw IoError(what +
                  ": cannot read the file: the reader process hung three times at its start");
  const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  // How the child ended (a signal here, an exit status under a sanitizer) is left out of
  // the message, which must not depend on the build.
  if (!clean || got.empty())
    throw IoError(
        what +
        ": cannot read the file: the reader crashed on it (a corrupt file, or not of its format)");
  const std::string body = got.substr(1);
  switch (got[0]) {
    case kResult:
      return body;
    case kTopology:
      throw TopologyError(body);
    case kIo:
      throw IoError(body);
    case kInvalid:
      throw InvalidInput(body);
    case kStage:
      throw StageError(body);
    default:
      throw IoError(what + ": " + body);
  }
}

}  // namespace arbor
