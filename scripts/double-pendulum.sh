#!/usr/bin/env bash
# Real-data check of identification on the double pendulum logs in
# datasets/double_pendulum (or $1): fit on one run, validate on the
# other, both directions, next to the published parameters' prediction error
# on the same preprocessing.  Prints a Markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-datasets/double_pendulum}
for f in "$data/trajectory_00.csv" "$data/trajectory_01.csv"; do
  [ -f "$f" ] || { echo "double-pendulum: $f is missing (the bundled runs are in datasets/double_pendulum/)" >&2; exit 2; }
done
hosmo=${HOSMO:-build/release/hosmo}
robot=configs/robots/double_pendulum.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
err() { sed -n 's/.*relative torque error \([0-9.]*\) (per joint: \([0-9. ]*\)).*/\1 | \2/p'; }
echo "| fit on | validate on | extras | identified: total | per joint | published: total | per joint |"
echo "|---|---|---|---|---|---|---|"
for pair in "00 01" "01 00"; do
  set -- $pair
  pub=$("$hosmo" predict --robot "$robot" --torque-sampled --cutoff 5 --out "$tmp/p.csv" "$data/trajectory_$2.csv" 2>&1 | err)
  for extras in none coulomb coulomb,armature auto; do
    # Each structure explicitly ("none" too: identify's default is --extras auto).
    "$hosmo" identify --robot "$robot" --torque-sampled --extras "$extras" --quiet --out "$tmp/m.yaml" \
      "$data/trajectory_$1.csv"
    ident=$("$hosmo" predict --model "$tmp/m.yaml" --torque-sampled --out "$tmp/p.csv" "$data/trajectory_$2.csv" 2>&1 | err)
    label=$extras
    if [ "$extras" = auto ]; then  # the structure BIC chose, from the model's parameters.extras
      chosen=$(sed -n 's/^  extras: \[\(.*\)\]$/\1/p' "$tmp/m.yaml" | tr -d ' ')
      label="auto (${chosen:-none})"
    fi
    echo "| trajectory_$1 | trajectory_$2 | $label | ${ident% | *} | ${ident#* | } | ${pub% | *} | ${pub#* | } |"
  done
done
# Both runs fitted together, each run's own error (is one model enough for both?).
"$hosmo" identify --robot "$robot" --torque-sampled --extras coulomb,armature --quiet --out "$tmp/both.yaml" \
  "$data/trajectory_00.csv" "$data/trajectory_01.csv"
for r in 00 01; do
  ident=$("$hosmo" predict --model "$tmp/both.yaml" --torque-sampled --out "$tmp/p.csv" "$data/trajectory_$r.csv" 2>&1 | err)
  pub=$("$hosmo" predict --robot "$robot" --torque-sampled --cutoff 5 --out "$tmp/p.csv" "$data/trajectory_$r.csv" 2>&1 | err)
  echo "| both | trajectory_$r (fitted) | coulomb,armature | ${ident% | *} | ${ident#* | } | ${pub% | *} | ${pub#* | } |"
done
