#!/usr/bin/env bash
# README command 1: set up, build, and run the main job on the built-in phantom.
# Outputs go to out/demo/ (or the folder given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
build/arbormesh demo "${1:-out/demo}"
