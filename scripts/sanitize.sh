#!/usr/bin/env bash
# Builds everything, tests included, with AddressSanitizer and UndefinedBehaviorSanitizer
# (-DPROPS_SANITIZE=ON) in build-asan/ and runs the tests (about 20 minutes to build on 2 cores,
# 6 to test). Leak detection is off: the libraries we link keep allocations to the end.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPROPS_SANITIZE=ON
cmake --build build-asan -j2
ASAN_OPTIONS=detect_leaks=0 ctest --test-dir build-asan --output-on-failure -j2 --timeout 900
