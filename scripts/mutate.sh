#!/usr/bin/env bash
# A small, deterministic mutation check (issue 23, part 3): for each mutant of scripts/mutants.txt
# (a file, an exact original string that must occur once, its replacement), apply it, rebuild the
# one affected test binary in build-mutate/ (Release, configured once), run the mutant's gtest
# filter, record killed (a test failed, the build failed or the run timed out) or survived, and
# restore the file. The file list is fixed, so two runs check the same mutants.
#
#   scripts/mutate.sh            every mutant; writes results/mutation/README.md
#   scripts/mutate.sh K01 F03    only these; writes results/mutation/subset.md
#   scripts/mutate.sh --check    only checks that every original occurs exactly once
#
# Slow (a compile and a link per mutant): not part of .ci/run. Run it alone with -j1 builds.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
LIST="scripts/mutants.txt"
BUILD="build-mutate"
OUT_DIR="results/mutation"
TEST_TIMEOUT_S=300
JOBS="${MUTATE_JOBS:-1}"

# --- Read the list: id @@ file @@ binary @@ filter @@ what @@ original @@ replacement ---
ids=() files=() bins=() filters=() whats=() origs=() repls=()
while IFS= read -r line; do
  [[ -z "$line" || "$line" == \#* ]] && continue
  rest="$line" fields=()
  while [[ "$rest" == *" @@ "* ]]; do
    fields+=("${rest%% @@ *}")
    rest="${rest#* @@ }"
  done
  fields+=("$rest")
  if [[ ${#fields[@]} -ne 7 ]]; then
    echo "mutate.sh: $LIST: expected 7 fields, got ${#fields[@]}: $line" >&2
    exit 2
  fi
  ids+=("${fields[0]}") files+=("${fields[1]}") bins+=("${fields[2]}")
  filters+=("${fields[3]}") whats+=("${fields[4]}") origs+=("${fields[5]}") repls+=("${fields[6]}")
done <"$LIST"

# Occurrences of the original (with "\n" as a line break) in the file.
count_original() {  # file original
  python3 - "$1" "$2" <<'PY'
import sys
text = open(sys.argv[1], encoding="utf-8").read()
print(text.count(sys.argv[2].replace("\\n", "\n")))
PY
}

# Replaces the one occurrence of the original by the replacement.
apply_mutant() {  # file original replacement
  python3 - "$1" "$2" "$3" <<'PY'
import sys
path, old, new = sys.argv[1], sys.argv[2].replace("\\n", "\n"), sys.argv[3].replace("\\n", "\n")
text = open(path, encoding="utf-8").read()
assert text.count(old) == 1, "the original must occur exactly once"
open(path, "w", encoding="utf-8").write(text.replace(old, new, 1))
PY
}

# --- Every original occurs exactly once, every file is unmodified in git ---
bad=0
for i in "${!ids[@]}"; do
  n="$(count_original "${files[$i]}" "${origs[$i]}")"
  if [[ "$n" != 1 ]]; then
    echo "mutate.sh: ${ids[$i]}: the original occurs $n times in ${files[$i]} (expected 1)" >&2
    bad=1
  fi
done
[[ $bad -eq 0 ]] || exit 2
if [[ "${1:-}" == "--check" ]]; then
  echo "mutate.sh: ${#ids[@]} mutants, every original occurs once"
  exit 0
fi
mapfile -t mutated_files < <(printf '%s\n' "${files[@]}" | sort -u)
if ! git diff --quiet -- "${mutated_files[@]}"; then
  echo "mutate.sh: the files to mutate have uncommitted changes; commit or stash them first" >&2
  exit 2
fi

# Which mutants to run: all, or those named on the command line.
selected=()
if [[ $# -eq 0 ]]; then
  selected=("${!ids[@]}")
  REPORT="$OUT_DIR/README.md"
else
  for want in "$@"; do
    found=0
    for i in "${!ids[@]}"; do
      if [[ "${ids[$i]}" == "$want" ]]; then
        selected+=("$i")
        found=1
      fi
    done
    [[ $found -eq 1 ]] || { echo "mutate.sh: no mutant $want in $LIST" >&2; exit 2; }
  done
  REPORT="$OUT_DIR/subset.md"
fi

# --- Restore: a copy of each file before it is mutated, put back on any exit ---
BACKUP="$(mktemp -d)"
current_file=""
restore() {
  if [[ -n "$current_file" ]]; then
    # A plain copy (a new mtime), so that the next build recompiles the restored file.
    cp "$BACKUP/original" "$current_file"
    current_file=""
  fi
}
trap 'restore; rm -rf "$BACKUP"' EXIT
trap 'exit 130' INT TERM

build_target() {  # binary; output to the log given
  cmake --build "$BUILD" -j"$JOBS" --target "$1" >"$2" 2>&1
}

run_tests() {  # binary filter log; returns the test's exit status
  local rc=0
  timeout "$TEST_TIMEOUT_S" "$BUILD/tests/$1" --gtest_filter="$2" >"$3" 2>&1 || rc=$?
  return $rc
}

start_all=$SECONDS
mkdir -p "$OUT_DIR" "$BUILD/mutation-logs"
LOGS="$BUILD/mutation-logs"

# --- Configure once; build and check the baseline: a mutant run means nothing otherwise ---
if [[ ! -f "$BUILD/CMakeCache.txt" ]]; then
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DPROPS_WERROR=ON >"$LOGS/configure.log"
fi
mapfile -t needed_bins < <(for i in "${selected[@]}"; do echo "${bins[$i]}"; done | sort -u)
for b in "${needed_bins[@]}"; do
  echo "baseline: building $b"
  build_target "$b" "$LOGS/baseline-build-$b.log" ||
    { echo "mutate.sh: the unmutated $b does not build ($LOGS/baseline-build-$b.log)" >&2; exit 1; }
done
baseline_s=()
declare -A checked=()
for i in "${selected[@]}"; do
  key="${bins[$i]} ${filters[$i]}"
  [[ -n "${checked[$key]:-}" ]] && continue
  t0=$SECONDS
  if ! run_tests "${bins[$i]}" "${filters[$i]}" "$LOGS/baseline-${ids[$i]}.log"; then
    echo "mutate.sh: the unmutated code fails $key ($LOGS/baseline-${ids[$i]}.log)" >&2
    exit 1
  fi
  checked[$key]=1
  baseline_s+=("| \`${bins[$i]} --gtest_filter='${filters[$i]}'\` | $((SECONDS - t0)) |")
  echo "baseline: $key passes"
done

# --- The mutants ---
results=() killed=0 total=0 survivors=()
for i in "${selected[@]}"; do
  id="${ids[$i]}" file="${files[$i]}" bin="${bins[$i]}" filter="${filters[$i]}"
  t0=$SECONDS
  cp -p "$file" "$BACKUP/original"
  current_file="$file"
  apply_mutant "$file" "${origs[$i]}" "${repls[$i]}"
  if ! build_target "$bin" "$LOGS/$id-build.log"; then
    result="killed" note="build failed"
  else
    rc=0
    run_tests "$bin" "$filter" "$LOGS/$id-test.log" || rc=$?
    if [[ $rc -eq 0 ]]; then
      result="survived" note=""
    elif [[ $rc -eq 124 || $rc -eq 137 ]]; then
      result="killed" note="timeout (${TEST_TIMEOUT_S} s)"
    else
      result="killed"
      # The first three failed tests' names.
      note="$(grep -E '^\[  FAILED  \] [A-Za-z0-9_]+\.[A-Za-z0-9_]+' "$LOGS/$id-test.log" |
        sed -E 's/^\[  FAILED  \] ([^ ]+).*/\1/' | awk '!seen[$0]++' | head -3 |
        paste -sd ',' - | sed 's/,/, /g' || true)"
      [[ -n "$note" ]] || note="exit $rc"
    fi
  fi
  restore
  total=$((total + 1))
  if [[ $result == killed ]]; then killed=$((killed + 1)); else survivors+=("$id"); fi
  secs=$((SECONDS - t0))
  echo "$id $result ${secs}s $note"
  results+=("| $id | \`$file\` | ${whats[$i]} | \`$bin --gtest_filter='$filter'\` | $result${note:+ ($note)} | $secs |")
done

# Leave the build folder matching the unmutated code.
for b in "${needed_bins[@]}"; do build_target "$b" "$LOGS/final-build-$b.log"; done
if ! git diff --quiet -- "${mutated_files[@]}"; then
  echo "mutate.sh: a mutated file was not restored" >&2
  exit 1
fi

# --- Report ---
elapsed=$((SECONDS - start_all))
score=$((100 * killed / total))
command="scripts/mutate.sh${*:+ $*}"
{
  echo "# Mutation check"
  echo
  echo "Generated by \`$command\` (scripts/mutate.sh, mutants in scripts/mutants.txt) on"
  echo "$(date -u +%Y-%m-%d), commit $(git rev-parse --short HEAD). Each mutant is one exact string"
  echo "replaced in one file; its test binary is rebuilt in build-mutate/ (Release, -j$JOBS) and its"
  echo "gtest filter run under \`timeout $TEST_TIMEOUT_S\`. Killed: a test failed, the build failed or"
  echo "the run timed out. Seconds include the rebuild."
  echo
  echo "mutation score: $score % ($killed killed of $total)"
  echo
  echo "Total run time: $elapsed s ($((elapsed / 60)) min), on $(nproc) cores."
  echo
  echo "Reproduce: \`$command\`"
  echo
  echo "## Baseline (unmutated code, every filter passes)"
  echo
  echo "| tests | seconds |"
  echo "|---|---|"
  printf '%s\n' "${baseline_s[@]}"
  echo
  echo "## Mutants"
  echo
  echo "| id | file | what it changes | tests run | result | seconds |"
  echo "|---|---|---|---|---|---|"
  printf '%s\n' "${results[@]}"
  echo
  echo "Survived: ${survivors[*]:-none}"
  if [[ -f "$OUT_DIR/survivors.md" && "$REPORT" == "$OUT_DIR/README.md" ]]; then
    echo
    cat "$OUT_DIR/survivors.md"
  fi
} >"$REPORT"
echo "mutation score: $score % ($killed of $total killed) in ${elapsed}s; report: $REPORT"
