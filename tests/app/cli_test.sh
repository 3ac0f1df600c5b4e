#!/usr/bin/env bash
# End-to-end test of `saccade render`, `move`, `hypotheses`, `look` and `learn`: outputs exist and make sense, bad
# input gives a clear message and a non-zero exit. Usage: cli_test.sh SACCADE_BINARY SOURCE_DIR
set -u
saccade="$1"
src="$2"
source "$(dirname "$0")/cli_common.sh"

# render: four colour images, id maps, depth maps and the camera JSON.
if ! "$saccade" render --scene "$src/assets/scenes/default.json" --out "$work/render" >"$work/out.txt" 2>&1; then
  fail "render exited non-zero: $(cat "$work/out.txt")"
fi
grep -q "images in" "$work/out.txt" || fail "render did not say where the images are"
for cam in peripheral_left peripheral_right foveal_left foveal_right; do
  for kind in "" _ids _ids_vis _depth; do
    [ -s "$work/render/$cam$kind.png" ] || fail "missing $cam$kind.png"
  done
done
python3 - "$work/render/cameras.json" <<'PY' || fail "cameras.json is wrong"
import json, sys
info = json.load(open(sys.argv[1]))
assert set(info["cameras"]) == {"peripheral_left", "peripheral_right", "foveal_left", "foveal_right"}
for cam in info["cameras"].values():
    assert len(cam["world_from_camera"]) == 4
assert info["ids"]["2"] == "cereal"
assert len(info["joints"]) == 7
PY

# --joints overrides the scene's state; out of limits is refused.
"$saccade" render --joints 0,0,0,0,0.3,0,0 --out "$work/joints" >/dev/null 2>&1 || fail "render --joints failed"
if "$saccade" render --joints 0,0,2.0,0,0,0,0 --out "$work/bad" >"$work/err.txt" 2>&1; then
  fail "joint outside limits accepted"
fi
grep -q "neck_yaw" "$work/err.txt" || fail "limit message does not name the joint: $(cat "$work/err.txt")"
if "$saccade" render --joints 0,0,0 --out "$work/bad" >"$work/err.txt" 2>&1; then fail "3 joints accepted"; fi

# A bad scene path and a malformed scene: message naming the file, non-zero exit.
if "$saccade" render --scene "$work/none.json" --out "$work/bad" >"$work/err.txt" 2>&1; then fail "missing scene accepted"; fi
grep -q "none.json" "$work/err.txt" || fail "missing scene not named: $(cat "$work/err.txt")"
echo '{"objects": [{"name": "a", "mesh": "builtin:soup_can"}]}' >"$work/broken.json"
if "$saccade" render --scene "$work/broken.json" --out "$work/bad" >"$work/err.txt" 2>&1; then fail "broken scene accepted"; fi
grep -q "objects\[0\].position" "$work/err.txt" || fail "broken scene message lacks the field: $(cat "$work/err.txt")"

# move: the scene after one teacher move, deterministic, with one object displaced 3-10 cm.
"$saccade" move --scene "$src/assets/scenes/default.json" --object soup --seed 5 --out "$work/m1.json" >/dev/null 2>&1 || fail "move failed"
"$saccade" move --scene "$src/assets/scenes/default.json" --object soup --seed 5 --out "$work/m2.json" >/dev/null 2>&1 || fail "move failed"
cmp -s "$work/m1.json" "$work/m2.json" || fail "move is not deterministic"
python3 - "$src/assets/scenes/default.json" "$work/m1.json" <<'PY' || fail "moved scene is wrong"
import json, math, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
moved = [(x, y) for x, y in zip(a["objects"], b["objects"]) if x["position"] != y["position"]]
assert len(moved) == 1 and moved[0][0]["name"] == "soup", moved
d = math.dist(moved[0][0]["position"], moved[0][1]["position"])
assert 0.03 <= d <= 0.10, d
PY
"$saccade" render --scene "$work/m1.json" --out "$work/moved" >/dev/null 2>&1 || fail "render of the moved scene failed"
if "$saccade" move --object nobody --out "$work/m3.json" >"$work/err.txt" 2>&1; then fail "unknown object accepted"; fi
grep -q "nobody" "$work/err.txt" || fail "unknown object not named"

# hypotheses: overlays and the JSON of every hypothesis.
"$saccade" hypotheses --scene "$src/assets/scenes/default.json" --out "$work/hyp" >"$work/out.txt" 2>&1 ||
  fail "hypotheses failed: $(cat "$work/out.txt")"
