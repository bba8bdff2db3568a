#!/usr/bin/env bash
# The main job on the bundled data: builds hosmo (installing the Debian
# packages it needs when missing), then runs the stages that exist so far
# into out/ (or $1):
#   simulate the bundled scenarios -> identify the COMAU model (ML, with a
#   held-out validation and a Table II Monte Carlo) -> predict torques ->
#   design an optimal excitation -> identify the real double pendulum ->
#   identify a 7-joint Franka Panda on base parameters and predict a held-out motion ->
#   tune deployable observers against fault-injected runs (and write the
#   rule-based start for comparison) -> observe and evaluate the paper's fault
#   runs -> tune the Super-Twisting observer with each decision kind and compare them
#   -> tune the Panda's Super-Twisting and momentum observers, observe and evaluate
#   its fault run -> compare rule-based and tuned observers -> a tuning campaign of 8
#   items (over 2 MPI ranks when available) -> report (figures and
#   out/report/index.html).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs" --target hosmo >/dev/null
hosmo=build/release/hosmo
out=${1:-out}
mkdir -p "$out/logs" "$out/identification" "$out/diagnosis"

echo "== simulate the bundled scenarios"
for s in excitation_exact excitation paper_sim paper_exp; do
  "$hosmo" simulate "configs/scenarios/$s.yaml" --out "$out/logs/$s.csv"
done

echo "== identify the COMAU model from the fault-free excitation (validated on the exact run)"
"$hosmo" identify --robot configs/robots/comau_smart3.yaml --out "$out/identification/comau_model.yaml" \
  datasets/comau/excitation.csv --validate datasets/comau/excitation_exact.csv
echo "== Table II: Monte Carlo over 20 noise seeds of the exact excitation"
"$hosmo" identify --robot configs/robots/comau_smart3.yaml --quiet \
  --out "$out/identification/comau_model_exact.yaml" datasets/comau/excitation_exact.csv \
  --monte-carlo 20 --scenario configs/scenarios/excitation_exact.yaml | tee "$out/identification/table2.txt"
"$hosmo" predict --model "$out/identification/comau_model.yaml" \
  --out "$out/identification/paper_exp_prediction.csv" datasets/comau/paper_exp.csv

echo "== optimal excitation trajectory for the COMAU arm"
"$hosmo" excite --robot configs/robots/comau_smart3.yaml --out "$out/identification/comau_excitation.yaml" \
  --range 1.2 1.0 1.5 --velocity-limit 1 1 2 --acceleration-limit 3 3 6

echo "== real data: double pendulum (datasets/double_pendulum), fit on one run, validate on the other"
scripts/double-pendulum.sh | tee "$out/identification/double_pendulum.md"
"$hosmo" identify --robot configs/robots/double_pendulum.yaml --torque-sampled --extras coulomb,armature \
  --quiet --out "$out/identification/double_pendulum_model.yaml" datasets/double_pendulum/trajectory_01.csv
"$hosmo" predict --model "$out/identification/double_pendulum_model.yaml" --torque-sampled \
  --out "$out/identification/double_pendulum_prediction.csv" datasets/double_pendulum/trajectory_00.csv
echo "== spatial arm: a Franka Panda (7 joints, datasets/panda in libfranka's layout), base parameters"
echo "   fitted on the excitation, validated and predicted on an unseen motion"
"$hosmo" identify --robot configs/robots/franka_panda.yaml --extras coulomb,offset --quiet \
  --out "$out/identification/panda_model.yaml" datasets/panda/excitation.csv \
  --validate datasets/panda/heldout.csv
"$hosmo" predict --model "$out/identification/panda_model.yaml" \
  --out "$out/identification/panda_heldout_prediction.csv" datasets/panda/heldout.csv
echo "== tune the observers against fault-injected runs around the identified model"
echo "   (configs/tuning/comau_default.yaml; the excitation log joins as measured fault-free data)"
for kind in super_twisting sub_optimal momentum; do
  "$hosmo" tune --model "$out/identification/comau_model.yaml" --observer "$kind" --max-evals 0 --quiet \
    --calibrate datasets/comau/excitation.csv --out "$out/diagnosis/observer_${kind}_rule.yaml"
  "$hosmo" tune --model "$out/identification/comau_model.yaml" --observer "$kind" --seed 1 \
    --calibrate datasets/comau/excitation.csv --out "$out/diagnosis/observer_$kind.yaml" \
    --history "$out/diagnosis/tune_${kind}_history.csv" --scores "$out/diagnosis/tune_${kind}_scores.csv" \
    --json > "$out/diagnosis/tune_$kind.json"
done
echo "== observe and evaluate the paper's fault runs (§VII, never used for fitting or tuning)"
for kind in super_twisting sub_optimal momentum; do
  "$hosmo" observe --config "$out/diagnosis/observer_$kind.yaml" --out "$out/diagnosis/paper_exp_$kind.csv" \
    datasets/comau/paper_exp.csv
  echo "-- tuned $kind on paper_exp (§VII)"
  "$hosmo" evaluate --diag "$out/diagnosis/paper_exp_$kind.csv" --truth datasets/comau/paper_exp.csv \
    | tee "$out/diagnosis/paper_exp_$kind.txt"
