#!/usr/bin/env bash
# Compares rule-based (tune --max-evals 0) and tuned observers on the paper's
# §VII runs (datasets/comau/paper_exp.csv, never seen by the tuner) and on the
# tuning set's hold-out runs.  Usage: scripts/tune-comparison.sh DIR
# where DIR holds observer_KIND_rule.yaml, observer_KIND.yaml and
# tune_KIND.json from scripts/run.sh.  Prints a Markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$1
hosmo=build/release/hosmo
echo "| observer | config | §VII delay j1/j2/j3 (ms) | §VII NRMSE j1/j2/j3 | §VII false alarms | hold-out delay (ms) | hold-out NRMSE | hold-out violations |"
echo "|---|---|---|---|---|---|---|---|"
for kind in super_twisting sub_optimal momentum; do
  [ -f "$dir/observer_$kind.yaml" ] || continue
  for cfg in rule tuned; do
    file="$dir/observer_$kind.yaml"
    [ "$cfg" = rule ] && file="$dir/observer_${kind}_rule.yaml"
    "$hosmo" observe --config "$file" --out "$dir/paper_exp_${kind}_$cfg.csv" datasets/comau/paper_exp.csv 2>/dev/null
    "$hosmo" evaluate --json --diag "$dir/paper_exp_${kind}_$cfg.csv" --truth datasets/comau/paper_exp.csv \
      > "$dir/paper_exp_${kind}_$cfg.json"
    python3 - "$dir/paper_exp_${kind}_$cfg.json" "$dir/tune_$kind.json" "$kind" "$cfg" <<'PY'
import json, sys
ev = json.load(open(sys.argv[1]))
tu = json.load(open(sys.argv[2]))
# The tuned config is the start when tune kept it (the optimum was worse on
# the hold-out runs), or --also-local's optimum when that one won there.
stage = "start" if sys.argv[4] == "rule" else tu.get("chosen", "optimum")
h = tu["holdout"][stage]
d = "/".join("%.0f" % (1000 * e["detection_delay_s"]) if e["detected"] else "missed" for e in ev["events"])
n = "/".join("%.3f" % e["nrmse"] if e["nrmse"] is not None else "-" for e in ev["events"])
print("| %s | %s | %s | %s | %d | %.2f | %.1f %% | %d |" % (sys.argv[3], sys.argv[4], d, n,
      sum(ev["false_alarms"]), 1000 * h["mean_delay_s"], 100 * h["mean_nrmse"], h["violations"]))
PY
  done
done