[ -s "$work/hyp/peripheral_left_hypotheses.png" ] && [ -s "$work/hyp/foveal_left_hypothesis.png" ] || fail "hypotheses images missing"
python3 - "$work/hyp/hypotheses.json" <<'PY' || fail "hypotheses.json is wrong"
import json, sys
d = json.load(open(sys.argv[1]))
hyps = d["peripheral"]["hypotheses"]
assert len(hyps) >= 3, len(hyps)
for h in hyps:
    assert h["kind"] in ("plane", "sphere", "cylinder", "cluster")
    assert len(h["points"]) >= 4
    c = [sum(p["world"][k] for p in h["points"]) / len(h["points"]) for k in range(3)]
    assert all(abs(a - b) < 1e-6 for a, b in zip(c, h["centroid"])), (c, h["centroid"])
    for p in h["points"]:
        assert len(p["left_px"]) == 2 and len(p["right_px"]) == 2
assert d["foveal"]["hypothesis"]["kind"] == "foveal"
assert d["foveal"]["points"] > d["peripheral"]["points"] * 0.5
PY
if "$saccade" hypotheses --scene "$work/broken.json" --out "$work/bad" >"$work/err.txt" 2>&1; then fail "broken scene accepted by hypotheses"; fi

# look: a saccade to a point and to a hypothesis; the target ends at both foveal centres.
"$saccade" look --scene "$src/assets/scenes/default.json" --at 0.9,0.1,0.08 --out "$work/look" >"$work/out.txt" 2>&1 ||
  fail "look --at failed: $(cat "$work/out.txt")"
for cam in peripheral_left_before peripheral_left peripheral_right foveal_left foveal_right; do
  [ -s "$work/look/$cam.png" ] || fail "look: missing $cam.png"
done
python3 - "$work/look/look.json" <<'PY' || fail "look.json is wrong"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["reachable"] and d["moved"], d
assert d["target"] == [0.9, 0.1, 0.08]
for cam in ("foveal_left", "foveal_right"):
    assert d["residual_px"][cam] < 0.5, d["residual_px"]
    x, y = d["target_px"][cam]
    assert abs(x - 319.5) < 0.5 and abs(y - 239.5) < 0.5, (x, y)
assert d["joints_after"] == d["joints_solved"] and d["joints_after"] != d["joints_before"]
assert 0 < d["saccade_duration_s"] < 2
PY
"$saccade" hypotheses --scene "$src/assets/scenes/default.json" --out "$work/hyp2" >/dev/null 2>&1
first=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['peripheral']['hypotheses'][0]['id'])" "$work/hyp2/hypotheses.json")
"$saccade" look --scene "$src/assets/scenes/default.json" --hypothesis "$first" --out "$work/lookh" >"$work/out.txt" 2>&1 ||
  fail "look --hypothesis failed: $(cat "$work/out.txt")"
python3 - "$work/lookh/look.json" "$work/hyp2/hypotheses.json" "$first" <<'PY' || fail "look --hypothesis did not look at the centroid"
import json, sys
d, h = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
hyp = [x for x in h["peripheral"]["hypotheses"] if x["id"] == int(sys.argv[3])][0]
assert d["hypothesis"]["id"] == hyp["id"]
assert all(abs(a - b) < 1e-9 for a, b in zip(d["target"], hyp["centroid"])), (d["target"], hyp["centroid"])
assert d["reachable"] and d["residual_px"]["foveal_left"] < 0.5
PY
# Unreachable (behind the head): reported, non-zero exit, the JSON says so.
if "$saccade" look --at -1,0.3,0.5 --out "$work/lookbad" >"$work/err.txt" 2>&1; then fail "unreachable target accepted"; fi
grep -q "unreachable" "$work/err.txt" || fail "unreachable target not reported: $(cat "$work/err.txt")"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert not d['reachable'] and not d['moved']" \
  "$work/lookbad/look.json" || fail "look.json of an unreachable target is wrong"
if "$saccade" look --hypothesis 999 --out "$work/lookbad" >"$work/err.txt" 2>&1; then fail "missing hypothesis accepted"; fi
grep -q "no hypothesis 999" "$work/err.txt" || fail "missing hypothesis not reported: $(cat "$work/err.txt")"
if "$saccade" look --at 1,2 --out "$work/lookbad" >"$work/err.txt" 2>&1; then fail "--at 1,2 accepted"; fi
grep -q "X,Y,Z" "$work/err.txt" || fail "--at message: $(cat "$work/err.txt")"
if "$saccade" look --out "$work/lookbad" >"$work/err.txt" 2>&1; then fail "look without a target accepted"; fi

