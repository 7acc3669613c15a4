cmake_minimum_required(VERSION 3.22)
project(props_twin VERSION 0.1.0 LANGUAGES CXX)

# Options default on only when this is the top-level project ({fmt}'s habit).
set(PROPS_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(PROPS_TOP_LEVEL ON)
endif()
option(PROPS_BUILD_TESTS "Build the tests" ${PROPS_TOP_LEVEL})
option(PROPS_WERROR "Treat compiler warnings as errors" OFF)
option(PROPS_COVERAGE "Instrument our targets for line and branch coverage (gcov; scripts/coverage.sh)" OFF)
option(PROPS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize.sh)" OFF)
option(PROPS_FUZZERS "Build the libFuzzer harnesses of the input readers (clang; scripts/fuzz.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings for our own targets only (outside headers are included as SYSTEM).
add_library(props_warnings INTERFACE)
target_compile_options(props_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(PROPS_WERROR)
  target_compile_options(props_warnings INTERFACE -Werror)
endif()
# Coverage rides on the same interface target: every target of ours links it.
if(PROPS_COVERAGE)
  target_compile_options(props_warnings INTERFACE --coverage -O0 -g)
  target_link_options(props_warnings INTERFACE --coverage)
endif()

# The sanitizers and the fuzzers' coverage instrumentation apply to everything built here, so
# that our libraries are checked where the tests and harnesses call them.
if(PROPS_SANITIZE OR PROPS_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PROPS_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PROPS_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)

add_subdirectory(twin)
add_subdirectory(bench)
add_subdirectory(planners)

if(PROPS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
