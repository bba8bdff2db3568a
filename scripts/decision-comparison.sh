#!/usr/bin/env bash
# Compares the decision kinds (docs/observers.md, "Decision kinds") of one
# `tune --decision all` run: per fault shape, the mean detection delay on the
# tuning set's hold-out runs (never used for tuning: other seeds, motion and
# a payload and friction the model lacks), and on the unseen §VII (abrupt)
# and slow-fault (ramps, sinusoid) runs.
# Usage: scripts/decision-comparison.sh DIR  (DIR holds decision.json,
# decision.KIND.yaml and scores.KIND.csv from scripts/run.sh).  Prints Markdown.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$1
hosmo=build/release/hosmo
for kind in threshold adaptive motion cusum; do
  for run in paper_exp slow_faults; do
    truth=datasets/comau/$run.csv
    "$hosmo" observe -q --config "$dir/decision.$kind.yaml" --out "$dir/${run}_$kind.csv" "$truth"
    "$hosmo" evaluate --json --diag "$dir/${run}_$kind.csv" --truth "$truth" > "$dir/${run}_$kind.json"
  done
done
python3 - "$dir" <<'PY'
import csv, json, sys
d = sys.argv[1]
summary = json.load(open(d + "/decision.json"))
chosen = {x["decision"]: x["chosen"] for x in summary["decisions"]}
kinds = ["threshold", "adaptive", "motion", "cusum"]
shapes = ["abrupt", "ramp", "sinusoidal", "intermittent", "loss_of_effectiveness"]
def holdout(kind):
    rows = [r for r in csv.DictReader(l for l in open(f"{d}/scores.{kind}.csv") if not l.startswith("#"))
            if r["set"] == "holdout" and r["stage"] == chosen[kind]]
    out = {}
    for s in shapes:
        ev = [r for r in rows if r["run"].split("/")[2] == s and r["joint"]]
        det = [float(r["delay_ms"]) for r in ev if r["delay_ms"]]
        out[s] = (sum(det) / len(det) if det else float("nan"), len(ev) - len(det))
    seen = set()
    fa = 0
    for r in rows:
        if r["run"] not in seen:
            seen.add(r["run"]); fa += int(r["false_alarms"])
    return out, fa
def run(kind, name):
    ev = json.load(open(f"{d}/{name}_{kind}.json"))
    delays = "/".join("%.0f" % (1000 * e["detection_delay_s"]) if e["detected"] else "missed" for e in ev["events"])
    return delays, sum(ev["false_alarms"]), max(ev["cross_alarm_time_s"])
print("Mean detection delay (ms) per fault shape on the hold-out runs, and the delays per joint on the unseen runs.")
print()
print("| decision (config) | hold-out abrupt | ramp | sinusoid | intermittent | loss of eff. | hold-out missed | hold-out false alarms | §VII j1/j2/j3 | slow faults j1/j2/j3 | false alarms §VII + slow | longest cross-alarm (ms) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for k in kinds:
    h, fa = holdout(k)
    cells = ["%.1f" % h[s][0] for s in shapes]
    missed = sum(h[s][1] for s in shapes)
    p, pfa, pc = run(k, "paper_exp")
    s, sfa, sc = run(k, "slow_faults")
    print(f"| {k} ({chosen[k]}) | " + " | ".join(cells) +
          f" | {missed} | {fa} | {p} | {s} | {pfa} + {sfa} | {1000 * max(pc, sc):.0f} |")
PY
