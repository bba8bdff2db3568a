#!/usr/bin/env bash
# hosmo campaign (docs/campaigns.md), as a user runs it:
#   1. byte-identical results with 1 process, 1 rank, 2 ranks (items per
#      rank) and 2 ranks sharing one tuning; tune itself with 1 and 2 ranks;
#   2. SIGKILL midway (to every rank), rerun: finished items are kept as
#      they were, none is computed twice (counted), the final table equals an
#      uninterrupted run's;
#   3. a failing item is recorded and the others finish (exit 1);
#   4. malformed campaign files: exit 2, a message naming the field, and
#      nothing written.
# The MPI parts run when hosmo was built with MPI and mpirun is there.
#   tests/campaign.sh HOSMO SOURCE_DIR [nompi]
# (nompi: the sanitizer build, where Open MPI's own allocations would be
# reported as leaks.)
set -euo pipefail
hosmo=$(readlink -f "$1")
src=$(readlink -f "$2")
mpi_wanted=${3:-mpi}
tmp=$(mktemp -d)
cleanup() {
  [ -n "${bg:-}" ] && kill -9 "$bg" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
cd "$tmp"
fail() {
  echo "campaign.sh: FAIL: $*" >&2
  exit 1
}
# The bundled files name each other relatively (tests/data -> ../../configs):
# the work folder is tmp/work, its data/ stands for tests/data.
ln -s "$src/configs" configs
mkdir -p work/data
cd work
cp "$src/tests/data/tuning_small.yaml" "$src/tests/data/tune_short.yaml" \
  "$src/tests/data/campaign_small.yaml" data/
"$hosmo" identify -q --robot "$src/configs/robots/comau_smart3.yaml" --out data/model.yaml \
  "$src/datasets/comau/excitation.csv"

mpi=0
if [ "$mpi_wanted" = mpi ] && command -v mpirun > /dev/null &&
  "$hosmo" --version | grep -q "with MPI"; then mpi=1; fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
# One machine, loopback only: shared memory between ranks, no network.
mpirun_options=(--allow-run-as-root --oversubscribe --mca btl self,vader
  --mca btl_vader_single_copy_mechanism none --mca oob_tcp_if_include lo)
mpirun_() { mpirun "${mpirun_options[@]}" "$@"; }

# --- 1. the same bytes for any rank count --------------------------------
"$hosmo" campaign -q data/campaign_small.yaml --out c_local -j 2
[ -f c_local/campaign.csv ] || fail "no campaign.csv"
[ "$(grep -c ',ok,' c_local/campaign.csv)" = 4 ] || fail "expected 4 ok items"
# The report's campaign page: every item in its table, and its figures.
"$hosmo" report -q --campaign c_local/campaign.csv --out rep
[ "$(grep -c '<tr><td>[0-9]' rep/campaign.html)" = 4 ] || fail "campaign.html lacks items"
grep -q "href='campaign.html'" rep/index.html || fail "index.html does not link the campaign page"
if command -v gnuplot > /dev/null; then
  for f in campaign_objective campaign_tradeoff; do
    [ -s "rep/fig/$f.svg" ] || fail "no figure $f"
  done
fi
if [ $mpi = 1 ]; then
  mpirun_ -np 1 "$hosmo" campaign -q data/campaign_small.yaml --out c_np1 -j 2
  mpirun_ -np 2 "$hosmo" campaign -q data/campaign_small.yaml --out c_np2 -j 1
  diff -r c_local c_np1 > /dev/null || fail "1 rank differs from one process"
  diff -r c_local c_np2 > /dev/null || fail "2 ranks (whole tunings) differ from one process"
  # Fewer items than ranks: the two ranks share one tuning's runs.
  sed 's/seeds: \[1, 2\]/seeds: [1]/; s/observers: \[super_twisting, momentum\]/observers: [super_twisting]/' \
    data/campaign_small.yaml > data/campaign_one.yaml
  "$hosmo" campaign -q data/campaign_one.yaml --out c1_local
  mpirun_ -np 2 "$hosmo" campaign -q data/campaign_one.yaml --out c1_np2 -j 1
  diff -r c1_local c1_np2 > /dev/null || fail "2 ranks sharing a tuning differ from one process"
  # tune itself: 1 process against 2 ranks x 1 thread.
  t="tune -q --model data/model.yaml --scenarios data/tuning_small.yaml --max-evals 30"
  "$hosmo" $t --threads 2 --out t_local.yaml --scores t_local.csv
  mpirun_ -np 2 "$hosmo" $t --threads 1 --out t_np2.yaml --scores t_np2.csv
  cmp t_local.yaml t_np2.yaml || fail "tune: 2 ranks wrote another config"
  cmp t_local.csv t_np2.csv || fail "tune: 2 ranks wrote other scores"
  # And with --also-local (its second search and the choice among three).
  "$hosmo" $t --also-local --threads 2 --out tl_local.yaml --scores tl_local.csv
  mpirun_ -np 2 "$hosmo" $t --also-local --threads 1 --out tl_np2.yaml --scores tl_np2.csv
  cmp tl_local.yaml tl_np2.yaml || fail "tune --also-local: 2 ranks wrote another config"
  cmp tl_local.csv tl_np2.csv || fail "tune --also-local: 2 ranks wrote other scores"
  grep -q ',local,' tl_np2.csv || fail "tune --also-local: no local scores"
  # Ranks that compute other numbers are refused, before anything is
  # written: here rank 1's glibc is made to take its libm code without FMA
  # (on a CPU with FMA the two differ in last bits; on one without, or a
  # build whose numerics that does not change, the case does not apply).
  nofma=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-FMA4
  if [ "$("$hosmo" --version | grep '^numerics:')" != \
    "$(GLIBC_TUNABLES=$nofma "$hosmo" --version | grep '^numerics:')" ]; then
    rc=0
    mpirun_ -np 1 "$hosmo" $t --threads 1 --out t_mixed.yaml : \
      -np 1 -x GLIBC_TUNABLES=$nofma "$hosmo" $t --threads 1 \
      --out t_mixed.yaml > /dev/null 2> t_mixed.err || rc=$?
    [ "$rc" = 1 ] || fail "tune on ranks with other libm code: exit $rc, not 1: $(cat t_mixed.err)"
    grep -q "hosmo: failure: the MPI ranks would not compute the same numbers: rank 1 (host" \
      t_mixed.err || fail "tune on ranks with other libm code: $(cat t_mixed.err)"
    [ -e t_mixed.yaml ] && fail "tune on ranks with other libm code wrote its config"
    echo "campaign.sh: ranks whose libm differs (FMA or not) are refused, nothing written"
  else
    echo "campaign.sh: the mixed-libm case does not apply (GLIBC_TUNABLES=$nofma does not change this build's numerics)"
  fi
  echo "campaign.sh: 1 process, 1 rank and 2 ranks agree byte for byte (campaign and tune, also --also-local)"
  # SIGUSR1 to mpirun (which forwards it) stops a 2-rank tune at one
  # evaluation on both ranks; rank 0 writes the best so far, both exit 138.
  big="tune --model data/model.yaml --scenarios data/tuning_small.yaml --max-evals 1000000"
  # (mpirun itself in the background, not the function's shell: $! is its pid)
  mpirun "${mpirun_options[@]}" -np 2 "$hosmo" $big --threads 1 --out s_np2.yaml \
    --history s_np2.csv > /dev/null 2> s_np2.err &
  bg=$!
  for _ in $(seq 1 300); do
    grep -q "tune: simulating" s_np2.err 2> /dev/null && break
    sleep 0.1
  done
  sleep 3 # the small set's runs are simulated in well under a second
  kill -USR1 "$bg"
  rc=0
  wait "$bg" || rc=$?
  bg=
  [ "$rc" = 138 ] || fail "tune stopped by SIGUSR1 under mpirun: exit $rc, not 138: $(cat s_np2.err)"
  grep -q "before the search began" s_np2.err && fail "the 3 s wait did not reach the search"
  [ "$(grep -c 'tune: stopping at the end of this evaluation' s_np2.err)" = 1 ] ||
    fail "the stop note is not written once (by rank 0)"
  k=$(sed -n 's/^tune: stopped by signal 10 (User defined signal 1) after \([0-9]*\) of .*/\1/p' s_np2.err)
  [ -n "$k" ] || fail "no stop line: $(cat s_np2.err)"
  grep -q "stopped: by signal 10 (User defined signal 1) after $k of 1000000 evaluations" \
    s_np2.yaml || fail "the stopped config does not say so"
  # The K evaluations are one process's first K, bit for bit (a budget
  # whose global phase holds them all: the global phase does not depend on it).
  n1=$(((k + 1) * 5 / 3 + 10))
  "$hosmo" tune -q --model data/model.yaml --scenarios data/tuning_small.yaml --max-evals "$n1" \
    --out s_local.yaml --history s_local.csv
  [ "$(grep -c '^[0-9]' s_np2.csv)" = $((k + 1)) ] || fail "the history has not rows 0..$k"
  cmp <(grep '^[0-9]' s_np2.csv) <(grep '^[0-9]' s_local.csv | head -n $((k + 1))) ||
    fail "2 ranks stopped by a signal evaluated other points than one process"
  echo "campaign.sh: SIGUSR1 stopped a 2-rank tune after $k evaluations, written once, as one process's first $k"
  # --resume on 2 ranks gives those back and ends where one process ends.
  mpirun_ -np 2 "$hosmo" tune -q --model data/model.yaml --scenarios data/tuning_small.yaml \
    --max-evals "$n1" --threads 1 --out s_resumed.yaml --history s_resumed.csv --resume s_np2.csv
  cmp s_resumed.yaml s_local.yaml || fail "tune --resume on 2 ranks wrote another config"
  cmp s_resumed.csv s_local.csv || fail "tune --resume on 2 ranks wrote another history"
  echo "campaign.sh: --resume on 2 ranks gave the $k back and wrote one process's config and history"
else
  echo "campaign.sh: the MPI checks are skipped (nompi given, hosmo without MPI, or no mpirun)"
fi

# --- 2. killed midway, resumed -------------------------------------------
# Items long enough to be killed between two of them: 200 evaluations in
# Release, fewer in the sanitizer build, which runs several times slower.
kill_evals=200
[ "$mpi_wanted" = mpi ] || kill_evals=40
sed "s/seeds: \[1, 2\]/seeds: [1, 2, 3, 4]/; s/max_evals: 30/max_evals: $kill_evals/" \
  data/campaign_small.yaml > data/campaign_kill.yaml
"$hosmo" campaign -q data/campaign_kill.yaml --out k_ref -j 1
total=$(ls k_ref/items | wc -l)
[ "$total" = 8 ] || fail "expected 8 items, got $total"
launch=("$hosmo")
[ $mpi = 1 ] && launch=(mpirun_ -np 2 "$hosmo")
"${launch[@]}" campaign -q data/campaign_kill.yaml --out k_run -j 1 > /dev/null 2>&1 &
bg=$!
disown "$bg" 2> /dev/null || true  # no "Killed" job report
for _ in $(seq 1 600); do
  n=$(find k_run/items -name item.json 2> /dev/null | wc -l || true)
  [ "$n" -ge 1 ] && break
  sleep 0.05
done
# SIGKILL to every rank (and the launcher): nothing gets to clean up.
pkill -9 -f "campaign -q data/campaign_kill.yaml --out k_run" || true
kill -9 "$bg" 2> /dev/null || true
wait "$bg" 2> /dev/null || true
bg=
done_before=$(find k_run/items -name item.json | wc -l)
[ "$done_before" -ge 1 ] || fail "no item finished before the kill"
[ "$done_before" -lt "$total" ] || fail "the campaign finished before the kill (make it slower)"
[ ! -f k_run/campaign.csv ] || fail "a killed campaign wrote its table"
# What was finished, with its time stamps: it must be left alone.
# (An item whose row.tsv is written but not its item.json is not finished.)
finished_files=()
for f in k_run/items/*/item.json; do
  d=$(dirname "$f")
  finished_files+=("$f" "$d/row.tsv")
  if [ -f "$d/observer.yaml" ]; then finished_files+=("$d/observer.yaml"); fi
done
stat -c '%n %Y.%y %s' "${finished_files[@]}" | sort > before.txt
"${launch[@]}" campaign data/campaign_kill.yaml --out k_run -j 1 2> resume.err
stat -c '%n %Y.%y %s' "${finished_files[@]}" | sort > after.txt
cmp before.txt after.txt || fail "the rerun touched items that were finished"
line=$(grep "computed now" resume.err)
now=$(sed 's/.*items: \([0-9]*\) computed now, \([0-9]*\) already.*/\1/' <<< "$line")
kept=$(sed 's/.*items: \([0-9]*\) computed now, \([0-9]*\) already.*/\2/' <<< "$line")
[ "$kept" = "$done_before" ] || fail "rerun kept $kept items, $done_before were finished"
[ $((now + done_before)) = "$total" ] ||
  fail "computed $done_before before the kill and $now after: $total items"
for f in campaign.md campaign.csv campaign.json; do
  cmp "k_ref/$f" "k_run/$f" || fail "the resumed $f differs from an uninterrupted run's"
done
# The progress lines count the finished items on disk, the kept ones too:
# the first counts them and one more (two ranks: one or two more), the item
# finished last counts all.
first=$(grep -o '[0-9]*/[0-9]* done' resume.err | head -1)
most=$(grep -o '[0-9]*/[0-9]* done' resume.err | sort -n | tail -1)
first_n=${first%%/*}
[ "$first_n" -gt "$done_before" ] && [ "$first_n" -le $((done_before + 1 + mpi)) ] ||
  fail "the first progress line says '$first', $done_before items were finished before it"
[ "$most" = "$total/$total done" ] || fail "the progress lines end at '$most' of $total items"
for d in k_ref/items/*; do
  cmp "$d/observer.yaml" "k_run/items/$(basename "$d")/observer.yaml" ||
    fail "resumed item $(basename "$d") differs"
done
echo "campaign.sh: killed with $done_before/$total items done; the rerun computed $now, kept $kept, same tables"
# A third run has nothing to do.
"$hosmo" campaign data/campaign_kill.yaml --out k_run 2> again.err
grep -q "items: 0 computed now, 8 already" again.err || fail "a finished campaign recomputed items"
# A finished item whose row.tsv was cut short (a copy of DIR that stopped
# halfway) is tuned again, with a warning; it was once tabled as an empty row.
victim=$(find k_run/items -mindepth 1 -maxdepth 1 -type d | sort | head -1)
head -c 40 "$victim/row.tsv" > row.cut
mv row.cut "$victim/row.tsv"
"$hosmo" campaign data/campaign_kill.yaml --out k_run 2> cut.err
grep -q "warning: item $(basename "$victim"): its row.tsv is cut short" cut.err ||
  fail "no warning for a cut row.tsv: $(cat cut.err)"
grep -q "items: 1 computed now, 7 already" cut.err || fail "the cut item was not tuned again"
for f in campaign.md campaign.csv campaign.json; do
  cmp "k_ref/$f" "k_run/$f" || fail "after the cut item's rerun $f differs"
done
# ...and so is one whose row.tsv has field $2 set to $3 by hand: warned
# about with $4, tuned again, and the tables are the reference's.
retuned_after_edit() {
  local victim=$1 field=$2 value=$3 said=$4
  awk -v f="$field" -v v="$value" 'BEGIN { FS = OFS = "\t" } { $f = v; print }' \
    "$victim/row.tsv" > row.edit
  mv row.edit "$victim/row.tsv"
  "$hosmo" campaign data/campaign_kill.yaml --out k_run 2> edit.err
  grep -q "warning: item $(basename "$victim"): its row.tsv's $said" edit.err ||
    fail "no warning for '$value' in row.tsv's field $field: $(cat edit.err)"
  grep -q "items: 1 computed now, 7 already" edit.err ||
    fail "the item with '$value' in row.tsv was not tuned again"
  for f in campaign.md campaign.csv campaign.json; do
    cmp "k_ref/$f" "k_run/$f" || fail "after the rerun of the item with '$value', $f differs"
  done
}
victim=$(find k_run/items -mindepth 1 -maxdepth 1 -type d | sort | tail -1)
# A metric that is not a number (it went into campaign.json as it stood).
retuned_after_edit "$victim" 10 nan "holdout_objective: 'nan' is not a finite"
# An evaluation count that is not a count (1e30 passed as a number).
retuned_after_edit "$victim" 9 1e30 "evaluations: '1e30' is not a count"
# Nor is a count of runs over the limits (field 21, the last).
retuned_after_edit "$victim" 21 2.5 "runs_over_limits: '2.5' is not a count of runs"
echo "campaign.sh: a finished item with a cut row.tsv, a NaN or a count of 1e30 or 2.5 in it is tuned again, same tables"
# Killed during an item: the item's last checkpoint (items/ITEM/history.csv)
# is given back to the rerun's search, which ends as the uninterrupted item.
sed 's/seeds: \[1, 2\]/seeds: [1]/; s/observers: \[super_twisting, momentum\]/observers: [super_twisting]/' \
  data/campaign_kill.yaml > data/campaign_mid.yaml
"$hosmo" campaign -q data/campaign_mid.yaml --out m_ref -j 1
"$hosmo" campaign -q data/campaign_mid.yaml --out m_run -j 1 --checkpoint 0.02 > /dev/null 2>&1 &
bg=$!
disown "$bg" 2> /dev/null || true
for _ in $(seq 1 1200); do
  find m_run/items -name history.csv 2> /dev/null | grep -q . && break
  sleep 0.01
done
kill -9 "$bg" 2> /dev/null || true
bg=
[ -z "$(find m_run/items -name item.json)" ] || fail "the item finished before the kill (make it slower)"
mid=$(find m_run/items -name history.csv)
[ -n "$mid" ] || fail "no checkpoint of the running item"
ck=$(sed -n 's/.*: checkpoint after \([0-9]*\) of .*/\1/p' "$mid")
[ -n "$ck" ] || fail "the item's history.csv is not a checkpoint: $(head -3 "$mid")"
"$hosmo" campaign data/campaign_mid.yaml --out m_run -j 1 2> mid.err
grep -q "($ck evaluations given back from its history.csv)" mid.err ||
  fail "the killed item's $ck evaluations were not given back: $(cat mid.err)"
for f in campaign.md campaign.csv campaign.json; do
  cmp "m_ref/$f" "m_run/$f" || fail "the item resumed from its checkpoint: $f differs"
done
diff -r m_ref/items m_run/items > /dev/null || fail "the item resumed from its checkpoint differs"
echo "campaign.sh: killed during an item after $ck evaluations; the rerun gave them back, same files"

# --- 3. a failing item does not stop the others ---------------------------
# The Panda's tuning set with a COMAU model: that item cannot be tuned.
cat > data/campaign_fail.yaml << EOF
format: hosmo-campaign/1
models: [model.yaml]
observers: [super_twisting]
tuning_sets: [tuning_small.yaml, $src/configs/tuning/panda_default.yaml]
tune: {max_evals: 10}
EOF
set +e
"$hosmo" campaign data/campaign_fail.yaml --out f 2> fail.err
rc=$?
set -e
[ $rc = 1 ] || fail "a campaign with a failed item exited $rc (expected 1)"
grep -q ',ok,' f/campaign.csv || fail "the good item is missing"
grep -q ',failed,' f/campaign.csv || fail "the failed item is not recorded"
grep -q '"status": "failed"' f/items/001-*/item.json || fail "no failure in item.json"
echo "campaign.sh: a failing item is recorded and the other finishes"
# tune.filter_stages reaches every item's config (and its key).
cat > data/campaign_two.yaml << EOF
format: hosmo-campaign/1
models: [model.yaml]
observers: [sub_optimal]
tuning_sets: [tuning_small.yaml]
seeds: [010]
tune: {max_evals: 0, filter_stages: 2}
EOF
"$hosmo" campaign -q data/campaign_two.yaml --out two
grep -q '^    stages: 2$' two/items/000-*/observer.yaml || fail "filter_stages 2 is not in the item's config"
# A seed is read in decimal, as every integer of hosmo's files: 010 is 10.
ls -d two/items/000-*-s10 > /dev/null || fail "seeds: [010] was not read as 10: $(ls two/items)"
echo "campaign.sh: tune.filter_stages reaches the items; seed 010 is 10"
# tune.also_local reaches the items: the local search from the start runs
# beside the default one (the algorithm says so) and the provenance has its
# hold-out score.
cat > data/campaign_local.yaml << EOF
format: hosmo-campaign/1
models: [model.yaml]
observers: [super_twisting]
tuning_sets: [tuning_small.yaml]
tune: {max_evals: 12, also_local: true}
EOF
"$hosmo" campaign -q data/campaign_local.yaml --out local
grep -q 'LN_SBPLX from the start (11)' local/items/000-*/observer.yaml ||
  fail "also_local did not run the local search in the item"
grep -q '^    local_holdout:' local/items/000-*/observer.yaml || fail "no local_holdout in the item's provenance"
echo "campaign.sh: tune.also_local reaches the items"

# --- 3b. runs over a spatial robot's joint limits -------------------------
# Panda runs with a 10 % fault on joint 7 spin it past its speed limit
# (docs/tuning.md, "Joint limits"). tune counts them in its warning and lists
# them in --json (the same with 2 ranks, each checking its own runs: the
# hold-out's four runs of equal cost alternate between the ranks, so rank 1
# simulates joint 7's), and a campaign item of the same set says the same
# count.
cat > data/panda_limits.yaml << EOF
format: hosmo-tuning/1
name: panda_limits
fault_duration: 1.5
faults:
  - {kind: abrupt, magnitude: [0.05, 0.05, 0.05, 0.05, 0.10, 0.10, 0.10], joints: [6, 7]}
sets:
  tuning: {scenario: $src/configs/scenarios/panda_tune_base.yaml, seeds: [1], onsets: [2.0], fault_free: 1}
  holdout: {scenario: $src/configs/scenarios/panda_tune_holdout.yaml, seeds: [9, 10], onsets: [2.2], fault_free: 0}
EOF
panda_model=$src/configs/observers/panda_model.yaml
"$hosmo" tune --model "$panda_model" --scenarios data/panda_limits.yaml --max-evals 0 \
  --out limits.yaml --json > limits.json 2> limits.err
over=$({ grep -oE '"(tuning|holdout)/s[0-9]+/[^:"]*: joint' limits.json || true; } | sort -u | wc -l)
[ "$over" -ge 1 ] || fail "no Panda run over joint 7's speed: $(cat limits.err)"
grep -q "^tune: warning: $over of 7 simulated runs leave the robot's joint ranges or speeds" limits.err ||
  fail "tune's warning does not count the $over runs --json lists: $(cat limits.err)"
grep -q "tuning/s1/abrupt/j7: joint 7: speed" limits.err || fail "the joint-7 run is not named: $(cat limits.err)"
if [ "$mpi" = 1 ]; then
  mpirun_ -np 2 "$hosmo" tune --model "$panda_model" --scenarios data/panda_limits.yaml --max-evals 0 \
    --out limits2.yaml --json > limits2.json 2> limits2.err
  diff <(grep -o '"limit_excursions": \[[^]]*\]' limits.json) \
    <(grep -o '"limit_excursions": \[[^]]*\]' limits2.json) > /dev/null ||
    fail "2 ranks list other limit excursions than one process"
fi
cat > data/campaign_limits.yaml << EOF
format: hosmo-campaign/1
models: [$panda_model]
observers: [super_twisting]
tuning_sets: [panda_limits.yaml]
tune: {max_evals: 0}
EOF
"$hosmo" campaign data/campaign_limits.yaml --out limits_c 2> limits_c.err
grep -q "(warning: $over of its simulated runs leave the robot's joint ranges or speeds)" limits_c.err ||
  fail "the campaign item does not say its $over runs over the limits: $(cat limits_c.err)"
# ...and so do its tables (once said on stderr alone) and its item.json.
col=$(head -2 limits_c/campaign.csv | tail -1 | tr ',' '\n' | grep -n '^runs_over_limits$' | cut -d: -f1)
[ -n "$col" ] || fail "campaign.csv has no runs_over_limits column: $(head -2 limits_c/campaign.csv)"
[ "$(tail -1 limits_c/campaign.csv | cut -d, -f"$col")" = "$over" ] ||
  fail "campaign.csv's runs_over_limits is not $over: $(tail -1 limits_c/campaign.csv)"
grep -q "\"error\": \"\", \"runs_over_limits\": $over}" limits_c/campaign.json ||
  fail "campaign.json lacks the count $over (its last key)"
grep -q "\"runs_over_limits\": $over}" limits_c/items/000-*/item.json || fail "item.json lacks the count $over"
grep -q "| $over |$" limits_c/campaign.md || fail "campaign.md's last column is not $over: $(cat limits_c/campaign.md)"
# The planar COMAU campaign's runs have no joint limits to leave: 0 each.
[ "$(tail -n +3 c_local/campaign.csv | cut -d, -f"$col" | sort -u)" = 0 ] ||
  fail "the COMAU items' runs_over_limits are not all 0: $(cat c_local/campaign.csv)"
# A finished item of the layout before that column (one field fewer in its
# row.tsv) is kept, not tuned again; its count is unknown: empty.
item=$(ls -d limits_c/items/000-*)
awk -v c="$col" 'BEGIN { FS = OFS = "\t" } { for (i = c; i < NF; ++i) $i = $(i + 1); NF = NF - 1; print }' \
  "$item/row.tsv" > row.old
[ "$(awk -F'\t' '{ print NF }' row.old)" = "$(( $(awk -F'\t' '{ print NF }' "$item/row.tsv") - 1 ))" ] ||
  fail "the old-layout row was not made"
mv row.old "$item/row.tsv"
"$hosmo" campaign data/campaign_limits.yaml --out limits_c 2> limits_old.err
grep -q "items: 0 computed now, 1 already" limits_old.err ||
  fail "an item of the older row layout was tuned again: $(cat limits_old.err)"
[ "$(tail -1 limits_c/campaign.csv | cut -d, -f"$col")" = "" ] ||
  fail "the older row's runs_over_limits is not empty: $(tail -1 limits_c/campaign.csv)"
grep -q '"runs_over_limits": null' limits_c/campaign.json || fail "campaign.json: the unknown count is not null"
echo "campaign.sh: $over Panda runs over the joint limits, counted alike by tune (1 and 2 ranks), --json, campaign's progress line, its tables and item.json; an item of the older row layout is kept"

# --- 4. malformed campaign files -----------------------------------------
bad() {  # bad NAME EXPECTED_MESSAGE_PART (the file is data/NAME.yaml)
  set +e
  "$hosmo" campaign "data/$1.yaml" --out "out_$1" 2> "$1.err"
  local rc=$?
  set -e
  [ $rc = 2 ] || fail "$1: exit $rc (expected 2): $(cat "$1.err")"
  grep -q -- "$2" "$1.err" || fail "$1: message lacks '$2': $(cat "$1.err")"
  [ ! -e "out_$1" ] || fail "$1: wrote $(ls -R "out_$1")"
}
head_ok='format: hosmo-campaign/1
models: [model.yaml]
tuning_sets: [tuning_small.yaml]'
printf '%s\nobservers: [super_twisting]\n' "${head_ok/format: hosmo-campaign\/1/format: hosmo-campaign/9}" > data/badformat.yaml
bad badformat "expected 'hosmo-campaign/1'"
printf '%s\nobservers: [super_twisting, kalman]\n' "$head_ok" > data/badobserver.yaml
bad badobserver "unknown 'kalman'"
printf '%s\nobservers: [super_twisting]\nseeds: [1e999]\n' "$head_ok" > data/badseed.yaml
bad badseed "seeds"
printf '%s\nobservers: [super_twisting]\nseeds: [1, 1]\n' "$head_ok" > data/dupseed.yaml
bad dupseed "given twice"
printf '%s\nobservers: [super_twisting]\nseeds: [1.5]\n' "$head_ok" > data/halfseed.yaml
bad halfseed "field 'seeds': seeds are whole numbers in \[0, 2^32): '1.5' is not an integer"
printf '%s\nobservers: [super_twisting]\nseeds: [1e3]\n' "$head_ok" > data/expseed.yaml
bad expseed "'1e3' is not an integer"
printf '%s\nobservers: [super_twisting]\nseeds: [4294967296]\n' "$head_ok" > data/bigseed.yaml
bad bigseed "seeds are whole numbers in \[0, 2^32): 4294967296 is not"
printf '%s\nobservers: [super_twisting]\nobservers: [momentum]\n' "$head_ok" > data/dupkey.yaml
bad dupkey "duplicate key"
printf '%s\nobservers: [super_twisting]\n' "${head_ok/tuning_small.yaml/nothere.yaml}" > data/noset.yaml
bad noset "noset.yaml:3: field 'tuning_sets': data/nothere.yaml: no such file"
printf '%s\nobservers: [super_twisting]\ntune: {max_evalz: 3}\n' "$head_ok" > data/badkey.yaml
bad badkey "max_evalz"
printf '%s\nobservers: [super_twisting]\ntune: {global: GN_NOPE}\n' "$head_ok" > data/badalgo.yaml
bad badalgo "badalgo.yaml: field 'tune.global': unknown NLopt algorithm 'GN_NOPE'"
printf '%s\nobservers: [super_twisting]\ntune: {filter_stages: 3}\n' "$head_ok" > data/badstages.yaml
bad badstages "filter_stages"
printf '%s\nobservers: [super_twisting]\ntune: {also_local: true, global: none}\n' "$head_ok" > data/badlocal.yaml
bad badlocal "field 'tune.also_local': runs the local algorithm alone"
printf 'format: hosmo-campaign/1\nmodels: [missing.yaml]\ntuning_sets: [tuning_small.yaml]\nobservers: [momentum]\n' > data/nomodel.yaml
bad nomodel "missing.yaml"
# --model replaces the file's models, which then need not exist (scripts/run.sh
# OUT with OUT other than out/ once failed here: the bundled example names
# ../../out/identification/comau_model.yaml).
printf 'format: hosmo-campaign/1\nmodels: [missing.yaml]\ntuning_sets: [tuning_small.yaml]\nobservers: [momentum]\ntune: {max_evals: 0}\n' > data/othermodel.yaml
"$hosmo" campaign -q data/othermodel.yaml --model data/model.yaml --out out_othermodel \
  || fail "--model did not replace a campaign's missing model file"
ls -d out_othermodel/items/000-model-momentum-* > /dev/null || fail "the item is not of --model's model: $(ls out_othermodel/items)"
printf '%s\nobservers: []\n' "$head_ok" > data/noobserver.yaml
bad noobserver "at least one"
echo "campaign.sh: malformed campaign files are refused (exit 2, nothing written)"
# The output folder may not hold an input.
set +e
"$hosmo" campaign data/campaign_small.yaml --out data 2> inside.err
rc=$?
set -e
[ $rc = 2 ] || fail "an output folder holding the inputs was accepted"
echo "campaign.sh: all checks passed"
