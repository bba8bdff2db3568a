#!/usr/bin/env bash
# A spatial arm through every stage, as its user runs it (docs/spatial.md):
#   simulate its logs (configs/scenarios/ARM_*.yaml: an excitation that
#   `hosmo excite` designed, a fault run never used for tuning, and a
#   held-out motion where there is one) -> identify (default --extras auto)
#   -> tune on configs/tuning/ARM_default.yaml -> observe the fault run with
#   the config alone -> evaluate.
# Checks: the identified B(q) is positive definite over the workspace, every
# abrupt fault of the fault run is found on its own joint within 20 ms with
# NRMSE <= 0.15, and no false alarm.
#   tests/spatial_pipeline.sh HOSMO SOURCE_DIR ARM ROBOT_FILE JOINTS [EVALUATIONS
#     [OBSERVER [DECISION]]]
#   e.g. ARM ur5e, ROBOT_FILE configs/robots/ur5e.yaml, JOINTS 6; the observer
#   defaults to super_twisting, the decision to threshold
set -euo pipefail
hosmo=$(readlink -f "$1")
src=$(readlink -f "$2")
arm=$3
robot=$src/$4
joints=$5
evals=${6:-30}
observer=${7:-super_twisting}
decision=${8:-threshold}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "spatial_pipeline.sh ($arm): FAIL: $*" >&2
  exit 1
}
cd "$tmp"
validate=()
for s in excitation heldout faults; do
  scenario=$src/configs/scenarios/${arm}_$s.yaml
  [ "$s" = heldout ] && { [ -f "$scenario" ] || continue; validate=(--validate heldout.csv); }
  "$hosmo" simulate "$scenario" --out "$s.csv" --quiet
done
# identify's summary goes to stderr: kept for the B(q) check, shown either way.
status=0
"$hosmo" identify --robot "$robot" --out model.yaml excitation.csv "${validate[@]}" \
  2> identify.txt || status=$?
cat identify.txt
[ "$status" -eq 0 ] || fail "identify exited with $status"
grep -Eq "^ +joints: $joints$" model.yaml || fail "model.yaml is not a $joints-joint model"
if grep -q "not positive definite" identify.txt; then fail "identified B(q) is not positive definite"; fi
"$hosmo" tune --model model.yaml --observer "$observer" --decision "$decision" --seed 1 \
  --max-evals "$evals" \
  --scenarios "$src/configs/tuning/${arm}_default.yaml" --calibrate excitation.csv --out observer.yaml \
  --json > tune.json 2> tune.txt || { cat tune.txt >&2; fail "tune exited with an error"; }
cat tune.txt >&2
# The runs that leave the robot's joint limits: --json lists them, one entry
# per run and joint, and the warning on stderr counts the same runs.
leaving=$({ grep -oE '"(tuning|holdout)/s[0-9]+/[^:"]*: joint' tune.json || true; } | sort -u | wc -l)
if [ "$leaving" -gt 0 ]; then
  grep -q "^tune: warning: $leaving of [0-9]* simulated runs leave the robot's joint" tune.txt ||
    fail "--json lists $leaving runs over a joint limit, the warning does not say so"
elif grep -q "leave the robot's joint" tune.txt; then
  fail "a warning about joint limits, but --json lists no run"
fi
# The deployed config stands alone: no robot file, no URDF beside it.
mkdir deploy && cp observer.yaml faults.csv deploy/ && cd deploy
"$hosmo" observe --config observer.yaml --out diagnosis.csv faults.csv
"$hosmo" evaluate --diag diagnosis.csv --truth faults.csv > evaluation.txt
cat evaluation.txt
# joint onset end peak delay_ms isolated nrmse, one row per fault event
awk 'BEGIN { events = 0; bad = 0 }
     $1 ~ /^[0-9]+$/ && NF == 7 {
       events++
       if ($5 !~ /^[0-9.]+$/ || $5 + 0 > 20) { print "joint " $1 ": delay " $5 " ms"; bad = 1 }
       if ($6 != "yes") { print "joint " $1 ": not isolated"; bad = 1 }
       if ($7 + 0 > 0.15) { print "joint " $1 ": NRMSE " $7; bad = 1 }
     }
     /false alarm\(s\)/ && $3 != "0" { print $0; bad = 1 }
     END { if (events != 3) { print events " fault events, expected 3"; bad = 1 }; exit bad }' \
  evaluation.txt || fail "the fault run's targets are not met"
echo "spatial_pipeline.sh ($arm): ok"
