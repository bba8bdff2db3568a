#!/usr/bin/env bash
# Builds hosmo_bench (Release) and regenerates docs/benchmarks.md with the
# figures and the machine they ran on.  Usage: scripts/bench.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release -DHOSMO_BUILD_TESTS=ON -DHOSMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build --preset release -j "$(nproc)" --target hosmo_bench hosmo >/dev/null
bench=build/release/bench/hosmo_bench
raw=$(mktemp)
spatial_raw=$(mktemp)
# The planar (COMAU) benchmarks, then the 7-joint spatial ones (the Panda,
# with the KDL anchor), each in a table of its own.
aggregates() {  # aggregates FILTER: the mean and median lines of those benchmarks
  "$bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
           --benchmark_min_time=0.2 --benchmark_filter="$1" 2>/dev/null |
    grep -E '^BM_.*_(mean|median) '
}
spatial='Spatial|Kdl|IdentifyPanda'
aggregates "-$spatial" > "$raw"
aggregates "$spatial" > "$spatial_raw"
# The sections after the marker are written by hand (A/B runs, history):
# kept as they are.
marker='<!-- scripts/bench.sh writes the sections above this line and keeps the ones below -->'
kept=$(mktemp)
awk -v m="$marker" 'found || $0 == m { found = 1; print }' docs/benchmarks.md > "$kept" 2>/dev/null || true
[ -s "$kept" ] || printf '%s\n' "$marker" > "$kept"
# Simulating the 40 s excitation scenario end to end, written to CSV.
tmp=$(mktemp -d)
start=$(date +%s%N)
build/release/hosmo simulate configs/scenarios/excitation_exact.yaml --out "$tmp/x.csv" --quiet
end=$(date +%s%N)
sim_ms=$(( (end - start) / 1000000 ))
# Identifying from a 300 s, 1 kHz log end to end (CSV read, preprocessing, ML, covariance, model.yaml).
sed -e 's/^duration: 40/duration: 300/' -e 's|robot: ../robots/|robot: '"$PWD"'/configs/robots/|' \
  configs/scenarios/excitation_exact.yaml > "$tmp/long.yaml"
build/release/hosmo simulate "$tmp/long.yaml" --out "$tmp/long.csv" --quiet
start=$(date +%s%N)
build/release/hosmo identify --robot configs/robots/comau_smart3.yaml --quiet --out "$tmp/m.yaml" "$tmp/long.csv"
end=$(date +%s%N)
ident_ms=$(( (end - start) / 1000000 ))
# Observing the same 300 s log end to end (CSV read, 300 001 steps, CSV written).
build/release/hosmo export --model "$tmp/m.yaml" --out "$tmp/o.yaml" 2>/dev/null
observe_ms=999999
for run in 1 2 3 4 5; do  # best of five (the first run warms the page cache)
  start=$(date +%s%N)
  build/release/hosmo observe --config "$tmp/o.yaml" --out "$tmp/d.csv" "$tmp/long.csv" 2>/dev/null
  end=$(date +%s%N)
  ms=$(( (end - start) / 1000000 ))
  [ "$ms" -lt "$observe_ms" ] && observe_ms=$ms
done
observe_rate=$(( 300001 * 1000 / (observe_ms > 0 ? observe_ms : 1) ))
# A default tuning run (super-twisting, 800 evaluations, default set, the
# bundled excitation as calibration log), with 1 and 2 threads.
build/release/hosmo identify --robot configs/robots/comau_smart3.yaml --quiet --out "$tmp/cm.yaml" \
  datasets/comau/excitation.csv
