#!/usr/bin/env bash
# Quick start, the main job: installs what is missing, builds, and opens the teaching program on
# the simulated head with the default scene (built-in objects on a table; no downloaded data).
#   scripts/run.sh [saccade gui options...]      e.g. --scene assets/scenes/ycb_five.json
# Without an X display it says so; `saccade render` and the other commands run headless (under
# xvfb-run for the ones that render).
set -euo pipefail
SACCADE_ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$SACCADE_ROOT/scripts/common.sh"

"$SACCADE_ROOT/packaging/install-deps.sh"
mkdir -p "$SACCADE_ROOT/build"
saccade_build "$SACCADE_ROOT/build/release"
if [[ -z "${DISPLAY:-}" ]]; then
  echo "run.sh: no X display for the window (DISPLAY is not set). On a headless machine:" >&2
  echo "  xvfb-run -a -s \"-screen 0 1280x800x24\" $SACCADE_ROOT/build/release/app/saccade render --out out/demo" >&2
  exit 1
fi
exec "$SACCADE_ROOT/build/release/app/saccade" gui "$@"
