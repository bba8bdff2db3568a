#!/usr/bin/env bash
# The layering check must fail when core includes a header of a layer above
# it: a copy of the sources with one forbidden include added.
set -euo pipefail
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp -r "$src/include" "$src/src" "$tmp/"
sed -i '0,/#include/s//#include "hosmo\/io\/csv.hpp"\n#include/' "$tmp/src/core/diagnoser.cpp"
if bash "$src/scripts/check-layers.sh" "$tmp" 2> "$tmp/err"; then
  echo "layers_selftest: the check passed a core file that includes hosmo/io/csv.hpp" >&2
  exit 1
fi
grep -q "src/core/diagnoser.cpp: layer 'core' may not include 'hosmo/io/csv.hpp'" "$tmp/err"
echo "layers_selftest: the check rejects a forbidden include"
