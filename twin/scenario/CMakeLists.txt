# Scenario files in YAML (yaml-cpp).
find_package(yaml-cpp REQUIRED)

add_library(props_scenario scenario_loader.cpp)
add_library(props::scenario ALIAS props_scenario)
target_link_libraries(props_scenario PUBLIC props::core PRIVATE props::export props::toolpath yaml-cpp
                                                          props_warnings)
