// The table of tool-path patterns: one line a pattern, its spec defined in its own file.
#include "twin/toolpath/patterns.h"

namespace props {
namespace toolpath {

const PatternSpec& zigzagPattern();   // raster.cpp
const PatternSpec& onewayPattern();   // raster.cpp
const PatternSpec& contourPattern();  // contour.cpp
const PatternSpec& spiralPattern();   // spiral.cpp

}  // namespace toolpath

const std::vector<const PatternSpec*>& pathPatterns() {
  using namespace toolpath;
  static const std::vector<const PatternSpec*> table = {&zigzagPattern(), &onewayPattern(),
                                                        &contourPattern(), &spiralPattern()};
  return table;
}

const PatternSpec* patternNamed(const std::string& name) {
  for (const PatternSpec* p : pathPatterns()) {
    if (name == p->name) return p;
  }
  return nullptr;
}

std::string patternNameList(const char* last) {
  const std::vector<const PatternSpec*>& all = pathPatterns();
  std::string list;
  for (std::size_t i = 0; i < all.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == all.size() ? last : ", ") + std::string(all[i]->name);
  }
  return list;
}

}  // namespace props
