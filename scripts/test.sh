#!/usr/bin/env bash
# Builds PROPS twin and runs every test (the README's second command; CI runs it too).
# Extra arguments go to the CMake configure step (CI passes -DPROPS_WERROR=ON).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2
