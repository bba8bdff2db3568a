#!/usr/bin/env bash
# A 6-joint arm through every stage, as a UR5e user runs it (docs/spatial.md):
#   simulate its logs (configs/scenarios/ur5e_*.yaml: an excitation that
#   `hosmo excite` designed, a held-out motion, a fault run never used for
#   tuning) -> identify (default --extras auto) -> tune on
#   configs/tuning/ur5e_default.yaml -> observe the fault run -> evaluate.
# Checks: the identified B(q) is positive definite over the workspace, every
# abrupt fault of the fault run (10 % of its joint's torque limit) is found
# on its own joint within 20 ms with NRMSE <= 0.15, and no false alarm.
#   tests/ur5e_pipeline.sh HOSMO SOURCE_DIR [EVALUATIONS]
set -euo pipefail
hosmo=$(readlink -f "$1")
src=$(readlink -f "$2")
evals=${3:-30}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "ur5e_pipeline.sh: FAIL: $*" >&2
  exit 1
}
cd "$tmp"
for s in excitation heldout faults; do
  "$hosmo" simulate "$src/configs/scenarios/ur5e_$s.yaml" --out "$s.csv" --quiet
done
# identify's summary goes to stderr: kept for the B(q) check, shown either way.
status=0
"$hosmo" identify --robot "$src/configs/robots/ur5e.yaml" --out model.yaml excitation.csv \
  --validate heldout.csv 2> identify.txt || status=$?
cat identify.txt
[ "$status" -eq 0 ] || fail "identify exited with $status"
grep -Eq "^ +joints: 6$" model.yaml || fail "model.yaml is not a 6-joint model"
if grep -q "not positive definite" identify.txt; then fail "identified B(q) is not positive definite"; fi
"$hosmo" tune --model model.yaml --observer super_twisting --seed 1 --max-evals "$evals" \
  --scenarios "$src/configs/tuning/ur5e_default.yaml" --calibrate excitation.csv --out observer.yaml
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
echo "ur5e_pipeline.sh: ok"
