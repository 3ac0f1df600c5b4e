#!/usr/bin/env bash
# GUI test: starts the real program under its own Xvfb (1280x800) and drives it with real X input
# events (xdotool): chooses an object by clicking its hypothesis in the peripheral view, learns it
# through 3 moves ("Move it for me"), names and saves it by typing, then starts a new session and
# recognises it after a move. Checks the program's status file, the screenshots (the selection
# ring, the confirmed features drawn in the foveal view) and the saved database (saccade db list).
# A second object is learned the same way, so that the recognition must tell the two apart.
# The sessions are recorded (--record); the first one, replayed headlessly, must learn the same.
#   gui_learn_test.sh SACCADE OUTDIR [SCREENSHOT_DIR]
set -euo pipefail
saccade="$1"
out="$2"
shots="${3:-}"
source "$(dirname "$0")/gui_lib.sh"
gui_own_display "$0" "$@"
gui_fresh_dir "$out"
db="$out/objects.db"

gui_start "$out" --db "$db" --pushes 3 --seed 1 --record "$out/rec"
wait_for 's["step"] == "hypotheses" and not s["busy"] and len(s["hypotheses"]) > 0' 60
screenshot "$out/1_hypotheses.png"

# Choose hypothesis 0 with a click on it in peripheral_left.
x=$(q 's["hypotheses"][0]["x"]')
y=$(q 's["hypotheses"][0]["y"]')
id=$(q 's["hypotheses"][0]["id"]')
click_at "$x" "$y"
wait_for "s['selected'] == $id" 10
screenshot "$out/2_selected.png"
# The white selection ring around it (radius 16 px).
ring=$(count_colour "$out/2_selected.png" $((${x%.*} - 20)) $((${y%.*} - 20)) $((${x%.*} + 20)) $((${y%.*} + 20)) 255 255 255)
(( ring >= 30 )) || fail "no selection ring around hypothesis $id in the screenshot ($ring white pixels)"

# Look at it, then three moves made by the simulated teacher.
key l
for move in 1 2 3; do
  wait_for "s['waiting_for_teacher'] and s['moves'] == $((move - 1))" 60
  [[ $move == 1 ]] && screenshot "$out/3_prompt.png"
  [[ "$(q 's["prompt"]')" == *"move the object"* ]] || fail "the prompt does not ask for a move: $(q 's["prompt"]')"
  key m
  wait_for "s['moves'] >= $move" 60
done
wait_for 's["step"] == "done" and not s["busy"]' 60
validated=$(q 's["validated_moves"]')
(( validated >= 2 )) || fail "only $validated of 3 moves were validated"
screenshot "$out/4_learned.png"
# The confirmed features drawn in green on foveal_left.
green=$(colour_in_widget "$out/4_learned.png" view_foveal_left 0 220 0)
(( green >= 100 )) || fail "the confirmed features are not drawn in foveal_left ($green green pixels)"

# The session was recorded: replayed headlessly, it learns the same.
accumulated=$(q '" ".join(str(n) for n in s["accumulated"])')
"$saccade" replay "$out/rec/session-001" --out "$out/replay1" >"$out/replay1.txt" 2>&1 ||
  fail "the recorded session does not replay: $(tail -3 "$out/replay1.txt")"
read -r p r f <<<"$accumulated"
grep -q "^learned in $validated of 3 moves: $p peripheral, $r foveal RBMF, $f foveal SFF features" "$out/replay1.txt" ||
  fail "the replay learned otherwise than the window ($validated validated; $accumulated): $(tail -1 "$out/replay1.txt")"

# Name it and save it.
save_as "green tea box" enter
screenshot "$out/5_saved.png"
python3 - "$saccade" "$db" <<'PY' || fail "the database does not hold the object"
import json, subprocess, sys
listing = json.loads(subprocess.run([sys.argv[1], "db", "list", "--db", sys.argv[2], "--json"], check=True,
                                    capture_output=True, text=True).stdout)
objects = {o["name"]: o for o in listing["objects"]}
assert "green tea box" in objects, objects
assert objects["green tea box"]["views"] > 0 and objects["green tea box"]["features"] > 0, objects
PY

# Pick the hypothesis whose centroid is nearest the world point ($1, $2) on the table, click it
# and look at it (L).
look_near() {
  local pick
  pick=$(q "min(s['hypotheses'], key=lambda h: (h['world'][0] - $1) ** 2 + (h['world'][1] - $2) ** 2)")
  local px py pid
  px=$(python3 -c "import json,sys; print(json.loads(sys.argv[1])['x'])" "$pick")
  py=$(python3 -c "import json,sys; print(json.loads(sys.argv[1])['y'])" "$pick")
  pid=$(python3 -c "import json,sys; print(json.loads(sys.argv[1])['id'])" "$pick")
  click_at "$px" "$py"
  wait_for "s['selected'] == $pid" 10
  key l
}

