#pragma once
// Files written whole or not at all, and folders published whole: what every command that writes
// (a run, an export, a calibration report) shares. The standard library and POSIX only.

#include <filesystem>
#include <string>

namespace props {

// Writes `content` to a temporary file beside `path`, then renames it over `path`: a reader sees
// the old file or the whole new one. Throws InputError when the folder cannot be written.
void writeFileAtomically(const std::string& path, const std::string& content);

// The current time, UTC, as 20261213T101500Z.
std::string utcStamp();

// A run folder is filled beside its final name and renamed in whole, so a failed run leaves
// nothing: makeStagingFolder creates the hidden folder beside `dir` (and `dir`'s parent);
// publishFolder renames it to `dir` (replacing an empty `dir`), or removes it and throws
// InputError. Both throw InputError when the folders cannot be made.
std::filesystem::path makeStagingFolder(const std::filesystem::path& dir);
void publishFolder(const std::filesystem::path& staging, const std::filesystem::path& dir);
// The same without removing `staging` or throwing when `dir` exists and is not empty (another
// process took the name first): false then.
bool tryPublishFolder(const std::filesystem::path& staging, const std::filesystem::path& dir);

}  // namespace props
