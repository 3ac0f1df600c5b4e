#!/usr/bin/env bash
# GUI test of the teacher's own hands on the simulated table, with real X pointer events in the
# Table tab's top-down view:
#   - the object the head looks at, dragged 6 cm and turned 10 degrees by the wheel, stands where
#     the pointer put it (in the status file, from the view's pixels per metre), and the session
#     validates the move ("I moved it", Space);
#   - dragged into another object, it stops at the contact (footprints 0.5-6 mm apart, not
#     overlapping) and says what stopped it;
#   - an object taken away and one put on the table; the arrangement saved as a scene file and
#     opened again in the window holds every object where it was, and `saccade learn` opens it;
#   - the session, recorded, replays (saccade replay) to the window's result.
#   - the frames while dragging take at most FRAME_BUDGET_MS at the median (20; 0: not checked, as
#     in the sanitizer builds, whose drawing is several times slower).
#   gui_hand_test.sh SACCADE SOURCE_DIR OUTDIR [FRAME_BUDGET_MS]
set -euo pipefail
saccade="$1"
src="$2"
out="$3"
frame_budget="${4:-20}"
source "$(dirname "$0")/gui_lib.sh"
gui_own_display "$0" "$@"
gui_fresh_dir "$out"

# A Python expression over the status `s` with the geometry helpers below.
g() {
  python3 - "$status" "$1" <<'PY'
import json, math, sys
s = json.load(open(sys.argv[1]))
objects = {o["name"]: o for o in s["table"]["objects"]} if s.get("table") else {}
view = (s.get("table") or {}).get("view")
def screen(x, y):  # world metres -> window pixels, as the view maps them
    return (view["left"] + (view["y_left"] - y) * view["px_per_m"], view["top"] + (view["x_top"] - x) * view["px_per_m"])
def looked_at():
    t = s["target"]
    return min(objects.values(), key=lambda o: math.hypot(o["x"] - t[0], o["y"] - t[1]))["name"]
def seg_dist(p, a, b):
    ax, ay, bx, by = a[0], a[1], b[0], b[1]
    dx, dy = bx - ax, by - ay
    t = max(0, min(1, ((p[0] - ax) * dx + (p[1] - ay) * dy) / (dx * dx + dy * dy or 1)))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)
def overlap(P, Q):  # separating axes of two convex polygons
    for poly in (P, Q):
        for i in range(len(poly)):
            a, b = poly[i], poly[(i + 1) % len(poly)]
            n = (a[1] - b[1], b[0] - a[0])
            pp = [n[0] * v[0] + n[1] * v[1] for v in P]
            qq = [n[0] * v[0] + n[1] * v[1] for v in Q]
            if max(pp) <= min(qq) or max(qq) <= min(pp):
                return False
    return True
def gap(a, b):  # metres between the footprints of objects a and b (0 when they overlap)
    P, Q = objects[a]["footprint"], objects[b]["footprint"]
    if overlap(P, Q):
        return 0.0
    return min(min(seg_dist(p, Q[i], Q[(i + 1) % len(Q)]) for p in P for i in range(len(Q))),
               min(seg_dist(q, P[i], P[(i + 1) % len(P)]) for q in Q for i in range(len(P))))
def free_direction(name, d):  # the lateral or radial direction in which a move of d metres keeps farthest from the others
    o = objects[name]
    best = None
    for ux, uy in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        x, y = o["x"] + d * ux, o["y"] + d * uy
        clear = min(math.hypot(x - p["x"], y - p["y"]) for p in objects.values() if p["name"] != name)
        if best is None or clear > best[0]:
            best = (clear, ux, uy)
    return best[1], best[2]
v = eval(sys.argv[2])
print(json.dumps(v) if not isinstance(v, str) else v)
PY
}

gui_start "$out" --scene "$src/assets/scenes/default.json" --db "$out/objects.db" --record "$out/recorded" --pushes 2
wait_for 's["step"] == "hypotheses" and not s["busy"]' 60
click_widget tab_table
wait_for 's["table"] and "view" in s["table"]' 10
key l
wait_for 's["waiting_for_teacher"] and s["moves"] == 0' 90