# learn: the procedure with the simulated teacher, recorded; the replay gives the same object.
if ! "$saccade" learn --scene "$src/assets/scenes/default.json" --object tea --pushes 2 --out "$work/learn" \
  --record "$work/rec" >"$work/out.txt" 2>&1; then
  fail "learn exited non-zero: $(cat "$work/out.txt")"
fi
grep -q "learned in" "$work/out.txt" || fail "learn did not report what it learned: $(cat "$work/out.txt")"
for f in 01_hypotheses_peripheral.png 02_ready_foveal.png learned.json; do
  [ -s "$work/learn/$f" ] || fail "learn: missing $f"
done
python3 - "$work/learn/learned.json" <<'PY' || fail "learned.json is wrong"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["object"] == "tea" and d["state"] == "done" and d["pushes"] == 2 and len(d["moves"]) == 2
assert d["validated_moves"] >= 1
reps = d["representations"]
assert set(reps) == {"peripheral", "foveal_rbmf", "foveal_sff"}
assert reps["foveal_sff"]["features"] > reps["peripheral"]["features"]
assert len(reps["foveal_rbmf"]["points"]) == reps["foveal_rbmf"]["features"]
PY
[ -s "$work/rec/events.jsonl" ] && [ -s "$work/rec/session.json" ] || fail "learn --record wrote no recording"
if ! "$saccade" replay "$work/rec" --out "$work/replay" >"$work/out.txt" 2>&1; then
  fail "replay exited non-zero: $(cat "$work/out.txt")"
fi
grep -q "^learned in .* foveal RBMF" "$work/out.txt" || fail "replay printed no result: $(cat "$work/out.txt")"
python3 - "$work/learn/learned.json" "$work/replay/learned.json" <<'PY' || fail "the replay learned something else"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a["representations"] == b["representations"]
assert a["world_from_object"] == b["world_from_object"]
PY
# A recording of a session paused by a camera that gave no frame once (after the first move): the
# replay pauses there, tries again, and learns the same.
cp -r "$work/rec" "$work/rec_paused"
python3 - "$work/rec_paused/events.jsonl" <<'PY'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
first_move = next(i for i, l in enumerate(lines) if json.loads(l)["event"] == "teacher")
lines.insert(first_move + 1, json.dumps({"event": "grab", "ok": False, "error": "/dev/video2: gave no frame"}))
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
PY
"$saccade" replay "$work/rec_paused" --out "$work/replay_paused" >"$work/out.txt" 2>&1 ||
  fail "the replay of a paused session exited non-zero: $(cat "$work/out.txt")"
grep -q "paused: the cameras gave no frames (grab): /dev/video2: gave no frame" "$work/out.txt" ||
  fail "the replay did not pause: $(cat "$work/out.txt")"
python3 - "$work/learn/learned.json" "$work/replay_paused/learned.json" <<'PY' || fail "the paused replay learned something else"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a["representations"] == b["representations"]
PY
# learn --db: the session's representations go into the database; the next session recognises.
"$saccade" learn --replay "$work/rec" --out "$work/db1" --db "$work/objects.db" --name tea >"$work/out.txt" 2>&1 ||
  fail "learn --db exited non-zero: $(cat "$work/out.txt")"
grep -q 'stored [0-9]* views of "tea"' "$work/out.txt" || fail "learn --db stored nothing: $(cat "$work/out.txt")"
"$saccade" learn --scene "$src/assets/scenes/default.json" --object cereal --pushes 2 --out "$work/db2" \
  --db "$work/objects.db" >"$work/out.txt" 2>&1 || fail "learn --db (second object): $(cat "$work/out.txt")"
