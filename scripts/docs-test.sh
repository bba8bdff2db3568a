#!/usr/bin/env bash
# Runs the documentation as a new user would (tracker #16): every fenced
# ```sh block of README.md and docs/tutorial.md, in order, in a fresh clone
# of this repository, and fails on the first command that fails.
#
# - Each block runs in its own `bash -e -o pipefail`, from the clone's root,
#   after the `alias` lines of the blocks before it (the tutorial's
#   `alias hosmo=...` carries over, as in the user's shell).
# - The build is the one given (default build/release/hosmo): the clone gets
#   a link to it, and lines that build (`scripts/run.sh`, `cmake --preset`,
#   `cmake --build --preset`) are not run again.
# - A block right after a line `<!-- docs-test: skip (why) -->` is not run;
#   the reason is printed.
# - Where a block shows output (`# ...` lines after a command), its shape is
#   checked: each shown line must match the start of some output line token
#   by token, with every number standing for any number. Shown lines that
#   hold "..." or "…", or that start with a space (a wrapped line), are not
#   checked, and a trailing "(remark)" is dropped.
# Usage: scripts/docs-test.sh [path/to/hosmo]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
hosmo=$(realpath "${1:-$repo/build/release/hosmo}")
[ -x "$hosmo" ] || { echo "docs-test: $hosmo is not an executable: build first" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
git clone -q "$repo" "$tmp/clone"
mkdir -p "$tmp/clone/build/release"
ln -s "$hosmo" "$tmp/clone/build/release/hosmo"

# The numbers of a line replaced by N, its trailing "(remark)" dropped, its
# blanks squeezed: the line's shape.
shape() {
  sed -E 's/[[:space:]]+\([^()]*\)[[:space:]]*$//; s/-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?/N/g; s/[[:space:]]+/ /g; s/^ //; s/ $//'
}

failures=0
for doc in README.md docs/tutorial.md; do
  # Split the document into blocks: block_K.sh (commands), block_K.out
  # (shown output), block_K.where (line number), block_K.skip (reason).
  rm -f "$tmp"/block_*
  awk -v dir="$tmp" '
    /^<!-- docs-test: skip/ { reason = $0; sub(/^<!-- docs-test: skip */, "", reason); sub(/ *-->.*$/, "", reason); pending = 1; next }
    !inblock && /^```sh[[:space:]]*$/ {
      inblock = 1; k++; seen_cmd = 0
      printf "%d\n", NR > (dir "/block_" k ".where")
      if (pending) { print reason > (dir "/block_" k ".skip"); pending = 0 }
      printf "" > (dir "/block_" k ".sh"); printf "" > (dir "/block_" k ".out")
      next
    }
    inblock && /^```[[:space:]]*$/ { inblock = 0; next }
    inblock {
      if ($0 ~ /^# / && seen_cmd) { line = $0; sub(/^# /, "", line); print line >> (dir "/block_" k ".out") }
      else if ($0 !~ /^#/) { print $0 >> (dir "/block_" k ".sh"); if ($0 !~ /^[[:space:]]*$/) seen_cmd = 1 }
      next
    }
    { pending = pending && /^[[:space:]]*$/ }
  ' "$repo/$doc"
  prelude="$tmp/prelude.sh"
  : > "$prelude"
  k=1
  while [ -f "$tmp/block_$k.sh" ]; do
    where="$doc:$(cat "$tmp/block_$k.where")"
    if [ -f "$tmp/block_$k.skip" ]; then
      echo "docs-test: $where: skipped: $(cat "$tmp/block_$k.skip")"
      k=$((k + 1))
      continue
    fi
    # Building is done already: those lines become no-ops.
    sed -E 's@^(scripts/run\.sh|cmake --preset [a-z]+( &&.*)?|cmake --build --preset [a-z]+)([[:space:]].*)?$@: "(docs-test: already built)"@' \
      "$tmp/block_$k.sh" > "$tmp/run_$k.sh"
    start=$(date +%s)
    if ! (cd "$tmp/clone" && bash -e -o pipefail -O expand_aliases -c "$(cat "$prelude" "$tmp/run_$k.sh")") \
      > "$tmp/actual_$k.txt" 2>&1; then
      echo "docs-test: $where: a command failed; its block and output:" >&2
      sed 's/^/  | /' "$tmp/block_$k.sh" >&2
      tail -20 "$tmp/actual_$k.txt" | sed 's/^/  > /' >&2
      failures=$((failures + 1))
      break
    fi
    grep -E '^[[:space:]]*alias ' "$tmp/block_$k.sh" >> "$prelude" || true
    # The shown output's shape.
    shape < "$tmp/actual_$k.txt" > "$tmp/actual_shape_$k.txt"
    while IFS= read -r shown; do
      case "$shown" in *...* | *…* | " "*) continue ;; esac
      want=$(printf '%s\n' "$shown" | shape)
      [ -n "$want" ] || continue
      if ! grep -qF -- "$want" "$tmp/actual_shape_$k.txt" ||
        ! awk -v w="$want" 'index($0, w) == 1 { found = 1 } END { exit !found }' "$tmp/actual_shape_$k.txt"; then
        echo "docs-test: $where: the shown output line" >&2
        echo "  # $shown" >&2
        echo "  has no line of that shape in the output:" >&2
        head -30 "$tmp/actual_$k.txt" | sed 's/^/  > /' >&2
        failures=$((failures + 1))
      fi
    done < "$tmp/block_$k.out"
    echo "docs-test: $where: ok ($(($(date +%s) - start)) s)"
    k=$((k + 1))
  done
done
if [ "$failures" -gt 0 ]; then
  echo "docs-test: $failures failure(s)" >&2
  exit 1
fi
echo "docs-test: every block of README.md and docs/tutorial.md ran as written"
