#!/usr/bin/env bash
# Regression guard for moves that must not change behaviour (the layers
# issue): every verb runs on the bundled data, and the SHA-256 of each output
# is compared with tests/data/verb_digests.txt.  Paths never enter the files:
# the verbs run in a scratch folder that links the repository's configs/,
# datasets/ and tests/data/, with relative paths.  Timings go to stderr and
# are not hashed.  The digests are of x86-64 machines with FMA: glibc's libm
# picks its sin/cos/exp by the CPU (GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA
# changes 10 of the outputs in the last bits).  They are checked only where
# `hosmo --version` names the numerics in tests/data/numerics.txt, which
# --update writes with them; elsewhere the test is skipped (exit 77), saying
# why.  Nothing else here depends on
# the machine since the ML covariance left SuiteSparse (2026-12-19) and
# Eigen's product blocking stopped following the CPU's cache sizes
# (hosmo/core/eigen_blocking.hpp, 2026-12-20: a 48 KiB-L1 machine gave 9
# other outputs).
#   tests/verb_digests.sh HOSMO SOURCE_DIR           check
#   tests/verb_digests.sh HOSMO SOURCE_DIR --update  rewrite the digests
set -euo pipefail
hosmo=$(readlink -f "$1")
src=$(readlink -f "$2")
mode=${3:-check}
numerics=$("$hosmo" --version | sed -n 's/^numerics: //p')
[ -n "$numerics" ] || { echo "verb_digests: hosmo --version names no numerics" >&2; exit 1; }
if [ "$mode" != --update ]; then
  want=$(head -n 1 "$src/tests/data/numerics.txt" 2> /dev/null || true)
  [ -n "$want" ] || { echo "verb_digests: tests/data/numerics.txt is missing or empty" >&2; exit 1; }
  if [ "$numerics" != "$want" ]; then
    echo "verb_digests: skipped: this build's numerics ($numerics) are not those the digests" \
      "were made with ($want, tests/data/numerics.txt), so their last bits differ"
    exit 77
  fi
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
ln -s "$src/configs" configs
ln -s "$src/datasets" datasets
mkdir -p tests out
ln -s "$src/tests/data" tests/data
q=--quiet
"$hosmo" simulate $q configs/scenarios/paper_exp.yaml --out out/simulate_paper_exp.csv
"$hosmo" identify $q --robot configs/robots/comau_smart3.yaml --out out/identify_model.yaml \
  datasets/comau/excitation.csv --validate datasets/comau/excitation_exact.csv
"$hosmo" identify $q --json --robot configs/robots/comau_smart3.yaml --out out/identify_coulomb.yaml \
  --extras coulomb datasets/comau/excitation.csv > out/identify_coulomb.json
"$hosmo" identify $q --robot configs/robots/double_pendulum.yaml --torque-sampled \
  --extras coulomb,armature --out out/identify_dp.yaml datasets/double_pendulum/trajectory_01.csv
"$hosmo" predict $q --model out/identify_model.yaml --out out/predict_paper_exp.csv \
  datasets/comau/paper_exp.csv
"$hosmo" predict $q --model out/identify_dp.yaml --torque-sampled --out out/predict_dp.csv \
  datasets/double_pendulum/trajectory_00.csv
"$hosmo" excite $q --robot configs/robots/comau_smart3.yaml --out out/excite.yaml --max-evals 300
for kind in super_twisting sub_optimal momentum; do
  "$hosmo" export $q --model out/identify_model.yaml --observer $kind \
    --calibrate datasets/comau/excitation.csv --out out/export_$kind.yaml
  "$hosmo" observe $q --config out/export_$kind.yaml --out out/observe_$kind.csv \
    datasets/comau/paper_exp.csv
  "$hosmo" evaluate --diag out/observe_$kind.csv --truth datasets/comau/paper_exp.csv \
    > out/evaluate_$kind.txt
  "$hosmo" evaluate --json --diag out/observe_$kind.csv --truth datasets/comau/paper_exp.csv \
    > out/evaluate_$kind.json
done
"$hosmo" observe --config out/export_super_twisting.yaml --out - - \
  < datasets/comau/paper_sim.csv > out/observe_stream.csv
"$hosmo" tune $q --model out/identify_model.yaml --scenarios tests/data/tuning_small.yaml \
  --max-evals 40 --threads 2 --out out/tune.yaml --history out/tune_history.csv \
  --scores out/tune_scores.csv
"$hosmo" report $q --no-plots --out out/report --diag out/observe_super_twisting.csv \
  --truth datasets/comau/paper_exp.csv --config out/export_super_twisting.yaml \
  --model out/identify_model.yaml --history out/tune_history.csv
got=$(cd out && find . -type f ! -name '*.csv.tmp*' | LC_ALL=C sort | xargs sha256sum)
if [ "$mode" = --update ]; then
  printf '%s\n' "$got" > "$src/tests/data/verb_digests.txt"
  printf '%s\n' "$numerics" > "$src/tests/data/numerics.txt"
  echo "verb_digests: wrote $src/tests/data/verb_digests.txt and numerics.txt ($numerics)"
  exit 0
fi
if ! diff <(printf '%s\n' "$got") "$src/tests/data/verb_digests.txt" > "$tmp/diff"; then
  echo "verb_digests: outputs differ from tests/data/verb_digests.txt (< now, > stored):" >&2
  cat "$tmp/diff" >&2
  exit 1
fi
echo "verb_digests: $(printf '%s\n' "$got" | wc -l) outputs match"
