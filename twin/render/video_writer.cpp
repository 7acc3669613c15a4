#include "twin/render/video_writer.h"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "twin/core/error.h"

extern char** environ;

namespace props {
namespace fs = std::filesystem;

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : path_(path), width_(width), height_(height) {
  if (width % 2 || height % 2) {
    throw InputError(path + ": the video size " + std::to_string(width) + "x" +
                     std::to_string(height) + " must be even both ways (H.264 yuv420p)");
  }
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(path + ": no folder " + dir.string());
  partial_ =
      (dir / ("." + target.filename().string() + ".partial" + std::to_string(::getpid()))).string();
  const std::string log = partial_ + ".log";

  std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is reported by write(), not by a signal
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) throw InputError(path + ": cannot make a pipe to ffmpeg");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[0], 0);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[1]);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  char size[32], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::vector<std::string> args = {
      "ffmpeg",   "-nostdin",  "-hide_banner", "-loglevel", "error",   "-y",       "-f",
      "rawvideo", "-pix_fmt",  "rgb24",        "-s",        size,      "-r",       rate,
      "-i",       "-",         "-c:v",         "libx264",   "-preset", "veryfast", "-pix_fmt",
      "yuv420p",  "-movflags", "+faststart",   "-f",        "mp4",     partial_};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fd[0]);
  if (rc != 0) {
    ::close(pipe_fd[1]);
    throw InputError(path + ": cannot start ffmpeg (is it installed?)");
  }
  pid_ = pid;
  fd_ = pipe_fd[1];
}

VideoWriter::~VideoWriter() {
  if (pid_ < 0) return;
  stop();
  ::kill(pid_, SIGTERM);
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  std::error_code ec;
  fs::remove(partial_, ec);
  fs::remove(partial_ + ".log", ec);
}

void VideoWriter::write(const RgbImage& frame) {
  if (frame.width != width_ || frame.height != height_) {
    throw InputError(path_ + ": frame " + std::to_string(frames_) + " is " +
                     std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                     ", expected " + std::to_string(width_) + "x" + std::to_string(height_));
  }
  const std::uint8_t* p = frame.rgb.data();
  std::size_t left = frame.rgb.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw InputError(path_ + ": ffmpeg stopped taking frames");
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  ++frames_;
}

// Closes the pipe: ffmpeg sees the end of its input.
void VideoWriter::stop() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void VideoWriter::finish() {
  stop();
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  std::error_code ec;
  const std::string log = partial_ + ".log";
  std::ifstream in(log);
  std::stringstream messages;
  messages << in.rdbuf();
  fs::remove(log, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove(partial_, ec);
    throw InputError(path_ + ": ffmpeg failed: " + messages.str());
  }
  fs::rename(partial_, path_, ec);
  if (ec) {
    fs::remove(partial_, ec);
    throw InputError(path_ + ": cannot write the video: " + ec.message());
  }
}

}  // namespace props
