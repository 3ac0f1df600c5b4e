#!/usr/bin/env bash
# GUI test of malformed input: the window shows the error (in the status file and in red in the
# screenshot), keeps running, loses nothing, and recovers when given good input. Real X events.
#   - a scene file that does not exist, then the right one opened from the head tab;
#   - a damaged database: refused, not overwritten; saving then says no database is open;
#   - a damaged database opened from the database tab while a good one is open: the good one stays;
#   - a parameter out of range (0 teacher moves): not applied, the next session keeps the old one;
#   - a scene path that does not exist typed while a session runs: the session stays;
#   - a session cancelled while the teacher is asked to move: stopped, and a new one starts;
#   - the arrangement after a move saved as a scene: an unwritable path refused, a good one opens;
#   - a device file whose head controller is not connected: said, and a scene can be opened.
#   gui_faults_test.sh SACCADE SOURCE_DIR OUTDIR
set -euo pipefail
saccade="$1"
src="$2"
out="$3"
source "$(dirname "$0")/gui_lib.sh"
gui_own_display "$0" "$@"
gui_fresh_dir "$out"
scene="$src/assets/scenes/default.json"

red_error_shown() {  # $1: screenshot
  local n
  n=$(colour_in_widget "$1" error 255 110 110)
  (( n >= 20 )) || fail "no red error text in $1 ($n red pixels)"
}

set_field() {  # $1: widget, $2: text
  click_widget "$1"
  key ctrl+a
  key BackSpace
  type_text "$2"
}

# 1. A scene that does not exist.
echo "not a database, and never one" >"$out/damaged.db"
sum_before=$(md5sum <"$out/damaged.db")
gui_start "$out" --scene "$out/no_such_scene.json" --db "$out/damaged.db"
wait_for '"no_such_scene.json" in s["error"] or "damaged.db" in s["error"]' 30
wait_for 'not s["busy"] and "no_such_scene.json" in s["error"]' 30
screenshot "$out/1_bad_scene.png"
red_error_shown "$out/1_bad_scene.png"
[[ "$(q 's["step"]')" == none ]] || fail "a session started without devices"
# ... and 2. the damaged database was refused (its error came first; the log has it).
grep -q "damaged.db" "$gui_log" || fail "the damaged database's error is not in the log"
[[ "$(q 's["database"]')" == "" ]] || fail "a damaged database was opened"
[[ "$(md5sum <"$out/damaged.db")" == "$sum_before" ]] || fail "the damaged database was written to"

# The right scene, opened from the head tab: a session starts.
click_widget tab_head
set_field scene_path "$scene"
click_widget open_scene
wait_for 's["step"] == "hypotheses" and not s["busy"]' 60
[[ "$(q 's["error"]')" == "" ]] || fail "an error after opening the right scene: $(q 's["error"]')"

# Learn with 1 move and try to save: no database is open.
click_widget tab_parameters
set_field pushes 1
click_widget apply_parameters
wait_for 's["parameters_error"] == ""' 10
key n
wait_for 's["step"] == "hypotheses" and not s["busy"] and s["pushes"] == 1' 60
key l
wait_for 's["waiting_for_teacher"]' 60
key m
wait_for 's["step"] == "done" and not s["busy"]' 60
(( $(q 's["validated_moves"]') == 1 )) || fail "the move was not validated"
click_widget name
type_text "tea"
click_widget save
wait_for '"no database is open" in s["error"]' 20
[[ "$(md5sum <"$out/damaged.db")" == "$sum_before" ]] || fail "the damaged database was written to"

# 3. A good database, then the damaged one opened from the database tab: the good one stays open.
click_widget tab_database
set_field database_path "$out/good.db"
click_widget open_database
wait_for 's["database"].endswith("good.db") and not s["busy"]' 20
click_widget save
wait_for 's["last_saved"] == "tea" and not s["busy"]' 20
set_field database_path "$out/damaged.db"
click_widget open_database
wait_for '"damaged.db" in s["error"] and not s["busy"]' 20
screenshot "$out/2_damaged_database.png"
red_error_shown "$out/2_damaged_database.png"
[[ "$(q 's["database"]')" == *good.db ]] || fail "the good database was closed by the damaged one"
(( $(q 'len(s["objects"])') == 1 )) || fail "the good database lost its object"
[[ "$(md5sum <"$out/damaged.db")" == "$sum_before" ]] || fail "the damaged database was written to"

