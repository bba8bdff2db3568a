#!/usr/bin/env bash
# Regenerates the bundled Panda observers (configs/observers/): the Panda
# identified from datasets/panda/excitation.csv (panda_model.yaml), then each
# observer tuned on configs/tuning/panda_default.yaml, which simulates runs
# around that model. datasets/panda/faults.csv is never used here: the test
# PandaFaultRun.* scores these configs on it.
# Each tune runs with --also-local: the default search, then the local
# search alone from the rule-based start, the hold-out runs choosing among
# the start and both optima (docs/tuning.md, "Choice of algorithms"). On this
# set the local search's optimum wins for super_twisting and the default's
# for momentum.
# Deterministic (the same inputs and seed give the same bytes, on any number
# of threads). On 2 cores it takes about 4.5 min for super_twisting and 1.5
# min for momentum (266 s and 85 s on 2026-12-24).
# The momentum observer is tuned with the motion-dependent threshold
# (--decision motion): with fixed thresholds it raises two false alarms on
# the fault run. super_twisting and momentum are bundled: they meet the
# Panda targets. sub_optimal misses the 20 ms delay on joint 6 (30 ms, and
# two false alarms; docs/spatial.md has what was tried).
# Usage: scripts/make-panda-observers.sh [path/to/hosmo] [kind...]
#   (default kinds: super_twisting momentum)
set -euo pipefail
cd "$(dirname "$0")/.."
hosmo=${1:-build/release/hosmo}
shift || true
kinds=("$@")
[ ${#kinds[@]} -gt 0 ] || kinds=(super_twisting momentum)
dir=configs/observers
mkdir -p "$dir"
"$hosmo" identify --robot configs/robots/franka_panda.yaml --extras coulomb,offset --quiet \
  --out "$dir/panda_model.yaml" datasets/panda/excitation.csv
for kind in "${kinds[@]}"; do
  decision=threshold
  [ "$kind" = momentum ] && decision=motion
  "$hosmo" tune --model "$dir/panda_model.yaml" --observer "$kind" --decision "$decision" --seed 1 \
    --also-local \
    --scenarios configs/tuning/panda_default.yaml --calibrate datasets/panda/excitation.csv \
    --out "$dir/panda_$kind.yaml"
done
