#!/usr/bin/env bash
# Regenerates the bundled Panda observers (configs/observers/): the Panda
# identified from datasets/panda/excitation.csv (panda_model.yaml), then each
# observer tuned on configs/tuning/panda_default.yaml, which simulates runs
# around that model. datasets/panda/faults.csv is never used here: the test
# PandaFaultRun.* scores these configs on it.
# Deterministic (the same inputs and seed give the same bytes, on any number
# of threads). On 2 cores it takes about 6 min for super_twisting, 6.5 min
# for sub_optimal and 17 min for momentum.
# Only super_twisting is bundled: it meets the Panda targets. On the
# fault run, sub_optimal misses the 20 ms delay on joint 6 and isolation on
# joint 4, and momentum raises two false alarms (docs/spatial.md).
# Usage: scripts/make-panda-observers.sh [path/to/hosmo] [kind...]
set -euo pipefail
cd "$(dirname "$0")/.."
hosmo=${1:-build/release/hosmo}
shift || true
kinds=("${@:-super_twisting}")
dir=configs/observers
mkdir -p "$dir"
"$hosmo" identify --robot configs/robots/franka_panda.yaml --extras coulomb,offset --quiet \
  --out "$dir/panda_model.yaml" datasets/panda/excitation.csv
for kind in "${kinds[@]}"; do
  "$hosmo" tune --model "$dir/panda_model.yaml" --observer "$kind" --seed 1 \
    --scenarios configs/tuning/panda_default.yaml --calibrate datasets/panda/excitation.csv \
    --out "$dir/panda_$kind.yaml"
done