done
echo "== decision kinds: the Super-Twisting observer tuned with each decision (threshold, adaptive,"
echo "   motion, cusum) on the same runs; the hold-out has a payload and friction the model lacks"
mkdir -p "$out/diagnosis/decision"
"$hosmo" tune --model "$out/identification/comau_model.yaml" --observer super_twisting --seed 1 \
  --decision all --calibrate datasets/comau/excitation.csv --out "$out/diagnosis/decision/decision.yaml" \
  --scores "$out/diagnosis/decision/scores.csv" --json > "$out/diagnosis/decision/decision.json"
scripts/decision-comparison.sh "$out/diagnosis/decision" | tee "$out/diagnosis/decision/decisions.md"
echo "== the Panda: tune the Super-Twisting observer (fixed thresholds) and the momentum observer"
echo "   (motion-dependent thresholds) on simulated runs around its identified model"
echo "   (configs/tuning/panda_default.yaml; --also-local: the default search and the local one from"
echo "   the start, the hold-out choosing; about 4.5 and 1.5 min), observe its bundled fault run (never"
echo "   used), evaluate (docs/spatial.md: these two meet the Panda's targets; Sub-Optimal does not)"
for kind in super_twisting momentum; do
  decision=threshold
  [ "$kind" = momentum ] && decision=motion
  "$hosmo" tune --model "$out/identification/panda_model.yaml" --observer "$kind" --seed 1 \
    --decision "$decision" --also-local \
    --scenarios configs/tuning/panda_default.yaml --calibrate datasets/panda/excitation.csv \
    --out "$out/diagnosis/panda_observer_$kind.yaml" \
    --history "$out/diagnosis/panda_tune_${kind}_history.csv" --json > "$out/diagnosis/panda_tune_$kind.json"
  "$hosmo" observe --config "$out/diagnosis/panda_observer_$kind.yaml" \
    --out "$out/diagnosis/panda_faults_$kind.csv" datasets/panda/faults.csv
  echo "-- tuned $kind on the Panda's fault run"
  "$hosmo" evaluate --diag "$out/diagnosis/panda_faults_$kind.csv" --truth datasets/panda/faults.csv \
    | tee "$out/diagnosis/panda_faults_$kind.txt"
done
echo "== rule-based start vs tuned (§VII and the tuning set's hold-out runs)"
scripts/tune-comparison.sh "$out/diagnosis" | tee "$out/diagnosis/tuning.md"
echo "== observer comparison on §VI and §VII"
scripts/compare-observers.sh | tee "$out/diagnosis/comparison.md"
echo "== a tuning campaign: configs/campaigns/comau_example.yaml (2 observers x 2 decision kinds x"
echo "   2 seeds = 8 tunings), over 2 MPI ranks when hosmo has MPI and mpirun is installed, else in"
echo "   one process; a rerun resumes and keeps the finished items (docs/campaigns.md)"
campaign_args=(campaign configs/campaigns/comau_example.yaml --out "$out/campaign"
               --model "$out/identification/comau_model.yaml")
if command -v mpirun >/dev/null && "$hosmo" --version | grep -q "with MPI"; then
  mpi=(mpirun -np 2 --oversubscribe --bind-to none --mca btl self,vader
       --mca btl_vader_single_copy_mechanism none --mca oob_tcp_if_include lo)
  if [ "$(id -u)" = 0 ]; then
    mpi+=(--allow-run-as-root)
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  fi
  "${mpi[@]}" "$hosmo" "${campaign_args[@]}" -j 1
else
  "$hosmo" "${campaign_args[@]}"
fi
cat "$out/campaign/campaign.md"
echo "== report: figures and an HTML page"
report_args=()
for kind in super_twisting sub_optimal momentum; do
  report_args+=(--diag "$out/diagnosis/paper_exp_$kind.csv" --truth datasets/comau/paper_exp.csv
                --config "$out/diagnosis/observer_$kind.yaml"
                --history "$out/diagnosis/tune_${kind}_history.csv")
done
for run in paper_exp slow_faults; do
  for kind in threshold adaptive motion cusum; do
    report_args+=(--diag "$out/diagnosis/decision/${run}_$kind.csv" --truth "datasets/comau/$run.csv"
                  --config "$out/diagnosis/decision/decision.$kind.yaml")
  done
done
for kind in super_twisting momentum; do
  report_args+=(--diag "$out/diagnosis/panda_faults_$kind.csv" --truth datasets/panda/faults.csv
                --config "$out/diagnosis/panda_observer_$kind.yaml"
                --history "$out/diagnosis/panda_tune_${kind}_history.csv")
done
"$hosmo" report --out "$out/report" "${report_args[@]}" \
  --prediction "$out/identification/paper_exp_prediction.csv" \
  --prediction "$out/identification/double_pendulum_prediction.csv" \
  --prediction "$out/identification/panda_heldout_prediction.csv" \
  --model "$out/identification/comau_model_exact.yaml" \
  --campaign "$out/campaign/campaign.csv"
echo "run: results are in $out/ (logs/, identification/, diagnosis/, campaign/); open $out/report/index.html"
