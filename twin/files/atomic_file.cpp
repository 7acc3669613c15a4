#include "twin/files/atomic_file.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "twin/core/error.h"

namespace props {

void writeFileAtomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path tmp = target.parent_path() /
                       ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (folder missing or not writable)");
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot write: " + ec.message());
  }
}

std::string utcStamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

std::filesystem::path makeStagingFolder(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string() + ": cannot create the folder: " + ec.message());
  const fs::path staging =
      parent / ("." + dir.filename().string() + ".partial" + std::to_string(::getpid()));
  fs::create_directories(staging, ec);
  if (ec) throw InputError(staging.string() + ": cannot create the folder: " + ec.message());
  return staging;
}

bool tryPublishFolder(const std::filesystem::path& staging, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::remove(dir, ec);  // an empty folder given with --out (a full one is not removed)
  fs::rename(staging, dir, ec);
  return !ec;
}

void publishFolder(const std::filesystem::path& staging, const std::filesystem::path& dir) {
  if (tryPublishFolder(staging, dir)) return;
  std::error_code ec;
  std::filesystem::remove_all(staging, ec);
  throw InputError(dir.string() + ": cannot create the run folder");
}

}  // namespace props
