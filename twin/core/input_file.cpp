#include "twin/core/input_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "twin/core/error.h"

namespace props {

void checkInputFile(const std::string& path, const char* what, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    throw InputError(path + ": cannot open the " + what + ": no such file");
  }
  if (!fs::is_regular_file(status)) {
    const char* kind = fs::is_directory(status)        ? "a folder"
                       : fs::is_character_file(status) ? "a character device"
                       : fs::is_block_file(status)     ? "a block device"
                       : fs::is_fifo(status)           ? "a FIFO"
                       : fs::is_socket(status)         ? "a socket"
                                                       : "not a regular file";
    throw InputError(path + ": cannot read the " + what + ": it is " + kind +
                     ", not a regular file");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read the " + what + ": " + ec.message());
  if (size > max_bytes) {
    throw InputError(path + ": the " + what + " is " + std::to_string(size) +
                     " bytes; the limit is " + std::to_string(max_bytes) + " bytes");
  }
}

std::string readInputFile(const std::string& path, const char* what, std::uintmax_t max_bytes) {
  checkInputFile(path, what, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace props
