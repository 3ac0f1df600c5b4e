# Helpers for driving `saccade gui` with real X input events (xdotool) and reading the JSON it
# writes with --status. Sourced by the GUI tests and scripts/screenshots.sh; expects $status (the
# status file) and $wid (the window) to be set by gui_start.

# Re-runs the calling test under an Xvfb of its own (1280x800), unless it runs under one already:
# gui_own_display "$0" "$@" (a screenshot of the root window then shows only this program).
gui_own_display() {
  if [[ -z "${SACCADE_GUI_XVFB:-}" ]]; then
    export SACCADE_GUI_XVFB=1
    # -noreset: the server does not reset when its last client leaves (the tests start the program
    # several times; one that connected while the server reset failed with "Failed to open display").
    exec xvfb-run -a -s "-screen 0 1280x800x24 -noreset" bash "$@"
  fi
}

# An empty output folder $1; the program is stopped whenever the test exits.
gui_fresh_dir() {
  rm -rf "$1"
  mkdir -p "$1"
  trap 'kill ${gui_pid:-} 2>/dev/null || true' EXIT
}

fail() {
  echo "FAIL: $*" >&2
  [[ -n "${status:-}" && -f "$status" ]] && { echo "--- last status:" >&2; head -c 3000 "$status" >&2; echo >&2; }
  [[ -n "${gui_log:-}" && -f "$gui_log" ]] && { echo "--- program output:" >&2; tail -30 "$gui_log" >&2; }
  exit 1
}

# The value of a Python expression over the status JSON `s`, e.g. q 's["step"]'.
q() {
  python3 - "$status" "$1" <<'PY'
import json, sys
try:
    s = json.load(open(sys.argv[1]))
except Exception:
    print("")
    sys.exit(0)
v = eval(sys.argv[2])
print(json.dumps(v) if not isinstance(v, str) else v)
PY
}

# Waits (up to $2 seconds, default 60) until the Python condition $1 over `s` holds.
wait_for() {
  local cond="$1" limit="${2:-60}" start=$SECONDS
  while (( SECONDS - start < limit )); do
    [[ "$(q "bool($cond)")" == "true" ]] && return 0
    kill -0 "$gui_pid" 2>/dev/null || fail "the program exited while waiting for: $cond"
    sleep 0.2
  done
  fail "timed out after ${limit} s waiting for: $cond"
}

# Starts the program: gui_start OUTDIR [saccade gui options...]; sets status, wid, gui_pid, gui_log.
gui_start() {
  local dir="$1"
  shift
  status="$dir/status.json"
  gui_log="$dir/gui.log"
  rm -f "$status"
  "$saccade" gui --status "$status" "$@" >"$gui_log" 2>&1 &
  gui_pid=$!
  local start=$SECONDS
  wid=""
  while (( SECONDS - start < 60 )); do
    wid=$(xdotool search --name '^Saccade$' 2>/dev/null | head -1 || true)
    [[ -n "$wid" && -f "$status" ]] && break
    kill -0 "$gui_pid" 2>/dev/null || fail "the program exited at start"
    sleep 0.2
  done
  [[ -n "$wid" ]] || fail "no window named Saccade appeared"
  xdotool windowfocus "$wid" 2>/dev/null || true
}

# Window position on the screen (no window manager under Xvfb: usually 0,0).
window_origin() {
  xdotool getwindowgeometry --shell "$wid" | awk -F= '/^X=/{x=$2} /^Y=/{y=$2} END{print x, y}'
}

# Clicks at window pixel (x, y) with the real pointer.
click_at() {
  local ox oy
  read -r ox oy < <(window_origin)
  # Move, let a few frames see the pointer there (ImGui decides hovering from the frames before
  # the click, as when a person moves and then clicks), then press and release.
  xdotool mousemove --sync $((ox + ${1%.*})) $((oy + ${2%.*}))
  sleep 0.1
  xdotool mousedown 1
  sleep 0.05
  xdotool mouseup 1
  sleep 0.15
}

