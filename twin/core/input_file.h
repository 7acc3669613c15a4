#pragma once
// Input files are read only when they are regular files of a sane size: a link to /dev/zero, a
// FIFO, a folder or a file of many gigabytes is refused before anything is read.

#include <cstdint>
#include <string>

namespace props {

constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{1} << 30;  // 1 GiB

// Throws InputError naming `path` and saying what it is (`what`: "mesh file", "scenario", ...)
// when it does not exist, is not a regular file (after links) or is larger than `max_bytes`.
void checkInputFile(const std::string& path, const char* what,
                    std::uintmax_t max_bytes = kMaxInputFileBytes);

// The whole file, after checkInputFile.
std::string readInputFile(const std::string& path, const char* what,
                          std::uintmax_t max_bytes = kMaxInputFileBytes);

}  // namespace props