# 1. The object the head looks at, 6 cm where there is room, and 10 degrees (2 notches of 5).
name=$(g 'looked_at()')
read -r ux uy < <(g "' '.join(map(str, free_direction('$name', 0.06)))")
read -r x0 y0 yaw0 < <(g "' '.join(map(str, (objects['$name']['x'], objects['$name']['y'], objects['$name']['yaw'])))")
read -r px0 py0 px1 py1 < <(g "' '.join('%d' % round(v) for v in screen($x0, $y0) + screen($x0 + 0.06 * $ux, $y0 + 0.06 * $uy))")
drag_at "$px0" "$py0" "$px1" "$py1" 12 2
wait_for "s['table']['hand_move']['object'] == '$name' and s['table']['hand_move']['let_go']" 20
# Where the pointer put it: its pixels back to metres (a pixel is a few millimetres).
want=$(g "[$x0 + ($py0 - $py1) / view['px_per_m'], $y0 + ($px0 - $px1) / view['px_per_m']]")
moved=$(g "[objects['$name']['x'], objects['$name']['y']]")
[[ "$(g "math.dist($want, $moved) < 0.0015")" == "true" ]] || fail "'$name' stands at $moved, the pointer put it at $want"
[[ "$(g "abs(math.dist($moved, [$x0, $y0]) - 0.06) < 0.004")" == "true" ]] ||
  fail "'$name' moved $(g "math.dist($moved, [$x0, $y0])") m, not 6 cm"
turn=$(g "math.degrees(math.remainder(objects['$name']['yaw'] - $yaw0, 2 * math.pi))")
[[ "$(g "abs($turn - 10) < 0.5")" == "true" ]] || fail "the wheel turned '$name' by $turn degrees, not 10"
[[ "$(g 's["table"]["hand_move"]["warnings"] == [] and s["table"]["hand_move"]["stopped_by"] == ""')" == "true" ]] ||
  fail "a 6 cm move was warned of or stopped: $(q 's["table"]["hand_move"]')"
screenshot "$out/1_dragged.png"
key space
wait_for 's["moves"] >= 1 and (s["waiting_for_teacher"] or s["step"] in ("done", "failed"))' 120
[[ "$(q 's["validated_moves"]')" == 1 ]] || fail "the move by hand was not validated: $(q 's["message"]')"

# 2. Into the nearest other object, 5 cm beyond its centre: it stops at the contact.
other=$(g "min((o for o in objects.values() if o['name'] != '$name'), key=lambda o: math.hypot(o['x'] - objects['$name']['x'], o['y'] - objects['$name']['y']))['name']")
read -r px0 py0 px1 py1 < <(g "' '.join('%d' % round(v) for v in screen(objects['$name']['x'], objects['$name']['y']) + screen(objects['$other']['x'] + 0.05 * (objects['$other']['x'] - objects['$name']['x']) / math.dist([objects['$other']['x'], objects['$other']['y']], [objects['$name']['x'], objects['$name']['y']]), objects['$other']['y'] + 0.05 * (objects['$other']['y'] - objects['$name']['y']) / math.dist([objects['$other']['x'], objects['$other']['y']], [objects['$name']['x'], objects['$name']['y']])))")
drag_at "$px0" "$py0" "$px1" "$py1" 16
wait_for "s['table']['hand_move']['object'] == '$name' and s['table']['hand_move']['let_go'] and s['table']['hand_move']['stopped_by'] != ''" 20
[[ "$(q 's["table"]["hand_move"]["stopped_by"]')" == "$other" ]] ||
  fail "'$name' stopped at '$(q 's["table"]["hand_move"]["stopped_by"]')', not at '$other'"