# Drags with the real pointer from window pixel (x0, y0) to (x1, y1) in `steps` moves (default
# 12) with the left button held, turning the wheel `wheel` notches (negative: down) half way:
# drag_at X0 Y0 X1 Y1 [STEPS] [WHEEL].
drag_at() {
  local ox oy x0=${1%.*} y0=${2%.*} x1=${3%.*} y1=${4%.*} steps=${5:-12} wheel=${6:-0} i
  read -r ox oy < <(window_origin)
  xdotool mousemove --sync $((ox + x0)) $((oy + y0))
  sleep 0.15
  xdotool mousedown 1
  sleep 0.1
  for ((i = 1; i <= steps; i++)); do
    xdotool mousemove --sync $((ox + x0 + (x1 - x0) * i / steps)) $((oy + y0 + (y1 - y0) * i / steps))
    sleep 0.05
    if (( i == steps / 2 && wheel != 0 )); then
      local button=4 n=$wheel
      (( wheel < 0 )) && button=5 n=$((-wheel))
      xdotool click --repeat "$n" --delay 120 "$button"
      sleep 0.1
    fi
  done
  sleep 0.15
  xdotool mouseup 1
  sleep 0.15
}

# Clicks the control that the status file names (its centre as drawn in the last frame).
click_widget() {
  wait_for "'$1' in s.get('widgets', {})" 20
  click_at "$(q "s['widgets']['$1'][0]")" "$(q "s['widgets']['$1'][1]")"
}

# Presses and releases keys as a person does, holding each for 60 ms (ImGui 1.86 sees only which
# keys are down at each frame: a press and release within one frame is lost to its text fields).
key() {
  local k
  for k in "$@"; do
    xdotool keydown --window "$wid" "$k"
    sleep 0.06
    xdotool keyup --window "$wid" "$k"
    sleep 0.1
  done
}

type_text() {
  xdotool type --window "$wid" --delay 40 "$1"
  sleep 0.15
}

# CPU seconds the program has used so far (user and system, all its threads).
cpu_seconds() {
  awk -v hz="$(getconf CLK_TCK)" '{print ($14 + $15) / hz}' "/proc/$gui_pid/stat"
}

screenshot() {
  import -window root "$1"
}

# Pixels of colour (r,g,b) within tolerance 8 inside the rectangle x0,y0,x1,y1 of a screenshot.
count_colour() {
  python3 - "$@" <<'PY'
import sys, subprocess
path, x0, y0, x1, y1, r, g, b = sys.argv[1], *map(int, sys.argv[2:])
w, h = x1 - x0, y1 - y0
raw = subprocess.run(["convert", path, "-crop", f"{w}x{h}+{x0}+{y0}", "+repage", "-depth", "8", "rgb:-"],
                     check=True, capture_output=True).stdout
n = 0
for i in range(0, len(raw) - 2, 3):
    if abs(raw[i] - r) <= 8 and abs(raw[i + 1] - g) <= 8 and abs(raw[i + 2] - b) <= 8:
        n += 1
print(n)
PY
}

# Pixels of colour (r, g, b) in a screenshot inside the control the status file names:
# colour_in_widget SHOT WIDGET R G B.
colour_in_widget() {
  wait_for "'$2' in s['rects']" 10
  local x0 y0 x1 y1
  read -r x0 y0 x1 y1 < <(q "s['rects']['$2']" | tr -d '[],')
  count_colour "$1" "${x0%.*}" "${y0%.*}" "${x1%.*}" "${y1%.*}" "$3" "$4" "$5"
}

# Types NAME into the name field and saves (with Enter when $2 is "enter", else the Save button),
# then waits until the window says it was saved under that name.
save_as() {
  click_widget name
  type_text "$1"
  if [[ "${2:-}" == enter ]]; then key Return; else click_widget save; fi
  wait_for "s['last_saved'] == '$1' and not s['busy'] and not s['unsaved']" 30
}

gui_quit() {
  # Through XTEST to the focused window, not with --window: the window is gone before the keys'
  # release, and xdotool's release aimed at a gone window fails and leaves Ctrl and Q held in the
  # X server (under -noreset they stay held for the next program, whose Ctrl+Q is then lost).
  xdotool windowfocus --sync "$wid" 2>/dev/null || true
  xdotool keydown ctrl+q
  sleep 0.06
  xdotool keyup ctrl+q
  local start=$SECONDS
  while kill -0 "$gui_pid" 2>/dev/null && (( SECONDS - start < 20 )); do sleep 0.2; done
  kill -0 "$gui_pid" 2>/dev/null && fail "the program did not quit on Ctrl+Q"
  wait "$gui_pid" || fail "the program exited with status $?"
}
