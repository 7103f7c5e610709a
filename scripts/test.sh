#!/usr/bin/env bash
# README command 2: set up, build, and run the whole CTest suite; then the sanitizer run.
#   1. Release build in build/, every test.
#   2. AddressSanitizer + UndefinedBehaviorSanitizer build (GCC) in build-asan/, every test
#      except those labelled "slow" (tests/slow_tests.cmake), which phase 1 ran already.
# ARBOR_SANITIZE_SUITE=0 skips phase 2. A test that runs longer than 25 minutes fails
# (a hang costs one test, not the whole run).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j "$jobs" --timeout 1500

if [[ "${ARBOR_SANITIZE_SUITE:-1}" != 0 ]]; then
  echo "test.sh: sanitizer build (address,undefined) in build-asan/"
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B build-asan "${launcher[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
    -DARBOR_SANITIZE=address,undefined -DARBOR_BUILD_BENCH=OFF -DARBOR_BUILD_TOOLS=OFF >/dev/null
  cmake --build build-asan -j "$jobs"
  # Leaks, invalid accesses and undefined behaviour fail the test that hits them.
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1:${ASAN_OPTIONS:-}"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}"
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE slow --timeout 1500
fi