tune_ms() {
  local start end
  start=$(date +%s%N)
  build/release/hosmo tune --model "$tmp/cm.yaml" --out "$tmp/t$1.yaml" --threads "$1" --quiet \
    --calibrate datasets/comau/excitation.csv
  end=$(date +%s%N)
  echo $(( (end - start) / 1000000 ))
}
tune1_ms=$(tune_ms 1)
tune2_ms=$(tune_ms 2)
cmp -s "$tmp/t1.yaml" "$tmp/t2.yaml" && tune_same="the same bytes" || tune_same="DIFFERENT files"
tune_speedup=$(awk -v a="$tune1_ms" -v b="$tune2_ms" 'BEGIN { printf "%.2f", a / b }')
rm -rf "$tmp"
{
  echo "# Benchmarks"
  echo
  echo "Regenerate with \`scripts/bench.sh\` (Release build, Google Benchmark, 5"
  echo "repetitions; the table shows their mean and median)."
  echo
  echo "## Machine"
  echo
  echo "- CPU: $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1), $(nproc) cores"
  echo "- Memory: $(free -h | awk '/^Mem:/{print $2}')"
  echo "- OS: $(. /etc/os-release && echo "$PRETTY_NAME"), compiler: $(c++ --version | head -1)"
  echo "- Date: $(date -u +%Y-%m-%d)"
  echo
  echo "## Model, simulator, identification and runtime (n = 3, COMAU parameters)"
  echo
  echo "| benchmark | time | CPU | iterations / rate |"
  echo "|---|---|---|---|"
  table() {
    awk '{ rest=""; for (i=6; i<=NF; i++) rest = rest " " $i; printf "| %s | %s %s | %s %s | %s%s |\n", $1, $2, $3, $4, $5, $6 == "" ? "" : "", rest }' "$1"
  }
  table "$raw"
  echo
  echo "- \`BM_InertiaAndBiasShared\`: B(q) and n(q, q̇) together, as the observer needs"
  echo "  them (target under 100 ns)."
  echo "- \`BM_SimulatePaperSim\`: a 10 s closed-loop run (1 ms period, 4 RK4 sub-steps,"
  echo "  controller, sensors, faults); \`x_real_time\` is simulated seconds per second"
  echo "  (target at least 100)."
  echo "- End to end, \`hosmo simulate configs/scenarios/excitation_exact.yaml\` (40 s,"
  echo "  40 001 samples, CSV written): ${sim_ms} ms wall time."
  echo "- \`BM_IdentifyML/T\`: preprocessing, regressor and ML fit with covariance of T"
  echo "  seconds of a 1 kHz log (target: 300 s under 2 s on one core; cost linear in T)."
  echo "- End to end, \`hosmo identify\` on a 300 s, 1 kHz CSV log (read, preprocess, ML,"
  echo "  covariance, model.yaml written): ${ident_ms} ms wall time."
  echo "- \`BM_*Step\`: one runtime step (observer + eq. 20 estimate + eq. 19 alarms), n = 3,"
  echo "  mean (target under 150 ns); \`BM_*StepWorst\`: 10⁶ steps timed one by one, with"
  echo "  \`p99.9_ns\` and \`max_ns\` (target: worst under 2 µs; the max includes preemption"
  echo "  by the OS, which no code can avoid on a non-real-time kernel)."
  echo "- End to end, \`hosmo observe\` on the 300 s log (best of 5): ${observe_ms} ms, about ${observe_rate}"
  echo "  samples per second (CSV parse and write included; target over 10⁶)."
  echo "- \`BM_ReplayEstimates/K\`: replaying a 5 s, 5001-sample tuning run through the runtime"
  echo "  for Δτ̂ (K = 0 super-twisting, 1 sub-optimal, 2 momentum); \`items_per_second\` is"
  echo "  samples per second on one core (target at least 10⁷). Each sample is one full"
  echo "  runtime step: the tuner replays exactly what is deployed. (Spatial arms keep"
  echo "  their state-independent step terms between replays; the planar arms replay"
  echo "  every term.)"
  echo "- \`BM_TuneEvaluation/T\`: one objective evaluation of the default tuning set (68 runs,"
  echo "  replay, alarms, scoring) with T threads, wall time."
  echo "- End to end, a default \`hosmo tune\` (super-twisting, 800 evaluations, the bundled"
  echo "  excitation as calibration log): ${tune1_ms} ms with 1 thread, ${tune2_ms} ms with 2 threads"
  echo "  (speed-up ${tune_speedup}; target under 3 minutes on 2 cores and at least 1.8); the two"
  echo "  runs wrote ${tune_same}."
  echo
  echo "## 7-joint spatial arm (the Franka Panda of configs/robots/franka_panda.yaml)"
  echo
  echo "| benchmark | time | CPU | iterations / rate |"
  echo "|---|---|---|---|"
  table "$spatial_raw"
  echo
  echo "- \`BM_SpatialStep/KIND/7\`: the deployed 7-joint runtime step (model terms, observer,"
  echo "  eq. 20 estimate, eq. 19 alarms); \`BM_SpatialStepKdl/KIND/7\`: the same step with B"
  echo "  and n from Orocos KDL's \`ChainDynParam\` (target: hosmo's ≥ 10× faster, ≤ 1 µs"
  echo "  mean, ≤ 5 µs p99.9 in \`BM_SpatialStepWorst\`, whose p99.9 the VM's"
  echo "  interruptions can decide: \`BM_MachineInterruptions\` above)."
  echo "- \`BM_SpatialReplay/KIND/K\`: the tuner's replay of the Panda fault run, every term"
  echo "  computed (K = 0) or the kept step terms (K = 1, every evaluation after a tune's"
  echo "  first); \`items_per_second\` per core (target ≥ 2·10⁶)."
  echo
  cat "$kept"
} > docs/benchmarks.md.tmp
mv docs/benchmarks.md.tmp docs/benchmarks.md
rm -f "$raw" "$spatial_raw" "$kept"
echo "bench: wrote docs/benchmarks.md"
