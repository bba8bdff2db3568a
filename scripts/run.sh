#!/usr/bin/env bash
# The main job on the bundled data: builds hosmo (installing the Debian
# packages it needs when missing), then runs the pipeline into out/.
# Stages available so far: simulate the bundled scenarios into logs.
# Later stages (identify -> tune -> export -> observe -> evaluate -> report)
# join this script as they land.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release -DHOSMO_BUILD_TESTS=OFF -DHOSMO_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build --preset release -j "$jobs" --target hosmo >/dev/null
hosmo=build/release/hosmo
out=${1:-out}
mkdir -p "$out/logs"
for s in excitation_exact excitation paper_sim paper_exp; do
  "$hosmo" simulate "configs/scenarios/$s.yaml" --out "$out/logs/$s.csv"
done
echo "run: logs of the bundled scenarios are in $out/logs/"
