#!/usr/bin/env bash
# Quick start, the main job: installs what is missing, builds, and renders the default demo scene
# (built-in objects on a table) from the simulated head's four cameras, with ground truth.
#   scripts/run.sh [OUTPUT_DIR]      (default: out/demo)
set -euo pipefail
SACCADE_ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$SACCADE_ROOT/scripts/common.sh"
out="${1:-$SACCADE_ROOT/out/demo}"

"$SACCADE_ROOT/packaging/install-deps.sh"
mkdir -p "$SACCADE_ROOT/build"
saccade_build "$SACCADE_ROOT/build/release"
with_display "$SACCADE_ROOT/build/release/app/saccade" render --scene "$SACCADE_ROOT/assets/scenes/default.json" --out "$out"
echo "open $out/peripheral_left.png and $out/foveal_left.png to see what the head sees"
