# The `props` command: the user interface, one file per subcommand.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(props_app STATIC
  commands.cpp
  info_command.cpp
  fk_command.cpp
  run_command.cpp
  report.cpp
  csv.cpp
  ik_command.cpp
  ik_bench_command.cpp
  ik_convergence_command.cpp
  db_command.cpp
  import_command.cpp
  render_support.cpp
  render_command.cpp
  video_command.cpp
)
target_link_libraries(props_app PUBLIC props::core props::urdf props::scenario props::db props::png props::cad props::render CLI11::CLI11
                                       nlohmann_json::nlohmann_json PRIVATE props_warnings)

# Tool paths on the die (planToolPaths) land in twin/cad after the import: images and videos
# draw and follow them once it is defined there.
file(GLOB PROPS_CAD_SOURCES ${PROJECT_SOURCE_DIR}/twin/cad/*.cpp)
foreach(source ${PROPS_CAD_SOURCES})
  file(STRINGS ${source} PROPS_PLAN_DEFINITION REGEX "^std::vector<ToolPath> planToolPaths\\(")
  if(PROPS_PLAN_DEFINITION)
    target_compile_definitions(props_app PRIVATE PROPS_HAVE_TOOL_PATHS)
  endif()
endforeach()

if(PROPS_HAVE_KDL)
  target_link_libraries(props_app PUBLIC props::kdl_reference)
endif()

add_executable(props main.cpp)
target_link_libraries(props PRIVATE props_app props_warnings)
set_target_properties(props PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
