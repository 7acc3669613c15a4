#!/usr/bin/env bash
# Builds the libFuzzer harnesses of the input readers (scenario, URDF, STL, CSV, pair-file JSON,
# the six robot-program readers)
# with clang, AddressSanitizer and UndefinedBehaviorSanitizer in build-fuzz/, and runs each for
# SECONDS (default 30) from a seed corpus of the repository's own files. Prints each harness's
# executions and findings; exits 1 on a finding (its input is kept in build-fuzz/findings/).
#   scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
mkdir -p build-fuzz
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DPROPS_FUZZERS=ON -DPROPS_WERROR=OFF > build-fuzz/configure.log
readers=(scenario urdf stl csv json program)
cmake --build build-fuzz -j2 --target "${readers[@]/#/props_fuzz_}" > build-fuzz/build.log

corpus=build-fuzz/corpus
rm -rf "$corpus" build-fuzz/findings
mkdir -p build-fuzz/findings
for r in "${readers[@]}"; do mkdir -p "$corpus/$r"; done
cp scenarios/*.yaml "$corpus/scenario/"
cp models/robots/nachi7601/urdf/nachi7601.urdf \
   models/robots/ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf "$corpus/urdf/"
cp models/robots/nachi7601/meshes/*.stl "$corpus/stl/"
cp tests/data/bad_joints.csv "$corpus/csv/"
cp tests/data/export_golden/*/* "$corpus/program/"
find tests/data/programs -type f ! -name 'LICENSE*' ! -name '*.md' ! -name '*.xml' \
  -exec cp {} "$corpus/program/" \;
# tests/fuzz/corpus/READER/: seeds of our own and the findings fixed so far (each run again).
for r in "${readers[@]}"; do
  if [ -d "tests/fuzz/corpus/$r" ]; then cp "tests/fuzz/corpus/$r"/* "$corpus/$r/"; fi
done

failed=0
printf '%-9s %10s %8s %s\n' reader executions findings "coverage (edges)"
for r in "${readers[@]}"; do
  log="build-fuzz/fuzz_$r.log"
  set +e
  ASAN_OPTIONS=detect_leaks=0 "build-fuzz/props_fuzz_$r" "$corpus/$r" \
    -seed=1 -max_total_time="$seconds" -rss_limit_mb=4096 -timeout=20 -max_len=65536 \
    -artifact_prefix="build-fuzz/findings/${r}_" -print_final_stats=1 > "$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  edges=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  findings=$(ls build-fuzz/findings | grep -c "^${r}_" || true)
  printf '%-9s %10s %8s %s\n' "$r" "$execs" "$findings" "$edges"
  if [ "$rc" -ne 0 ] || [ "$findings" -ne 0 ]; then
    failed=1
    grep -m5 -A12 "ERROR\|runtime error\|deadly signal\|terminate called" "$log" || tail -20 "$log"
  fi
done
exit "$failed"
