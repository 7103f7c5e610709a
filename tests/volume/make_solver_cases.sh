#!/usr/bin/env bash
# CTest fixture of the solver-tool tests (solver_tools_test.cpp): meshes two cases once,
# with the product's own commands and defaults:
#   OUT/demo   `arbormesh demo` (9 outlets; vtu, msh, simvascular, openfoam)
#   OUT/p108   a lung-like phantom with 108 outlets through `arbormesh run` (vtu, msh, openfoam)
# Usage: make_solver_cases.sh ARBORMESH OUT
set -euo pipefail
exe=$1
out=$2
rm -rf "$out"
mkdir -p "$out"
"$exe" demo "$out/demo"
"$exe" phantom -o "$out/p108.nii.gz" --seed 2 --generations 12 --root-radius 2.9 --min-radius 0.5 \
  --asymmetry 0.3 --spacing 0.2
cat > "$out/p108.yaml" <<YAML
input: p108.nii.gz
output_dir: p108
segmentation: {lower: 200}
volume: {formats: [vtu, msh, openfoam]}
YAML
"$exe" run "$out/p108.yaml"
