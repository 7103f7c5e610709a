#!/usr/bin/env bash
# Renders a surface to a PNG (coloured by CellEntityIds) offscreen:
#   scripts/render.sh SURFACE.vtp OUT.png [azimuth elevation]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
exec xvfb-run -a "$here/build/tools/render_surface" "$@"
