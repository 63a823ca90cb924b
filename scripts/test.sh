#!/usr/bin/env bash
# Installs what the tests need, builds (Release, viewer included) and runs every test with ctest.
# Usage: scripts/test.sh [--sanitize]   (--sanitize: AddressSanitizer + UBSan build in build-asan/)
set -euo pipefail
cd "$(dirname "$0")/.."

build=build
flags=(-DCMAKE_BUILD_TYPE=Release -DSPH_BUILD_VIEWER=ON)
if [ "${1:-}" = "--sanitize" ]; then
  build=build-asan
  flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPH_BUILD_VIEWER=ON -DSPH_SANITIZE=ON)
fi

if [ "${SPH_SKIP_INSTALL:-0}" != 1 ]; then bash scripts/setup.sh test; fi
jobs=$(nproc)
# ctest runs $jobs tests at once, each with $(nproc) OpenMP threads: threads that spin at a barrier
# while their partner waits for a core slow the small cases down many times over. Passive waiting
# hands the core over instead.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
cmake -S . -B "$build" "${flags[@]}"
cmake --build "$build" -j"$jobs"
cd "$build"
ctest --output-on-failure --timeout 600 -j"$jobs"
