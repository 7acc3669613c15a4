#pragma once
// A one-line progress indicator on stderr for long stages: the stage's name, the share done and
// the time since the run began, redrawn at most ten times a second. Silent unless stderr is a
// terminal and it is enabled (off under --json and --quiet).

#include <chrono>
#include <string>

namespace props {

class Progress {
 public:
  explicit Progress(bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  bool active() const { return active_; }
  // The stage now running and its share done (0 to 1).
  void update(const std::string& stage, double fraction);
  // Clears the line (before other output, and at the end).
  void clear();

 private:
  bool active_ = false;
  bool shown_ = false;
  std::chrono::steady_clock::time_point started_, last_;
};

}  // namespace props
