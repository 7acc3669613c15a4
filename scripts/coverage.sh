#!/usr/bin/env bash
# Line and branch coverage of the test suite, per folder of twin/, planners/ and bench/: a
# coverage build (-DPROPS_COVERAGE=ON, gcov) in build-coverage/, every test through ctest, then
# gcovr's summary for each folder. Needs gcovr (Debian package `gcovr`; not in setup-debian.sh,
# which CI runs). Extra arguments go to ctest (e.g. -R Ik to cover one part).
#   scripts/coverage.sh [CTEST ARGS...]
set -euo pipefail
cd "$(dirname "$0")/.."
command -v gcovr > /dev/null || { echo "coverage: needs gcovr (apt-get install gcovr)" >&2; exit 1; }
build=build-coverage
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DPROPS_COVERAGE=ON > /dev/null
cmake --build "$build" -j2 > /dev/null
find "$build" -name '*.gcda' -delete
ctest --test-dir "$build" -j2 "$@" > "$build/ctest.log" 2>&1 || {
  echo "coverage: some tests failed (see $build/ctest.log); coverage is of the run anyway" >&2
}
printf '%-22s %8s %14s %9s %14s\n' folder lines "(of)" branches "(of)"
folders=$(ls -d twin/*/ planners/ bench/ 2> /dev/null)
for dir in $folders; do
  # The summary lines follow the per-file table on stdout. (Never `-o /dev/null`: gcovr replaces
  # its output file, and /dev/null with it.)
  summary=$(gcovr -r . --object-directory "$build" --filter "$dir" --exclude-unreachable-branches \
    --exclude-throw-branches --print-summary 2> "$build/gcovr.log" || true)
  lines=$(echo "$summary" | sed -n 's/^lines: \([0-9.]*%\) (\([0-9]*\) out of \([0-9]*\)).*/\1 \2\/\3/p')
  branches=$(echo "$summary" | sed -n 's/^branches: \([0-9.]*%\) (\([0-9]*\) out of \([0-9]*\)).*/\1 \2\/\3/p')
  printf '%-22s %8s %14s %9s %14s\n' "$dir" ${lines:-"-" "-"} ${branches:-"-" "-"}
done
