#!/usr/bin/env bash
# Checks every scenario in scenarios/ against its baseline (scenarios/baselines/<name>.json) with
# `props check`, each run in a scratch folder; a regression prints its table and fails (exit 4
# from props check, 1 here). Prints how long it took. CI runs it after the tests.
#   scripts/check-scenarios.sh [PROPS]      (default build/props)
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${1:-build/props}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failed=0
start=$SECONDS
count=0
for s in scenarios/*.yaml; do
  name=$(basename "$s" .yaml)
  count=$((count + 1))
  if ! "$exe" check "$s" --out "$work/$name" --db "$work/props.db"; then failed=1; fi
done
echo "check-scenarios: $count scenarios in $((SECONDS - start)) s"
exit "$failed"
