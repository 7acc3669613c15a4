// The table of controller languages: one line a language, its spec defined in its own file.
// Everything else (the scenario's outputs.export, props export --lang, the fuzzers) takes the
// names from here.
#include "twin/export/export.h"

namespace props {
namespace exporting {

const LanguageSpec& nachiLanguage();     // nachi.cpp
const LanguageSpec& krlLanguage();       // krl.cpp
const LanguageSpec& rapidLanguage();     // rapid.cpp
const LanguageSpec& fanucLanguage();     // fanuc.cpp
const LanguageSpec& informLanguage();    // inform.cpp
const LanguageSpec& urscriptLanguage();  // urscript.cpp

}  // namespace exporting

const std::vector<Language>& allLanguages() {
  using namespace exporting;
  static const std::vector<Language> table = {&nachiLanguage(),  &krlLanguage(),
                                              &rapidLanguage(),  &fanucLanguage(),
                                              &informLanguage(), &urscriptLanguage()};
  return table;
}

}  // namespace props
