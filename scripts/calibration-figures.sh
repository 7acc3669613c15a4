#!/bin/bash
# The calibration figures of results/calibration/README.md: for each robot in models/, the
# held-out accuracy after calibration against the number of measurement poses, chosen by O4 and
# at random (1 mm / 0.1 deg origin errors, 0.1 deg zero offsets, 0.02 mm noise, a target 40, 30,
# 60 mm off the tip link's origin, 500 held-out poses measured without noise).
# Usage: scripts/calibration-figures.sh [PROPS] [SEEDS] [POSE COUNTS...]
set -euo pipefail
props=${1:-build/props}
seeds=${2:-3}
shift 2 2>/dev/null || shift $#
counts=${*:-10 12 15 20 30 50}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
target=40,30,60
printf "%-12s %-6s %5s %5s %10s %10s %10s %8s\n" robot select poses seed mean_mm max_mm pred_mm cond
for urdf in $(find models/robots -name '*.urdf' ! -name '*heavy*' | sort); do
  name=$(basename "$urdf" .urdf)
  for n in $counts; do
    for select in o4 random; do
      for seed in $(seq 1 "$seeds"); do
        d="$work/$name-$n-$select-$seed"
        "$props" calibrate simulate --urdf "$urdf" --poses "$n" --select "$select" --seed "$seed" \
          --target-xyz-mm "$target" --out "$d" > /dev/null
        "$props" calibrate robot --urdf "$urdf" --measurements "$d/measurements.csv" \
          --validate "$d/validation.csv" --target-xyz-mm "$target" --out "$d/out" --json |
          python3 -c "
import json, sys
j = json.load(sys.stdin); v = j['validation']
print('%-12s %-6s %5d %5d %10.4f %10.4f %10.4f %8.1f' % ('$name', '$select', $n, $seed,
      v['mean_after_mm'], v['max_after_mm'], j['predicted_rms_mm'], j['cond']))"
        rm -rf "$d"
      done
    done
  done
done