# 4. A parameter out of range: 0 teacher moves.
click_widget tab_parameters
set_field pushes 0
click_widget apply_parameters
wait_for '"pushes" in s["parameters_error"]' 10
screenshot "$out/3_bad_parameter.png"
key n
wait_for 's["step"] == "hypotheses" and not s["busy"]' 60
(( $(q 's["pushes"]') == 1 )) || fail "the session took the refused parameter: $(q 's["pushes"]') moves"

# 5. A scene path that does not exist while a session runs: the session stays.
click_widget tab_head
set_field scene_path "$out/missing/also_missing.json"
click_widget open_scene
wait_for '"also_missing.json" in s["error"] and not s["busy"]' 30
[[ "$(q 's["step"]')" == hypotheses ]] || fail "the running session was lost: $(q 's["step"]')"
[[ "$(q 's["devices"]')" == *default.json* ]] || fail "the open devices were lost"

# 6. Cancel while the teacher is asked to move; then a new session.
key l
wait_for 's["waiting_for_teacher"]' 60
key Escape
wait_for 's["step"] == "failed" and not s["busy"]' 30
[[ "$(q 's["session_error"]')" == *cancelled* ]] || fail "the stop does not say it was cancelled"
key n
wait_for 's["step"] == "hypotheses" and not s["busy"]' 60

# 7. The arrangement after the simulated teacher's move, saved from the head tab: a path that
# cannot be written is refused in red; a good one gives a scene that opens again with the object
# where the move put it.
click_widget tab_head
set_field saved_scene_path "$out/saved/before.json"
click_widget save_scene
wait_for 's["error"] == "" and not s["busy"]' 30
key l
wait_for 's["waiting_for_teacher"]' 60
key m
wait_for 's["moves"] == 1 and not s["busy"] and not s["waiting_for_teacher"]' 120
set_field saved_scene_path "/proc/no_such_folder/scene.json"
click_widget save_scene
wait_for '"/proc/no_such_folder/scene.json" in s["error"] and not s["busy"]' 30
screenshot "$out/7_save_refused.png"
red_error_shown "$out/7_save_refused.png"
set_field saved_scene_path "$out/saved/arranged.json"
click_widget save_scene
wait_for 's["error"] == "" and not s["busy"]' 30
[[ -f "$out/saved/before.json" && -f "$out/saved/arranged.json" ]] || fail "the scenes were not saved"
python3 - "$out/saved/before.json" "$out/saved/arranged.json" <<'PY' || fail "the saved scene does not show the teacher's move"
import json, math, sys
before, after = (json.load(open(p))["objects"] for p in sys.argv[1:3])
assert [o["name"] for o in before] == [o["name"] for o in after]
shifts = [math.dist(a["position"], b["position"]) for a, b in zip(before, after)]
turns = [abs(a.get("yaw", 0) - b.get("yaw", 0)) for a, b in zip(before, after)]
moved = [i for i in range(len(before)) if shifts[i] > 1e-6 or turns[i] > 1e-6]
assert len(moved) == 1, (moved, shifts)
assert 0.03 - 1e-6 <= shifts[moved[0]] <= 0.10 + 1e-6, shifts  # the simulated teacher's 3-10 cm
PY
"$saccade" move --scene "$out/saved/arranged.json" --object tea --out "$out/saved/moved_again.json" >/dev/null 2>&1 ||
  fail "the saved scene does not open again"

kill -0 "$gui_pid" || fail "the program died"
gui_quit

# 8. A real head whose controller is not connected (there is none here): the window says so and
# which device, and runs without devices; a scene can then be opened.
python3 - "$out/devices.json" <<'PY'
import json, sys
cams = {c: {"device": "/dev/video%d" % (2 * i)} for i, c in
        enumerate(["peripheral_left", "peripheral_right", "foveal_left", "foveal_right"])}
json.dump({"format": "saccade-devices", "version": 1, "cameras": cams,
           "head": {"controller": "pololu-maestro", "serial": "00012345",
                    "joints": {"neck_pitch": {"channel": 0}}}}, open(sys.argv[1], "w"))
PY
gui_start "$out" --devices "$out/devices.json" --db "$out/good.db"
wait_for 'not s["busy"] and "00012345 is not on the USB bus" in s["error"]' 30
screenshot "$out/8_no_controller.png"
red_error_shown "$out/8_no_controller.png"
[[ "$(q 's["step"]')" == none ]] || fail "a session started without its head"
click_widget tab_head
set_field scene_path "$scene"
click_widget open_scene
wait_for 's["step"] == "hypotheses" and not s["busy"]' 60
gui_quit
echo "PASS: every malformed input was shown in the window and nothing was lost"
