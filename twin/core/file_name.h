#pragma once
// Names from input files that become part of a path (the scenario's name in the run folder's
// name, a camera's name in its image's) must stay one harmless file-name component: nothing the
// program writes may land outside the run folder, the database and the paths a flag names.

#include <string>

namespace props {

// At most this many characters.
constexpr std::size_t kMaxFileNameLength = 100;

// Letters, digits, '_', '-', '.' and '+', not starting with '.', 1 to kMaxFileNameLength long:
// no separator, no "..", no space, newline, NUL or other control character.
bool isSafeFileName(const std::string& name);

// What isSafeFileName refuses, said for a message: "expected a file name of letters, digits, ...".
const char* safeFileNameRule();

// `name` made safe: each other character replaced by '_', a leading '.' too, cut to
// kMaxFileNameLength; "unnamed" for an empty name.
std::string safeFileNameFrom(const std::string& name);

}  // namespace props
