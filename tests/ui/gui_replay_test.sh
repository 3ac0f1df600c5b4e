#!/usr/bin/env bash
# GUI test of a recorded session: `saccade learn --record` records one on the simulator; the window
# opened on the recording (--replay) replays it by real key events (L, then M for each recorded
# move) and must end where the command line did: the same moves validated and the same number of
# accumulated features per representation. "I moved it" is not offered (nobody can move a
# recording's objects).
#   gui_replay_test.sh SACCADE SOURCE_DIR OUTDIR
set -euo pipefail
saccade="$1"
src="$2"
out="$3"
source "$(dirname "$0")/gui_lib.sh"
gui_own_display "$0" "$@"
gui_fresh_dir "$out"

"$saccade" learn --scene "$src/assets/scenes/default.json" --object tea --pushes 2 --seed 4 \
  --record "$out/recording" --out "$out/cli" >"$out/cli.log"
read -r validated rep per rbmf sff < <(python3 - "$out/cli/learned.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
last = d["moves"][-1]["accumulated"]
print(d["validated_moves"], "x", last["peripheral"], last["foveal_rbmf"], last["foveal_sff"])
PY
)

gui_start "$out" --replay "$out/recording" --db "$out/objects.db"
wait_for 's["step"] == "hypotheses" and not s["busy"]' 60
key l
for move in 1 2; do
  wait_for "s['waiting_for_teacher'] and s['moves'] == $((move - 1))" 60
  [[ -z "$(q 's["widgets"].get("moved", "")')" ]] || fail "\"I moved it\" is offered for a recording"
  key m
  wait_for "s['moves'] >= $move" 60
done
wait_for 's["step"] == "done" and not s["busy"]' 60
screenshot "$out/replayed.png"
got="$(q 's["validated_moves"]') $(q 's["accumulated"][0]') $(q 's["accumulated"][1]') $(q 's["accumulated"][2]')"
[[ "$got" == "$validated $per $rbmf $sff" ]] ||
  fail "the window's replay ended with (validated, peripheral, RBMF, SFF) = $got, the command line's with $validated $per $rbmf $sff"
gui_quit
echo "PASS: the window replayed the recording to the command line's result ($got)"
