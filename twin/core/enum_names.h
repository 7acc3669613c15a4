#pragma once
// One name table per enum: toString and every parser (scenario files, command-line flags, the
// database) read the same table, so a name is spelt in one place. Each enum that has names
// specialises enumNames() beside its toString.

#include <string>
#include <utility>
#include <vector>

namespace props {

template <class Enum>
const std::vector<std::pair<Enum, const char*>>& enumNames();

// The value named `name`; false (and `value` untouched) for any other name.
template <class Enum>
bool enumFrom(const std::string& name, Enum& value) {
  for (const auto& [e, n] : enumNames<Enum>()) {
    if (name == n) {
      value = e;
      return true;
    }
  }
  return false;
}

// The names, in the table's order, joined by ", " and the last by `last` (for messages:
// "expected one of a, b, c" or "expected a, b or c").
template <class Enum>
std::string enumNameList(const char* last = ", ") {
  const auto& t = enumNames<Enum>();
  std::string list;
  for (std::size_t i = 0; i < t.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == t.size() ? last : ", ") + std::string(t[i].second);
  }
  return list;
}

// The value's name from the table ("?" for a value not in it).
template <class Enum>
const char* enumName(Enum value) {
  for (const auto& [e, n] : enumNames<Enum>()) {
    if (e == value) return n;
  }
  return "?";
}

}  // namespace props
