#!/usr/bin/env bash
# Fuzzing: scripts/fuzz.sh SECONDS [TARGET...]
# Builds the libFuzzer targets of tests/fuzz/ with clang (AddressSanitizer, leak checks and
# UndefinedBehaviorSanitizer that aborts) into build-fuzz/, then runs each target for
# SECONDS on its checked-in seed corpus (tests/fuzz/corpus/<target>/, read only) plus a
# working corpus in build-fuzz/corpus/<target>/. Prints one "Done N runs" line per target.
# Exit 0 only when no target crashed, leaked, hit undefined behaviour or timed out; the
# inputs that did are saved as build-fuzz/artifacts/<target>-crash-* (or -leak-, -timeout-,
# -oom-), the full logs in build-fuzz/logs/<target>.log.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ $# -lt 1 || ! "$1" =~ ^[0-9]+$ ]]; then
  echo "usage: scripts/fuzz.sh SECONDS [TARGET...]" >&2
  exit 2
fi
seconds=$1
shift
all_targets=(fuzz_stl fuzz_vtp fuzz_vtk fuzz_obj fuzz_ply fuzz_nii fuzz_nrrd fuzz_mha fuzz_workflow fuzz_outlets)
[[ $# -gt 0 ]] && targets=("$@") || targets=("${all_targets[@]}")

scripts/install-deps.sh --fuzz
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DARBOR_FUZZ=ON -DARBOR_BUILD_TESTS=OFF -DARBOR_BUILD_BENCH=OFF -DARBOR_BUILD_TOOLS=OFF "${launcher[@]}" >/dev/null
cmake --build build-fuzz -j "$jobs" --target "${targets[@]}" >/dev/null

mkdir -p build-fuzz/logs build-fuzz/artifacts
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:symbolize=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
# Leaks inside ITK's NrrdIO and MetaIO on their error paths are not ours (tests/lsan.supp).
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}"
failed=()
for t in "${targets[@]}"; do
  seeds=tests/fuzz/corpus/$t
  work=build-fuzz/corpus/$t
  log=build-fuzz/logs/$t.log
  mkdir -p "$work"
  [[ -d "$seeds" ]] || { echo "fuzz.sh: no seed corpus $seeds" >&2; exit 2; }
  # Inputs saved by an earlier run are kept aside, so that those in artifacts/ are this run's.
  mkdir -p build-fuzz/artifacts-earlier
  for f in build-fuzz/artifacts/"$t"-*; do [[ -e "$f" ]] && mv "$f" build-fuzz/artifacts-earlier/; done
  status=0
  build-fuzz/fuzz/"$t" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2560 -print_final_stats=1 \
    -artifact_prefix="build-fuzz/artifacts/$t-" "$work" "$seeds" >"$log" 2>&1 || status=$?
  done_line=$(grep -E '^Done [0-9]+ runs in [0-9]+ second' "$log" | tail -1 || true)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  units=$(ls "$work" | wc -l)
  if [[ $status -eq 0 && -n "$done_line" ]]; then
    # A third-party reader that crashes runs in a child process (core/isolate.h): libFuzzer's
    # crash handler in that child still saves the input, although the target handled it.
    mkdir -p build-fuzz/contained
    contained=0
    for f in build-fuzz/artifacts/"$t"-*; do
      [[ -e "$f" ]] || continue
      mv "$f" build-fuzz/contained/ && contained=$((contained + 1))
    done
    note=""
    [[ $contained -gt 0 ]] && note=", $contained reader crashes contained in the child process (build-fuzz/contained/)"
    echo "$t: $done_line (${eps:-?} exec/s, working corpus $units inputs$note)"
  else
    artifact=$(grep -oE "build-fuzz/artifacts/$t-[a-z-]+[0-9a-f]*" "$log" | tail -1 || true)
    reason=$(grep -m1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|fuzz finding:' "$log" || true)
    echo "$t: FAILED (exit $status): ${reason:-see $log}; input ${artifact:-none saved}; log $log"
    failed+=("$t")
  fi
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz.sh: ${#failed[@]} of ${#targets[@]} targets failed: ${failed[*]}"
  exit 1
fi
echo "fuzz.sh: all ${#targets[@]} targets ran ${seconds} s each without a crash, leak, UB or timeout"
