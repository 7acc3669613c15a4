#include "twin/process/isolated_call.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <poll.h>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <stdexcept>
#include <thread>

#include "twin/core/error.h"

namespace props {
namespace {

// The child's first byte says what the rest is.
constexpr char kResult = 'R', kError = 'E', kNoMemory = 'M';

bool writeAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// The address space this process holds now (VmSize), in bytes.
double addressSpaceBytes() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0.0;
  statm >> pages;
  return pages * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

[[noreturn]] void runChild(int fd, const std::function<std::string()>& work,
                           const IsolationLimits& limits, double inherited_bytes) {
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  const double cap = inherited_bytes + limits.memory_limit_mib * 1024.0 * 1024.0;
  if (std::isfinite(cap) && cap < 9e18) {
    const rlimit as{static_cast<rlim_t>(cap), static_cast<rlim_t>(cap)};
    ::setrlimit(RLIMIT_AS, &as);
  }
  std::string message;
  try {
    message = kResult + work();
  } catch (const std::bad_alloc&) {
    message = std::string(1, kNoMemory);
  } catch (const std::exception& e) {
    message = kError + std::string(e.what());
  } catch (...) {
    message = kError + std::string("an unknown exception");
  }
  _exit(writeAll(fd, message.data(), message.size()) ? 0 : 3);
}

}  // namespace

std::string describeSignal(int signal) {
  switch (signal) {
    case SIGSEGV:
      return "a segmentation fault (SIGSEGV)";
    case SIGBUS:
      return "a bus error (SIGBUS)";
    case SIGABRT:
      return "an abort (SIGABRT)";
    case SIGFPE:
      return "a floating-point exception (SIGFPE)";
    case SIGILL:
      return "an illegal instruction (SIGILL)";
    case SIGKILL:
      return "SIGKILL";
    default:
      return "signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  }
}

IsolatedResult runIsolated(const std::function<std::string()>& work,
                           const IsolationLimits& limits) {
  PROPS_DEMAND(limits.time_limit_s > 0.0 && limits.memory_limit_mib > 0.0);
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const double inherited = addressSpaceBytes();
  std::fflush(nullptr);  // nothing buffered here may be written twice, by the child too
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    runChild(fds[1], work, limits, inherited);
  }
  ::close(fds[1]);

  // Read until the child closes its end, or the time is up.
  using Clock = std::chrono::steady_clock;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(std::min(limits.time_limit_s, 1e7)));
  std::string bytes;
  bool timed_out = false;
  char buffer[1 << 16];
  for (;;) {
    const double left_ms =
        std::chrono::duration<double, std::milli>(deadline - Clock::now()).count();
    if (left_ms <= 0.0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min(left_ms + 1.0, 60000.0)));
    if (ready < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (ready == 0) continue;
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (n == 0) break;
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }

  IsolatedResult r;
  if (timed_out) {
    r.outcome = IsolatedOutcome::kTimedOut;
    return r;
  }
  if (WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
    r.outcome = r.signal == SIGKILL ? IsolatedOutcome::kOutOfMemory : IsolatedOutcome::kCrashed;
    return r;
  }
  if (bytes.empty() || WEXITSTATUS(status) != 0) {
    r.outcome = IsolatedOutcome::kCrashed;
    r.payload = "the child process exited with status " + std::to_string(WEXITSTATUS(status)) +
                " without a result";
    return r;
  }
  const char kind = bytes[0];
  r.payload = bytes.substr(1);
  r.outcome = kind == kResult     ? IsolatedOutcome::kOk
              : kind == kNoMemory ? IsolatedOutcome::kOutOfMemory
                                  : IsolatedOutcome::kFailed;
  return r;
}

}  // namespace props
