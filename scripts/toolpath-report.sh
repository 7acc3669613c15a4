#!/usr/bin/env bash
# Tool-path figures of the CAD issue: for each die and pattern, `props toolpath --json` (points,
# passes, lengths, coverage per face, planning time) into results/toolpaths/<die>_<pattern>.json,
# and the planning-speed benchmark into results/toolpaths/bench.txt. Run from the repository root
# after building (build/props, build/props_toolpath_bench).
set -euo pipefail
out=results/toolpaths
mkdir -p "$out"
common="--approach-height 0.02 --feed 0.03"
for pattern in zigzag oneway contour spiral; do
  build/props toolpath models/dies/phone_cover/phone_cover.step --pattern "$pattern" \
    --faces 6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22 --stepover 0.015 --tip-radius 0.01 \
    --spacing 0.002 $common --out /tmp/props_tp.csv --json > "$out/phone_cover_$pattern.json"
  build/props toolpath models/dies/rounded_cube/single_rounded_cube.iges --pattern "$pattern" \
    --stepover 0.004 --tip-radius 0.003 --spacing 0.001 $common --out /tmp/props_tp.csv \
    --json > "$out/rounded_cube_$pattern.json"
  build/props toolpath tests/data/cad/hammer.iges --pattern "$pattern" --mesh-tol 0.01 \
    --stepover 0.1 --tip-radius 0.06 --spacing 0.05 --approach-height 0.2 --feed 0.03 \
    --out /tmp/props_tp.csv --json > "$out/hammer_$pattern.json"
done
build/props_toolpath_bench > "$out/bench.txt"
build/props_toolpath_bench --spacing 0.0005 --stepover 0.002 >> "$out/bench.txt"
build/props_toolpath_bench tests/data/cad/hammer.iges --stepover 0.1 --spacing 0.05 \
  --tip-radius 0.06 >> "$out/bench.txt"
rm -f /tmp/props_tp.csv
for f in "$out"/*.json; do
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[1], d['points'], d['passes'], round(d['coverage'],5), round(d['coverage_min_face'],5), round(d['air_move_length_m'],3))" "$f"
done
cat "$out/bench.txt"
