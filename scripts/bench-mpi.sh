#!/usr/bin/env bash
# The MPI measurements of docs/benchmarks.md ("Tuning over MPI ranks"):
#   1. a default COMAU `tune` (800 evaluations): one process with 2 threads,
#      1 rank x 2 threads and 2 ranks x 1 thread under mpirun; the time rank 0
#      spends in collectives; the configs must be byte-identical;
#   2. the bundled 8-item campaign (configs/campaigns/comau_example.yaml) with
#      1 and 2 ranks (1 thread each) and one process with 2 threads.
# Run on an idle machine, after scripts/run.sh has identified the model:
#   scripts/bench-mpi.sh [BUILD_DIR] [MODEL]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
model=${2:-out/identification/comau_model.yaml}
hosmo=$(readlink -f "$build/hosmo")
[ -f "$model" ] || { echo "bench-mpi: no model $model (run scripts/run.sh first)" >&2; exit 2; }
command -v mpirun > /dev/null || { echo "bench-mpi: no mpirun (openmpi-bin)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# One machine, loopback only; --bind-to none lets a rank's threads use every
# core (Open MPI binds each rank to one core by default).
mpi=(mpirun --allow-run-as-root --oversubscribe --bind-to none --mca btl self,vader
     --mca btl_vader_single_copy_mechanism none --mca oob_tcp_if_include lo)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
wall() {  # wall LABEL CMD...: runs CMD, prints "LABEL seconds"
  local label=$1
  shift
  local t0 t1
  t0=$(date +%s.%N)
  "$@" 2> "$tmp/$label.err"
  t1=$(date +%s.%N)
  awk -v l="$label" -v a="$t0" -v b="$t1" 'BEGIN { printf "%s %.1f\n", l, b - a }'
}
tune=(tune --model "$model" --calibrate datasets/comau/excitation.csv)
echo "## tune, 800 evaluations (s)"
wall tune_local_2threads "$hosmo" "${tune[@]}" -j 2 --out "$tmp/local.yaml"
wall tune_1rank_2threads "${mpi[@]}" -np 1 "$hosmo" "${tune[@]}" -j 2 --out "$tmp/np1.yaml"
wall tune_2ranks_1thread "${mpi[@]}" -np 2 "$hosmo" "${tune[@]}" -j 1 --out "$tmp/np2.yaml"
grep "collectives" "$tmp/tune_2ranks_1thread.err" || true
cmp "$tmp/local.yaml" "$tmp/np1.yaml" && cmp "$tmp/local.yaml" "$tmp/np2.yaml" &&
  echo "configs: byte-identical"
echo "## campaign, 8 items (s)"
camp=(campaign -q configs/campaigns/comau_example.yaml --model "$model")
wall campaign_1rank_1thread "${mpi[@]}" -np 1 "$hosmo" "${camp[@]}" -j 1 --out "$tmp/c1"
wall campaign_2ranks_1thread "${mpi[@]}" -np 2 "$hosmo" "${camp[@]}" -j 1 --out "$tmp/c2"
wall campaign_local_2threads "$hosmo" "${camp[@]}" -j 2 --out "$tmp/c0"
diff -r "$tmp/c1" "$tmp/c2" > /dev/null && diff -r "$tmp/c0" "$tmp/c2" > /dev/null &&
  echo "campaign results: byte-identical"
du -b "$tmp/c2/items/000-"*/row.tsv | awk '{print "row.tsv bytes " $1}'
