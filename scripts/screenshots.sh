#!/usr/bin/env bash
# The screenshots of the teaching program in the README and docs/guide.md: builds, then drives the
# real window under Xvfb (tests/ui/gui_learn_test.sh: choose an object, learn it through 3 moves,
# name it, learn a second, recognise it after a move, browse the database; tests/ui/gui_hand_test.sh:
# move an object by hand in the Table tab) and writes the main views to docs/screenshots/.
#   scripts/screenshots.sh [OUTPUT_DIR]      (default: docs/screenshots)
set -euo pipefail
SACCADE_ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$SACCADE_ROOT/scripts/common.sh"
out="${1:-$SACCADE_ROOT/docs/screenshots}"
"$SACCADE_ROOT/packaging/install-deps.sh"
mkdir -p "$SACCADE_ROOT/build"
saccade_build "$SACCADE_ROOT/build/release"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bash "$SACCADE_ROOT/tests/ui/gui_learn_test.sh" "$SACCADE_ROOT/build/release/app/saccade" "$work/run" "$work/shots"
mkdir -p "$out"
for pair in 2_selected:hypotheses 4_learned:learned 6_recognised:recognised 7_database:database 8_3d_view:3d_view \
  9_recheck:recheck; do
  convert "$work/shots/${pair%%:*}.png" -resize 1024x -quality 88 "$out/${pair##*:}.jpg"
done
bash "$SACCADE_ROOT/tests/ui/gui_hand_test.sh" "$SACCADE_ROOT/build/release/app/saccade" "$SACCADE_ROOT" "$work/hand"
convert "$work/hand/2_contact.png" -resize 1024x -quality 88 "$out/table.jpg"
echo "screenshots written to $out"
ls -l "$out"
