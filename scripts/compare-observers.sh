#!/usr/bin/env bash
# Compares the observers on the paper's scenarios (docs/observers.md):
# Super-Twisting (implicit and explicit), Sub-Optimal and the momentum
# baseline, each exported with rule-based gains and thresholds calibrated on
# the fault-free excitation of the same robot.  Prints Markdown tables.
set -euo pipefail
cd "$(dirname "$0")/.."
hosmo=${HOSMO:-build/release/hosmo}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
robot=configs/robots/comau_smart3.yaml
# paper_exp runs on the mismatched robot of excitation.csv; paper_sim on the exact Table II plant.
declare -A fit=([paper_exp]=datasets/comau/excitation.csv [paper_sim]=datasets/comau/excitation_exact.csv)
for scenario in paper_exp paper_sim; do
  "$hosmo" identify --robot "$robot" --quiet --out "$tmp/m.yaml" "${fit[$scenario]}"
  echo
  echo "**$scenario** (model and thresholds from \`${fit[$scenario]}\`)"
  echo
  echo "| observer | joint | delay (ms) | isolated | NRMSE | false alarms | cross-alarm (s) |"
  echo "|---|---|---|---|---|---|---|"
  for variant in "super_twisting implicit" "super_twisting explicit" "sub_optimal" "momentum"; do
    set -- $variant
    # --discretization is Super-Twisting's only (export refuses it for the others).
    "$hosmo" export --model "$tmp/m.yaml" --observer "$1" ${2:+--discretization "$2"} --out "$tmp/o.yaml" \
      --calibrate "${fit[$scenario]}" 2>/dev/null
    "$hosmo" observe --config "$tmp/o.yaml" --out "$tmp/d.csv" "datasets/comau/$scenario.csv" 2>/dev/null
    name=$1
    [ "$1" = super_twisting ] && name="super_twisting ($2)"
    "$hosmo" evaluate --diag "$tmp/d.csv" --truth "datasets/comau/$scenario.csv" | awk -v name="$name" '
      /^[0-9]/ { j=$1; delay[j]=$5; iso[j]=$6; nr[j]=$7 }
      /^joint [0-9]:/ { split($2, a, ":"); fa[a[1]]=$3; ca[a[1]]=$(NF-3) }
      END { for (j=1; j<=3; j++) printf "| %s | %d | %s | %s | %s | %s | %s |\n", (j==1?name:""), j, delay[j], iso[j], nr[j], fa[j], ca[j] }'
  done
done
