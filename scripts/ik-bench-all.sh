#!/usr/bin/env bash
# Runs `props ik-bench` (10,000 samples, tol 1e-5, beside KDL) on every robot in models/robots
# and writes one JSON per robot into results/ik_bench/. Build first (README).
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p results/ik_bench
for urdf in $(find models/robots -name '*.urdf' | sort); do
  name=$(basename "$urdf" .urdf)
  build/props ik-bench --urdf "$urdf" --samples "${SAMPLES:-10000}" --json > "results/ik_bench/$name.json"
  python3 - "$name" "results/ik_bench/$name.json" <<'PY' 2>/dev/null || cat "results/ik_bench/$name.json"
import json, sys
d = json.load(open(sys.argv[2]))
print(f"{sys.argv[1]:12s} rate {d['solve_rate']:.5f} mean {d['mean_us']:6.2f} us p50 {d['p50_us']:6.2f} p99 {d['p99_us']:7.2f} | "
      f"path fail {d['path_failures']} jumps {d['path_jumps']} ratio {d['path_max_step_ratio']:.3f} {d['path_us_per_step']:.2f} us/step | "
      f"KDL rate {d['kdl_lma_solve_rate']:.5f} mean {d['kdl_lma_mean_us']:.1f} us ({d['speedup_vs_kdl']:.1f}x)")
PY
done
