#!/usr/bin/env bash
# Installs the Debian 12 packages arbormesh needs to build, test and benchmark.
# Idempotent: when everything is present it does nothing (no apt-get update).
# Usage: scripts/install-deps.sh [--fuzz]
set -euo pipefail

packages=(
  # toolchain
  g++ make cmake pkg-config ca-certificates
  # libraries (DESIGN.md §5)
  libeigen3-dev libinsighttoolkit5-dev libvtk9-dev libtet1.5-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  # ITK's CMake package refers to these; listed so a --no-install-recommends machine has them
  libgdcm-dev libfftw3-dev uuid-dev
  # tests and benchmarks; clang-format checks the sources' format (scripts/check-format.sh)
  libgtest-dev libgmock-dev libbenchmark-dev clang-format
  # offscreen rendering of surfaces for inspection (scripts/render.sh) and report.html
  xvfb xauth
  # cohorts: workflows/snakemake (Snakemake 7) and the single-node Slurm that
  # scripts/test-slurm.sh starts in a temporary folder (no system service is used)
  snakemake slurm-wlm munge
  # solver tools, used by the tests only (tests/volume/solver_tools_test.cpp): OpenFOAM's
  # checkMesh and gmshToFoam (Debian's openfoam needs WM_PROJECT_DIR=/usr/share/openfoam,
  # which the tests set), Gmsh and its Python module (libgmsh-dev brings libgmsh.so, which
  # python3-gmsh loads), dolfinx reading mesh.msh through gmshio (run with /usr/bin/python3)
  openfoam gmsh python3-gmsh libgmsh-dev python3-dolfinx
)
# Optional group, with --fuzz (scripts/fuzz.sh): clang 14 with libFuzzer and the sanitizer
# runtimes, and llvm-symbolizer for readable stacks. (The sanitizer run of the test suite
# in scripts/test.sh uses GCC and needs nothing more.)
fuzz_packages=(clang libclang-rt-14-dev llvm-14)
for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=("${fuzz_packages[@]}") ;;
    *) echo "install-deps: unknown option $arg (only --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
