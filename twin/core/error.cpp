#include "twin/core/error.h"

namespace props {

void demandFailed(const char* condition, const char* file, int line) {
  throw std::logic_error(std::string("internal invariant failed: ") + condition + " at " + file +
                         ":" + std::to_string(line));
}

std::string placeIn(const std::string& file, int line, int column) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  if (line > 0 && column > 0) s += ":" + std::to_string(column);
  return s;
}

}  // namespace props
