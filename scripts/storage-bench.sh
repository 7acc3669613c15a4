#!/usr/bin/env bash
# Storage of recorded runs: N default runs (default 10) into a new database, its size after each,
# and the bytes a physics sample takes in the database and in the run folder.
#   scripts/storage-bench.sh [N] [PROPS]     (PROPS: the program, default build/props)
# Run from the repository root; everything goes into a temporary folder that is removed.
set -euo pipefail
n=${1:-10}
props=${2:-build/props}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
db="$work/props.db"
prev=0
echo "run  db_bytes  growth_bytes  samples  growth_bytes_per_sample  folder_sample_bytes"
for i in $(seq 1 "$n"); do
  "$props" run scenarios/default.yaml --db "$db" --out "$work/run$i" > /dev/null 2>&1
  size=$(stat -c %s "$db")
  samples=$("$props" db "$db" show "$i" --json | grep -o '"run_sample": [0-9]*' | grep -o '[0-9]*$')
  folder=$(stat -c %s "$work/run$i/run.samples" 2>/dev/null || stat -c %s "$work/run$i/run.csv")
  awk -v i="$i" -v s="$size" -v p="$prev" -v n="$samples" -v f="$folder" \
    'BEGIN { printf "%3d  %9d  %12d  %7d  %23.1f  %19d\n", i, s, s - p, n, (s - p) / n, f }'
  prev=$size
done
