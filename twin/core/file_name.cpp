#include "twin/core/file_name.h"

namespace props {
namespace {

bool allowed(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.' || c == '+';
}

}  // namespace

bool isSafeFileName(const std::string& name) {
  if (name.empty() || name.size() > kMaxFileNameLength || name.front() == '.') return false;
  for (char c : name) {
    if (!allowed(c)) return false;
  }
  return true;
}

const char* safeFileNameRule() {
  return "expected a name of 1 to 100 letters, digits, '_', '-', '.' or '+', not starting with "
         "'.'";
}

std::string safeFileNameFrom(const std::string& name) {
  std::string out = name.substr(0, kMaxFileNameLength);
  for (char& c : out) {
    if (!allowed(c)) c = '_';
  }
  if (!out.empty() && out.front() == '.') out.front() = '_';
  return out.empty() ? "unnamed" : out;
}

}  // namespace props
