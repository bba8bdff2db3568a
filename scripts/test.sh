#!/usr/bin/env bash
# Builds hosmo and runs the whole test suite: a Release build, then the same
# tests under AddressSanitizer + UndefinedBehaviorSanitizer.  Installs the
# Debian packages it needs when they are missing.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

cmake --preset release -DHOSMO_BUILD_TESTS=ON -DHOSMO_BUILD_BENCHMARKS=ON >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release -j "$jobs"

if [ "${HOSMO_SKIP_SANITIZE:-0}" != "1" ]; then
  cmake --preset sanitize >/dev/null
  cmake --build --preset sanitize -j "$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --preset sanitize -j "$jobs"
fi
