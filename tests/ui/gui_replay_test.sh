#!/usr/bin/env bash
# GUI test of a recorded session: `saccade learn --record` records one on the simulator; the window
# opened on the recording (--replay) replays it by real key events (L, then M for each recorded
# move) and must end where the command line did: the same moves validated and the same number of
# accumulated features per representation. "I moved it" is not offered (nobody can move a
# recording's objects). Then the same recording with a camera that gave no frame right after the
# first move: the window shows the session paused with the camera's error in red; "Try again now"
# goes on (the controller's own tries are set 60 s apart here) to the same result.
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

# A camera that stopped once: a failed grab before the grab that follows the first move.
cp -r "$out/recording" "$out/paused"
python3 - "$out/paused/events.jsonl" <<'PY'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
first_move = next(i for i, l in enumerate(lines) if json.loads(l)["event"] == "teacher")
lines.insert(first_move + 1, json.dumps({"event": "grab", "ok": False,
                                         "error": "/dev/video2: gave no frame (unplugged or stalled)"}))
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
PY
gui_start "$out" --replay "$out/paused" --db "$out/objects.db" --resume-every 60
wait_for 's["step"] == "hypotheses" and not s["busy"]' 60
key l
wait_for "s['waiting_for_teacher'] and s['moves'] == 0" 60
key m
wait_for 's["step"] == "paused"' 30
screenshot "$out/paused.png"
[[ "$(q 's["session_error"]')" == *"/dev/video2: gave no frame"* ]] || fail "the pause does not name the camera"
n=$(colour_in_widget "$out/paused.png" error 255 110 110)
(( n >= 20 )) || fail "the pause is not shown in red ($n red pixels)"
click_widget resume
wait_for 's["step"] != "paused"' 30
wait_for "s['waiting_for_teacher'] and s['moves'] == 1" 60
key m
wait_for 's["step"] == "done" and not s["busy"]' 60
got2="$(q 's["validated_moves"]') $(q 's["accumulated"][0]') $(q 's["accumulated"][1]') $(q 's["accumulated"][2]')"
[[ "$got2" == "$got" ]] || fail "after the pause the replay ended with $got2, without it with $got"
grep -q "\[paused\]" "$gui_log" || fail "the pause is not in the log"
gui_quit
echo "PASS: the window replayed the recording to the command line's result ($got), and through a camera's pause"

