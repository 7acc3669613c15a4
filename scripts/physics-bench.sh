#!/usr/bin/env bash
# Runs the physics benchmark (build/props_physics_bench) three times on the flat plate, the crowned
# plate and the default scenario's CAD die, and once the contact table (--table), into
# results/physics_bench/. Build first:
#   cmake --build build -j1 --target props_physics_bench
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p results/physics_bench
for i in 1 2 3; do
  build/props_physics_bench > "results/physics_bench/flat-run$i.txt"
  build/props_physics_bench --crown > "results/physics_bench/crown-run$i.txt"
  build/props_physics_bench --die > "results/physics_bench/die-run$i.txt"
done
build/props_physics_bench --table > results/physics_bench/contact_table.txt
