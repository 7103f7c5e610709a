#!/usr/bin/env bash
# Builds and runs arbormesh's benchmarks; writes the tables to out/bench/*.txt.
#
# Usage: scripts/bench.sh [--build DIR] [--cache DIR] [--runs N] [--cap-seconds S]
#                         [--sizes 100k,250k,250k-raw,500k,1M,2M] [--skip-skeleton] [--skip-image]
#                         [--skip-commands]
#   --build DIR       CMake build folder (default build/, as scripts/build.sh; configured
#                     Release here if it does not exist yet)
#   --cache DIR       where the phantom surfaces are cached as .vtp (default /tmp/arbormesh-bench;
#                     generated on the first run, reused afterwards)
#   --runs N          runs per measurement, the median is reported (default 5)
#   --cap-seconds S   time cap per surface for the CGAL skeleton comparison (default 600)
#   --sizes LIST      which surfaces (default all)
#   --skip-commands   do not time the commands as the user runs them (command_bench: outlets on
#                     the 100k, 1M and 3M trees, surface on 256^3 and 512^3 masks, volume at 100k)
# Outputs: out/bench/outlets.txt (+ outlets.json), out/bench/skeleton.txt, out/bench/image.txt,
# out/bench/commands.txt (+ commands.json),
# out/bench/machine.txt (nproc, CPU, load before and after). The machine may be shared:
# the programs run under `nice`, one at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build cache=/tmp/arbormesh-bench runs=5 cap=600 sizes="" skel=1 image=1 commands=1
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --cache) cache=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --cap-seconds) cap=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --skip-skeleton) skel=0; shift ;;
    --skip-image) image=0; shift ;;
    --skip-commands) commands=0; shift ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "bench.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" --target outlets_bench skeleton_bench image_bench command_bench
out=out/bench
mkdir -p "$out"
size_arg=()
[ -n "$sizes" ] && size_arg=(--sizes "$sizes")
{
  echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "nproc: $(nproc)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
  echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
} > "$out/machine.txt"
nice "$build/bench/outlets_bench" --cache "$cache" --runs "$runs" --results "$out/outlets.json" \
  "${size_arg[@]}" | tee "$out/outlets.txt"
if [ "$skel" = 1 ]; then
  nice "$build/bench/skeleton_bench" --cache "$cache" --cap-seconds "$cap" \
    --results "$out/outlets.json" "${size_arg[@]}" | tee "$out/skeleton.txt"
fi
if [ "$image" = 1 ]; then
  nice "$build/bench/image_bench" --runs "$runs" | tee "$out/image.txt"
fi
if [ "$commands" = 1 ]; then
  nice "$build/bench/command_bench" --cache "$cache" --runs "$runs" --results "$out/commands.json" \
    | tee "$out/commands.txt"
fi
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"
cat "$out/machine.txt"
