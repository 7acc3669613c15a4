#pragma once
// The three tiers of checks: debug asserts (assert), always-on invariants (PROPS_DEMAND) and a
// thrown InputError for bad user input that names the file, the place and what was expected.

#include <stdexcept>
#include <string>

namespace props {

// Bad user input: a file, a flag, a key. The message is complete and meant for the user.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void demandFailed(const char* condition, const char* file, int line);

// "file:line: what" for messages about a place in a text file (line 0 leaves the line out).
std::string placeIn(const std::string& file, int line = 0, int column = 0);

}  // namespace props

// An invariant of PROPS itself; a violation is a bug, so it is checked in release builds too.
#define PROPS_DEMAND(condition) \
  ((condition) ? static_cast<void>(0) : ::props::demandFailed(#condition, __FILE__, __LINE__))
