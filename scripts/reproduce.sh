#!/usr/bin/env bash
# The main job: builds the examples in Release, reproduces the paper's
# Section 5 (RLC vs PD, Figs. 10-11) and plots.
#   scripts/reproduce.sh [--out DIR] [paper_reproduction flags, e.g. --preset paper]
set -euo pipefail
cd "$(dirname "$0")/.."
out=out
if [ "${1:-}" = "--out" ]; then out="$2"; shift 2; fi

bash scripts/deps.sh
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DRLC_BUILD_TESTS=OFF \
  -DRLC_BUILD_BENCHMARKS=OFF -DRLC_BUILD_EXAMPLES=ON >/dev/null
cmake --build build/release -j"$(nproc)" --target gait_trajectory paper_reproduction rope_tensions \
  bilateral

build/release/examples/gait_trajectory --out "$out" >/dev/null
build/release/examples/paper_reproduction --out "$out" "$@"
build/release/examples/rope_tensions --out "$out" | tail -3
gnuplot -e "dir='$out'" examples/plots/gait.gp
gnuplot -e "dir='$out'" examples/plots/tracking_error.gp
gnuplot -e "dir='$out'" examples/plots/tensions.gp
# Both legs of a hemiparetic patient (examples/scenarios/bilateral.toml).
build/release/examples/bilateral --out "$out/bilateral" | tail -3
gnuplot -e "dir='$out/bilateral'" examples/plots/bilateral.gp
echo "plots: $out/position_error.png $out/velocity_error.png $out/rms_per_cycle.png $out/gait.png $out/tensions.png"
echo "both legs: $out/bilateral/{left,right}_error.png $out/bilateral/{left,right}_rms.png"