# A second object, the soup can (at 0.80, 0.06 in the scene file), learned the same way.
key n
wait_for 's["step"] == "hypotheses" and not s["busy"] and len(s["hypotheses"]) > 0' 60
look_near 0.80 0.06
# The 3-D view open while the soup can is learned: VTK renders it on the UI thread while the
# simulator renders on the worker.
click_widget tab_3d
wait_for "'scene_view' in s['widgets']" 20
for move in 1 2 3; do
  wait_for "s['waiting_for_teacher'] and s['moves'] == $((move - 1))" 60
  key m
  wait_for "s['moves'] >= $move" 60
done
wait_for 's["step"] == "done" and not s["busy"]' 60
sleep 0.3
screenshot "$out/8_3d_view.png"
(( $(q 's["validated_moves"]') >= 2 )) || fail "only $(q 's["validated_moves"]') of 3 moves of the soup can were validated"
# The confirmed features (green) in the 3-D view.
green=$(colour_in_widget "$out/8_3d_view.png" scene_view 0 220 0)
(( green >= 20 )) || fail "no confirmed features in the 3-D view ($green green pixels)"
# While learning it, the session recognised it as the tea box or as unknown: it was not known yet.
save_as "soup can"
read -r tx ty < <(q 's["target"]' | tr -d '[],' | awk '{print $1, $2}')

# A new session: the object the head looks at (the soup can, where the teacher left it) is
# recognised after a move, among the two.
key n
wait_for 's["step"] == "hypotheses" and not s["busy"] and len(s["hypotheses"]) > 0' 60
look_near "$tx" "$ty"
wait_for "s['waiting_for_teacher']" 60
key m
wait_for 's["moves"] == 1 and s["step"] in ("ready", "done") and "foveal_rbmf" in s["recognition"]' 60
screenshot "$out/6_recognised.png"
for r in foveal_rbmf foveal_sff; do
  answer=$(q "s['recognition']['$r']['answer']")
  [[ "$answer" == "soup can" ]] || fail "after the move the object was recognised ($r) as '$answer', not the soup can"
done
key Escape
wait_for 'not s["busy"] and s["step"] == "failed"' 30
# The stopped session keeps its validated move: stored as more views of the soup can, a second
# session of it (which the re-check below needs).
save_as "soup can"
# The operator's view of the database: the soup can's views with their thumbnails and hue
# histograms.
click_widget tab_database
click_widget "object soup can"
wait_for 's["inspected_views"] > 0 and not s["busy"]' 20
sleep 0.3
screenshot "$out/7_database.png"
# Re-check the database's recognition: every view of one move against the other sessions'.
click_widget tab_recheck
click_widget recheck
wait_for '"foveal_rbmf" in s["recheck"] and not s["busy"]' 30
sleep 0.3
screenshot "$out/9_recheck.png"
# The soup can's 8 foveal views of one move are checked: of its 3 + 1 moves (two sessions), each
# move's confirmed features and the part of its segment that moved; the tea box has one session
# and cannot be. The window shows what `saccade db recheck` computes.
(( $(q 's["recheck"]["foveal_rbmf"][1]') == 8 )) || fail "re-check: $(q 's["recheck"]["foveal_rbmf"][1]') foveal RBMF views checked, not 8"
python3 - "$saccade" "$db" "$(q 's["recheck"]')" <<'PY' || fail "the window's re-check differs from saccade db recheck"
import json, subprocess, sys
cli = json.loads(subprocess.run([sys.argv[1], "db", "recheck", "--db", sys.argv[2], "--json"], check=True,
                                capture_output=True, text=True).stdout)
gui = json.loads(sys.argv[3])
assert {m["representation"]: [m["correct"], m["queries"]] for m in cli} == gui, (cli, gui)
PY
python3 - "$saccade" "$db" <<'PY' || fail "the database does not hold both objects"
import json, subprocess, sys
listing = json.loads(subprocess.run([sys.argv[1], "db", "list", "--db", sys.argv[2], "--json"], check=True,
                                    capture_output=True, text=True).stdout)
names = sorted(o["name"] for o in listing["objects"])
assert names == ["green tea box", "soup can"], names
PY

# A window that waits draws about once a second (ui/frame_pacer.h), so the engine's worker has the
# cores the teacher waits on; drawing 60 frames a second, it took half a core (llvmpipe).
cpu_before=$(cpu_seconds)
sleep 4
cpu_after=$(cpu_seconds)
python3 - "$cpu_before" "$cpu_after" <<'PY' || fail "the waiting window keeps the CPU busy"
import sys
share = (float(sys.argv[2]) - float(sys.argv[1])) / 4
print(f"the waiting window used {100 * share:.0f} % of a core")
assert share <= 0.15, share
PY

frames=$(q 's["frames"]')
gui_quit
grep -q "frame time while the engine worked" "$gui_log" || fail "no frame times printed"
echo "frame times: $frames"
grep "frame time" "$gui_log"
if [[ -n "$shots" ]]; then
  mkdir -p "$shots"
  cp "$out"/[1-9]_*.png "$shots"/
fi
echo "PASS: learned, named, saved and recognised through the window"
