#!/usr/bin/env bash
# The embedding example raises the alarms `hosmo observe` raises: the same
# onsets (time, joint, fault estimate), one by one, after the start-up
# transient, on a log with lost samples too (examples/control_loop bridges
# them as observe does, docs/spatial.md §7).
#   tests/control_loop_matches_observe.sh CONTROL_LOOP HOSMO OBSERVER.yaml LOG.csv
set -euo pipefail
loop=$1
hosmo=$2
config=$3
log=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$loop" "$config" "$log" > "$tmp/loop.txt"
grep '^t = ' "$tmp/loop.txt" > "$tmp/loop_onsets.txt" || true
if ! "$hosmo" observe --config "$config" --out "$tmp/diag.csv" "$log" 2> "$tmp/observe.txt"; then
  cat "$tmp/observe.txt" >&2
  exit 1
fi
# The loop's start-up transient (hosmo::kStartupTransient), from its
# summary line: "... alarm onsets after the 1 s start-up transient, ...".
summary=$(tail -n 1 "$tmp/loop.txt")
warmup=$(printf '%s\n' "$summary" | sed -n 's/.* after the \([0-9.e+-]*\) s start-up transient.*/\1/p')
[ -n "$warmup" ] || { echo "control_loop_matches_observe: no summary line from $loop" >&2; exit 1; }
# Onsets in observe's diagnosis after that transient, printed as control_loop prints them.
awk -F, -v warmup="$warmup" '
  /^#/ { next }
  !header { for (c = 1; c <= NF; ++c) col[$c] = c; header = 1; n = 0
            while (("alarm" (n + 1)) in col) ++n; next }
  {
    if (!started) { t0 = $col["t"]; started = 1 }
    for (i = 1; i <= n; ++i) {
      a = $col["alarm" i] + 0
      if (a && !was[i] && $col["t"] - t0 >= warmup + 0)
        printf "t = %.3f s: alarm on joint %d, fault estimate %.2f N·m\n", $col["t"], i, $col["fault_est" i]
      was[i] = a
    }
  }' "$tmp/diag.csv" > "$tmp/observe_onsets.txt"
if ! diff "$tmp/observe_onsets.txt" "$tmp/loop_onsets.txt" > "$tmp/diff.txt"; then
  echo "control_loop_matches_observe: FAILED on $config, $log (< observe, > control_loop):" >&2
  head -20 "$tmp/diff.txt" >&2
  exit 1
fi
count=$(wc -l < "$tmp/loop_onsets.txt")
[ "$count" -gt 0 ] || { echo "control_loop_matches_observe: no onset to compare on $log" >&2; exit 1; }
echo "$summary"
echo "control_loop_matches_observe: $count onsets, the same as observe's ($(basename "$config"), $(basename "$log"))"