grep -q "recognised as" "$work/out.txt" || fail "the second session did not recognise: $(cat "$work/out.txt")"
python3 - "$work/db2/learned.json" <<'PY' || fail "learned.json lacks the recognition answers"
import json, sys
d = json.load(open(sys.argv[1]))
assert set(d["initial_recognition"]) == {"peripheral", "foveal_rbmf", "foveal_sff"}, d["initial_recognition"]
assert all("recognition" in m for m in d["moves"])
PY
"$saccade" db list --db "$work/objects.db" --json >"$work/list.json" || fail "db list after learn --db"
python3 - "$work/list.json" <<'PY' || fail "the database does not hold tea and cereal"
import json, sys
d = json.load(open(sys.argv[1]))
assert sorted(o["name"] for o in d["objects"]) == ["cereal", "tea"], d
assert all(o["views"] >= 2 for o in d["objects"])
PY
"$saccade" db show --db "$work/objects.db" cereal --json >"$work/show.json" || fail "db show after learn --db"
python3 - "$work/show.json" <<'PY' || fail "a stored view does not say which session and parameters made it"
import json, sys
d = json.load(open(sys.argv[1]))
s = d["views"][0]["session"]
assert s["kind"] == "simulated", s["kind"]
o = s["parameters"]["options"]
assert o["pushes"] == 2, o["pushes"]
assert o["motion_strategies"] == ["foveal", "peripheral", "change", "weak tracking"], o["motion_strategies"]
assert o["validation"]["rigid"]["ransac"]["max_trials"] > 0
PY
echo "not a database" >"$work/bad.db"
if "$saccade" learn --scene "$src/assets/scenes/default.json" --object tea --pushes 1 --out "$work/bad" \
  --db "$work/bad.db" >"$work/err.txt" 2>&1; then
  fail "learn accepted a damaged database"
fi
grep -q "bad.db: not an SQLite database" "$work/err.txt" || fail "damaged database message: $(cat "$work/err.txt")"
grep -q "^not a database$" "$work/bad.db" || fail "the damaged database was changed"
[ ! -e "$work/bad/01_hypotheses_peripheral.png" ] || fail "the session ran although the database was refused"
# Bad input: an unknown object, a folder that is no recording, a recording that exists, a filter.
if "$saccade" learn --scene "$src/assets/scenes/default.json" --object teapot --out "$work/bad" >"$work/err.txt" 2>&1; then
  fail "learn accepted an unknown object"
fi
grep -q "no object 'teapot'" "$work/err.txt" || fail "unknown object message: $(cat "$work/err.txt")"
grep -q "cereal" "$work/err.txt" || fail "the message does not list the scene's objects: $(cat "$work/err.txt")"
if "$saccade" learn --replay "$work/render" --out "$work/bad" >"$work/err.txt" 2>&1; then fail "replay of no recording"; fi
grep -q "session.json: not found" "$work/err.txt" || fail "not-a-recording message: $(cat "$work/err.txt")"
if "$saccade" learn --scene "$src/assets/scenes/default.json" --object tea --pushes 1 --out "$work/bad" \
  --record "$work/rec" >"$work/err.txt" 2>&1; then
  fail "an existing recording was overwritten"
fi
grep -q "never overwritten" "$work/err.txt" || fail "existing recording message: $(cat "$work/err.txt")"
if "$saccade" learn --scene "$src/assets/scenes/default.json" --object tea --filter magic --out "$work/bad" \
  >"$work/err.txt" 2>&1; then
  fail "--filter magic accepted"
fi

"$saccade" --version | grep -q "saccade" || fail "--version"

# Real devices, with none attached: the listing says so; a device file that is missing or wrong is
# refused by name, with status 1.
"$saccade" devices list >"$work/out.txt" 2>&1 || fail "devices list exited non-zero: $(cat "$work/out.txt")"
[ "$(grep -c "none found" "$work/out.txt")" = 2 ] || fail "devices list did not say none was found: $(cat "$work/out.txt")"
"$saccade" devices list --json | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["controllers"]==[] and d["cameras"]==[], d' ||
  fail "devices list --json"
if "$saccade" devices check "$work/nothing.json" >"$work/err.txt" 2>&1; then fail "devices check of no file"; fi
grep -q "nothing.json: cannot open the device file" "$work/err.txt" || fail "missing device file: $(cat "$work/err.txt")"
echo '{"format": "saccade-devices", "version": 1, "cameras": {}}' >"$work/devices.json"
if "$saccade" learn --devices "$work/devices.json" --out "$work/bad" >"$work/err.txt" 2>&1; then
  fail "learn accepted a device file without cameras"
fi
grep -q 'devices.json: cameras: "peripheral_left" is missing' "$work/err.txt" ||
  fail "bad device file message: $(cat "$work/err.txt")"

# The window without an X display: a message and status 1, for `saccade` alone and `saccade gui`.
if "$saccade" --help | grep -q "^  gui "; then
  for args in "" "gui"; do
    # shellcheck disable=SC2086
    if env -u DISPLAY "$saccade" $args >"$work/err.txt" 2>&1; then
      fail "'saccade $args' without a display exited 0"
    fi
    grep -q "no X display" "$work/err.txt" || fail "'saccade $args' without a display: $(cat "$work/err.txt")"
  done
fi
if [ "$failures" -eq 0 ]; then echo "cli tests: all passed"; exit 0; fi
echo "cli tests: $failures failed"
exit 1
