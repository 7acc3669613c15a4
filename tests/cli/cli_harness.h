#pragma once
// Running `props` as a user does, for the command-line tests: from the repository root, stdout and
// stderr together, with its exit status; and the small file helpers those tests share.

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>

namespace props_cli {

namespace fs = std::filesystem;
inline const std::string kSource = PROPS_SOURCE_DIR;
inline const std::string kExe = PROPS_EXE;

struct Result {
  int status = -1;
  std::string out;  // stdout and stderr together
};

// A shell command line from the repository root, stdout and stderr together.
inline Result shell(const std::string& line) {
  const std::string cmd = "cd '" + kSource + "' && " + line + " 2>&1";
  Result r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) r.out.append(buf.data(), n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

inline Result props(const std::string& args) {
  return shell("'" + kExe + "' " + args);
}

inline bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The whole file, bytes as they are.
inline std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The file's SHA-256 as `sha256sum` prints it (64 hex digits).
inline std::string sha256sum(const fs::path& p) {
  const std::string cmd = "sha256sum '" + p.string() + "'";
  std::string out;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::array<char, 256> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  ::pclose(pipe);
  return out.substr(0, 64);
}

// A fresh path in the temporary folder: `prefix` + `name`, removed if it is there.
inline fs::path scratchPath(const std::string& prefix, const std::string& name) {
  const fs::path p = fs::temp_directory_path() / (prefix + name);
  fs::remove_all(p);
  return p;
}

}  // namespace props_cli
