# Robot programs in controller languages: the only layer that knows them (../shared/STYLE.md).
add_library(props_export
  export.cpp
  export_support.cpp
  languages.cpp
  nachi.cpp
  krl.cpp
  rapid.cpp
  fanuc.cpp
  inform.cpp
  urscript.cpp
)
add_library(props::export ALIAS props_export)
target_link_libraries(props_export PUBLIC props::core PRIVATE props_warnings)
