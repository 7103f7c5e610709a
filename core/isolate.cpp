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

constexpr size_t kHeader = 1 + sizeof(uint64_t);  // kind, then the body's length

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
  // The answer: its kind (one byte), its length (8 bytes), then the bytes themselves,
  // written from where they are (no copy), so that the parent can size its buffer once.
  char kind = kResult;
  std::string body;
  try {
    body = work();
  } catch (const TopologyError& e) {
    kind = kTopology, body = e.what();
  } catch (const IoError& e) {
    kind = kIo, body = e.what();
  } catch (const InvalidInput& e) {
    kind = kInvalid, body = e.what();
  } catch (const StageError& e) {
    kind = kStage, body = e.what();
  } catch (const std::exception& e) {
    kind = kOther, body = e.what();
  } catch (...) {
    kind = kOther, body = "unknown exception";
  }
  char header[kHeader];
  header[0] = kind;
  const uint64_t n = body.size();
  std::memcpy(header + 1, &n, sizeof n);
  write_all(fd, header, sizeof header);
  write_all(fd, body.data(), body.size());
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
bool run_child(const std::function<std::string()>& work, const std::string& what, char& kind,
               std::string& got, bool& complete, int& status) {
  int fds[2];
  if (::pipe(fds) != 0)
    throw IoError(what + ": cannot create a pipe for the reader: " + std::strerror(errno));
  ::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);  // fewer switches for a large surface (best effort)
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
  char header[kHeader];
  size_t have = 0;  // bytes received: the header's, then the body's
  bool sized = false, overflow = false;
  int stuck = 0;  // consecutive half-second checks that found the child deadlocked
  bool killed = false;
  for (;;) {
    pollfd pfd{fds[0], POLLIN, 0};
    const int ready = ::poll(&pfd, 1, 500);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      stuck = !sized && have == 0 && deadlocked(pid) ? stuck + 1 : 0;
      if (stuck >= 4) {
        ::kill(pid, SIGKILL);
        killed = true;
        break;
      }
      continue;
    }
    // The header, then the body into its sized buffer; one byte past it means the answer
    // is not what the header announced.
    char extra = 0;
    char* into = !sized ? header + have : (have < got.size() ? &got[have] : &extra);
    const size_t room = !sized ? kHeader - have : (have < got.size() ? got.size() - have : 1);
    const ssize_t r = ::read(fds[0], into, room);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    if (into == &extra) {
      overflow = true;
      break;
    }
    have += static_cast<size_t>(r);
    if (!sized && have == kHeader) {
      uint64_t n = 0;
      std::memcpy(&n, header + 1, sizeof n);
      kind = header[0];
      got.resize(static_cast<size_t>(n));
      sized = true;
      have = 0;
    }
  }
  complete = sized && !overflow && have == got.size();
  ::close(fds[0]);
  status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return !killed;
}

}  // namespace

std::string run_isolated(const std::function<std::string()>& work, const std::string& what) {
  std::string got;
  char kind = 0;
  bool complete = false;
  int status = 0;
  // A child that deadlocked at its start is started again (the lock it waited for was
  // only held at that moment); three tries.
  bool ran = false;
  for (int attempt = 0; attempt < 3 && !ran; ++attempt)
    ran = run_child(work, what, kind, got, complete, status);
  if (!ran)
    throw IoError(what +
                  ": cannot read the file: the reader process hung three times at its start");
  const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  // How the child ended (a signal here, an exit status under a sanitizer) is left out of
  // the message, which must not depend on the build.
  if (!clean || !complete)
    throw IoError(
        what +
        ": cannot read the file: the reader crashed on it (a corrupt file, or not of its format)");
  const std::string& body = got;
  switch (kind) {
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
