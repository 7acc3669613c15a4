#pragma once
// Work that may crash, hang or eat memory inside a library we do not control (OpenCASCADE on a
// corrupt file) runs in a child process: a fork of this one, under a time and memory limit, that
// hands back its result as bytes. Whatever happens in the child, the caller gets an outcome.

#include <functional>
#include <string>

namespace props {

struct IsolationLimits {
  double time_limit_s = 300.0;       // wall clock, then the child is killed
  double memory_limit_mib = 8192.0;  // address space the child may add to what it inherits
};

enum class IsolatedOutcome {
  kOk,           // the work returned; payload is its result
  kFailed,       // the work threw; payload is the exception's message
  kCrashed,      // the child died of a signal (segfault, abort, ...); signal names it
  kTimedOut,     // the time limit was reached
  kOutOfMemory,  // the work ran out of memory under the limit (bad_alloc, or killed for it)
};

struct IsolatedResult {
  IsolatedOutcome outcome = IsolatedOutcome::kFailed;
  std::string payload;
  int signal = 0;
};

// Runs `work` in a forked child and returns what came of it. The child writes no core file and
// leaves by _exit, so nothing of this process (buffers, databases, temporary files) is touched
// twice. Call it where this process runs no other thread that the work would need.
IsolatedResult runIsolated(const std::function<std::string()>& work, const IsolationLimits& limits);

// "a segfault (SIGSEGV)" and the like, for messages.
std::string describeSignal(int signal);

}  // namespace props
