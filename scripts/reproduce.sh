#!/usr/bin/env bash
# The main job: builds the examples in Release, reproduces the paper and plots.
#   scripts/reproduce.sh [--out DIR] [extra flags for the example]
set -euo pipefail
cd "$(dirname "$0")/.."
out=out
if [ "${1:-}" = "--out" ]; then out="$2"; shift 2; fi

bash scripts/deps.sh
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DRLC_BUILD_TESTS=OFF \
  -DRLC_BUILD_BENCHMARKS=OFF -DRLC_BUILD_EXAMPLES=ON >/dev/null
cmake --build build/release -j"$(nproc)" --target gait_trajectory

build/release/examples/gait_trajectory --out "$out" "$@"
gnuplot -e "dir='$out'" examples/plots/gait.gp
echo "plots in $out/"
