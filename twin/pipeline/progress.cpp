#include "twin/pipeline/progress.h"

#include <algorithm>
#include <cstdio>

#include <unistd.h>

namespace props {

Progress::Progress(bool enabled)
    : active_(enabled && isatty(STDERR_FILENO) == 1),
      started_(std::chrono::steady_clock::now()),
      last_(started_ - std::chrono::seconds(1)) {}

Progress::~Progress() {
  clear();
}

void Progress::update(const std::string& stage, double fraction) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(100) && fraction < 1.0) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - started_).count();
  const int percent = static_cast<int>(100.0 * std::clamp(fraction, 0.0, 1.0));
  std::fprintf(stderr, "\r\033[Kprops: %s %3d %% (%.1f s)", stage.c_str(), percent, elapsed);
  std::fflush(stderr);
  shown_ = true;
}

void Progress::clear() {
  if (!active_ || !shown_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace props
