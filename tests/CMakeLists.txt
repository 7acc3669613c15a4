# Tests: unit tests of each layer (tests/unit), the KDL reference test (tests/reference) and the
# command-line tests (tests/cli), all through ctest.
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)

set(PROPS_TEST_DEFINITIONS
    PROPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PROPS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    PROPS_EXE="$<TARGET_FILE:props>")

add_executable(props_unit_tests
  unit/geometry_test.cpp
  unit/polyhedron_test.cpp
  unit/kinematics_test.cpp
  unit/mesh_test.cpp
  unit/hull_test.cpp
  unit/urdf_test.cpp
  unit/scenario_test.cpp
  unit/ik_test.cpp
  unit/db_test.cpp
  unit/collision_test.cpp
  unit/isolated_call_test.cpp
  unit/export_gate_test.cpp
)
pkg_check_modules(PROPS_TEST_SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
target_link_libraries(props_unit_tests PRIVATE props::core props::process props::hull props::urdf props::scenario props::db props::collision
                                               PkgConfig::PROPS_TEST_SQLITE3
                                               GTest::gtest_main props_warnings)
target_compile_definitions(props_unit_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
gtest_discover_tests(props_unit_tests DISCOVERY_TIMEOUT 60)

# The physics twin: Bullet runs of synthetic dies (tests/unit/physics_fixtures.h).
add_executable(props_physics_tests unit/physics_test.cpp unit/force_run_test.cpp
                                   unit/simulate_stage_test.cpp unit/pipeline_test.cpp)
target_include_directories(props_physics_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(props_physics_tests PRIVATE props::pipeline props::physics props::urdf
                                                  props::scenario GTest::gtest_main props_warnings)
target_compile_definitions(props_physics_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
gtest_discover_tests(props_physics_tests DISCOVERY_TIMEOUT 60)

# Robot programs: the six languages' writers and readers (twin/export).
add_executable(props_export_tests unit/export_test.cpp)
target_link_libraries(props_export_tests PRIVATE props::export props::urdf GTest::gtest_main
                                                 props_warnings)
target_compile_definitions(props_export_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
gtest_discover_tests(props_export_tests DISCOVERY_TIMEOUT 60)

# The good path: OMPL repair, marking and runs (planners/).
add_executable(props_planner_tests unit/planner_test.cpp unit/layout_test.cpp)
target_link_libraries(props_planner_tests PRIVATE props::planners props::urdf props::scenario
                                                  GTest::gtest_main props_warnings)
target_compile_definitions(props_planner_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
gtest_discover_tests(props_planner_tests DISCOVERY_TIMEOUT 60)

# KDL is a reference for tests only (liborocos-kdl-dev, libkdl-parser-dev); its pkg-config file
# is broken, so the libraries are named directly.
find_path(PROPS_KDL_INCLUDE kdl/chain.hpp REQUIRED)
find_path(PROPS_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp REQUIRED)
add_executable(props_kdl_tests reference/kdl_fk_test.cpp)
target_include_directories(props_kdl_tests SYSTEM PRIVATE ${PROPS_KDL_INCLUDE} ${PROPS_KDL_PARSER_INCLUDE})
target_link_libraries(props_kdl_tests PRIVATE props::core props::urdf -lkdl_parser -lorocos-kdl
                                              -lurdfdom_model GTest::gtest_main props_warnings)
target_compile_definitions(props_kdl_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
gtest_discover_tests(props_kdl_tests DISCOVERY_TIMEOUT 60)

add_executable(props_cli_tests cli/cli_test.cpp cli/collide_cli_test.cpp cli/render_cli_test.cpp
                               cli/check_cli_test.cpp cli/export_cli_test.cpp
                               cli/layout_cli_test.cpp)
target_link_libraries(props_cli_tests PRIVATE nlohmann_json::nlohmann_json props::png
                                              GTest::gtest_main props_warnings)
target_compile_definitions(props_cli_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
add_dependencies(props_cli_tests props)
gtest_discover_tests(props_cli_tests DISCOVERY_TIMEOUT 60)

# Benchmarks: programs that print numbers (not run by ctest).
add_executable(props_db_bench bench/db_bench.cpp)
target_link_libraries(props_db_bench PRIVATE props::db props_warnings)
set_target_properties(props_db_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(props_physics_bench bench/physics_bench.cpp)
target_include_directories(props_physics_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(props_physics_bench PRIVATE props::physics props::cad props::urdf
                                                  props::scenario props_warnings)
target_compile_definitions(props_physics_bench PRIVATE ${PROPS_TEST_DEFINITIONS})
set_target_properties(props_physics_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(props_plan_bench bench/plan_bench.cpp)
target_link_libraries(props_plan_bench PRIVATE props::pipeline props::planners props_warnings)
target_compile_definitions(props_plan_bench PRIVATE ${PROPS_TEST_DEFINITIONS})
set_target_properties(props_plan_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(props_toolpath_bench bench/toolpath_bench.cpp)
target_link_libraries(props_toolpath_bench PRIVATE props::cad props_warnings)
target_compile_definitions(props_toolpath_bench PRIVATE ${PROPS_TEST_DEFINITIONS})
set_target_properties(props_toolpath_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The CAD adapter, checked against OpenCASCADE's own evaluation.
add_executable(props_cad_tests unit/cad_test.cpp)
target_link_libraries(props_cad_tests PRIVATE props::cad props_occt GTest::gtest_main
                                              props_warnings)
target_compile_definitions(props_cad_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
gtest_discover_tests(props_cad_tests DISCOVERY_TIMEOUT 60)

add_executable(props_render_bench bench/render_bench.cpp)
target_link_libraries(props_render_bench PRIVATE props::render props::cad props::scenario props::urdf
                                                 props_warnings)
target_compile_definitions(props_render_bench PRIVATE ${PROPS_TEST_DEFINITIONS})
set_target_properties(props_render_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Rendering tests need an EGL display (surfaceless Mesa works without a GPU or a window).
add_executable(props_render_tests unit/render_test.cpp)
target_link_libraries(props_render_tests PRIVATE props::render props::scenario props::urdf
                                                 GTest::gtest_main props_warnings)
target_compile_definitions(props_render_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
gtest_discover_tests(props_render_tests DISCOVERY_TIMEOUT 60)

# Mutated copies of the repository's own input files against `props` (tests/fuzz/file_fuzz.cpp):
# no crash, no hang, no exit status above 5, no damaged CAD file silently accepted.
add_executable(props_file_fuzz fuzz/file_fuzz.cpp)
target_link_libraries(props_file_fuzz PRIVATE nlohmann_json::nlohmann_json props_warnings)
target_compile_definitions(props_file_fuzz PRIVATE ${PROPS_TEST_DEFINITIONS})
set_target_properties(props_file_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(props_file_fuzz props)
add_test(NAME fuzz.files COMMAND props_file_fuzz --props $<TARGET_FILE:props> --cases 200 --seed 1)
set_tests_properties(fuzz.files PROPERTIES TIMEOUT 900)

# libFuzzer harnesses of the readers (tests/fuzz/reader_fuzzer.cpp), one binary a reader; run
# by scripts/fuzz.sh.
if(PROPS_FUZZERS)
  set(PROPS_FUZZ_READERS scenario urdf stl csv json program)
  set(reader 1)
  foreach(name IN LISTS PROPS_FUZZ_READERS)
    # The pair-file reader is compiled in, not linked with the commands, which would bring the
    # whole program into the fuzz build; the CSV reader is twin/files'.
    add_executable(props_fuzz_${name} fuzz/reader_fuzzer.cpp
                                      ${PROJECT_SOURCE_DIR}/twin/app/pair_file.cpp)
    target_link_libraries(props_fuzz_${name} PRIVATE props::core props::files props::urdf
                          props::scenario props::export nlohmann_json::nlohmann_json
                          props_warnings)
    target_compile_definitions(props_fuzz_${name} PRIVATE ${PROPS_TEST_DEFINITIONS}
                               PROPS_FUZZ_READER=${reader})
    target_link_options(props_fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(props_fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
    math(EXPR reader "${reader} + 1")
  endforeach()
endif()

# Calibration: the robot's kinematics and the die's registration (twin/core, twin/calibration).
add_executable(props_calibration_tests unit/calibration_test.cpp)
target_link_libraries(props_calibration_tests PRIVATE props::calibration props::urdf
                                                      GTest::gtest_main props_warnings)
target_compile_definitions(props_calibration_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
gtest_discover_tests(props_calibration_tests DISCOVERY_TIMEOUT 60)

add_executable(props_calibrate_cli_tests cli/calibrate_cli_test.cpp)
target_include_directories(props_calibrate_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(props_calibrate_cli_tests PRIVATE props::calibration
                                                        nlohmann_json::nlohmann_json
                                                        GTest::gtest_main props_warnings)
target_compile_definitions(props_calibrate_cli_tests PRIVATE ${PROPS_TEST_DEFINITIONS})
add_dependencies(props_calibrate_cli_tests props)
gtest_discover_tests(props_calibrate_cli_tests DISCOVERY_TIMEOUT 60)

add_executable(props_registration_bench bench/registration_bench.cpp)
target_link_libraries(props_registration_bench PRIVATE props::calibration props_warnings)
target_compile_definitions(props_registration_bench PRIVATE ${PROPS_TEST_DEFINITIONS})
set_target_properties(props_registration_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