contact=$(g "gap('$name', '$other')")
[[ "$(g "0.0005 <= $contact <= 0.006")" == "true" ]] || fail "'$name' stopped $contact m from '$other' (0 is overlapping)"
screenshot "$out/2_contact.png"
# Farther than the simulated teacher moves an object since the cameras last looked: allowed, and
# said in orange.
if [[ "$(g "math.dist($moved, [objects['$name']['x'], objects['$name']['y']]) > 0.10")" == "true" ]]; then
  [[ "$(q 'any("10 cm at most" in w for w in s["table"]["hand_move"]["warnings"])')" == "true" ]] ||
    fail "a move of more than 10 cm by hand was not warned of: $(q 's["table"]["hand_move"]')"
  n=$(colour_in_widget "$out/2_contact.png" hand_warning 255 190 80)
  (( n >= 20 )) || fail "the warning is not shown in orange ($n pixels)"
fi
frames=$(q 's["frames"]["drag"]')
median=$(q 's["frames"]["drag_median_ms"]')
echo "frames while dragging: $frames, median $median ms"
if (( frame_budget > 0 )); then
  [[ "$(g "$median <= $frame_budget")" == "true" ]] || fail "the median frame while dragging took $median ms (budget $frame_budget)"
fi
key space
wait_for 's["step"] in ("done", "failed") and not s["busy"]' 120
validated=$(q 's["validated_moves"]')
accumulated=$(q 's["accumulated"]')

# 3. One object away, one put on the table, and the arrangement saved and opened again.
away=$(g "[o for o in objects if o not in ('$name', '$other')][0]")
click_at $(g "' '.join('%d' % round(v) for v in screen(objects['$away']['x'], objects['$away']['y']))")
click_widget take_away
wait_for "'$away' not in [o['name'] for o in s['table']['objects']]" 20
click_widget put_on_table
wait_for "len(s['table']['objects']) == 5 and s['table']['objects'][-1]['mesh'] == s['table']['addable'][0]" 30
arranged=$(g "sorted((o['name'], o['mesh'], round(o['x'], 6), round(o['y'], 6), round(o['yaw'], 6)) for o in objects.values())")
screenshot "$out/3_arranged.png"
click_widget tab_head
click_widget saved_scene_path
type_text "$out/arranged.json"
click_widget save_scene
wait_for '"scene saved" in " ".join(s.get("log", [])) or not s["busy"]' 20
[[ -f "$out/arranged.json" ]] || fail "the arrangement was not saved: $(q 's["error"]')"
click_widget scene_path
key ctrl+a BackSpace
type_text "$out/arranged.json"
click_widget open_scene
wait_for "s['step'] == 'hypotheses' and not s['busy'] and 'arranged.json' in s['devices']" 60
click_widget tab_table
wait_for 's["table"] and "view" in s["table"]' 10
reopened=$(g "sorted((o['name'], o['mesh'], round(o['x'], 6), round(o['y'], 6), round(o['yaw'], 6)) for o in objects.values())")
[[ "$reopened" == "$arranged" ]] || fail "the saved scene opened with $reopened, the window had $arranged"
gui_quit

# The saved arrangement opens on the command line too: a session there learns the added object.
added=$(python3 -c "import json; print(json.load(open('$out/arranged.json'))['objects'][-1]['name'])")
"$saccade" learn --scene "$out/arranged.json" --object "$added" --pushes 1 --out "$out/learned_arranged" \
  >"$out/learn.log" 2>&1 || fail "saccade learn could not open the saved scene: $(tail -3 "$out/learn.log")"

# 4. The recorded session moved by hand replays to the window's result.
"$saccade" replay "$out/recorded/session-001" --out "$out/replayed" >"$out/replay.log" || fail "saccade replay failed: $(tail -3 "$out/replay.log")"
replayed=$(python3 -c "
import json; d = json.load(open('$out/replayed/learned.json')); a = d['moves'][-1]['accumulated']
print(d['validated_moves'], json.dumps([a['peripheral'], a['foveal_rbmf'], a['foveal_sff']]))")
[[ "$replayed" == "$validated $accumulated" ]] ||
  fail "the replay ended with (validated, features) = $replayed, the window with $validated $accumulated"
echo "PASS: '$name' moved by hand 6 cm and 10 degrees (validated), stopped at '$other' $contact m from it; saved and reopened; the replay gives $replayed"
