#!/usr/bin/env bash
# End-to-end test of `saccade calibrate` and `saccade stereo`, with bad input.
# Usage: cli_engine_test.sh SACCADE_BINARY DATA_DIR   (the real-data parts are skipped without data)
set -u
saccade="$1"
data="${SACCADE_DATA_DIR:-$2}"
source "$(dirname "$0")/cli_common.sh"

python3 - "$work" <<'PY'
import sys, zlib, struct
d = sys.argv[1]
open(d + "/empty.png", "wb").close()
open(d + "/garbage.png", "wb").write(b"not a png at all")
# A calibration without R.
open(d + "/no_r.yml", "w").write("""%YAML:1.0
---
image_width: 64
image_height: 48
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 50., 0., 32., 0., 50., 24., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 50., 0., 32., 0., 50., 24., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.1, 0., 0. ]
""")
PY

if [ -d "$data/middlebury/Teddy" ]; then
  t="$data/middlebury/Teddy"
  "$saccade" stereo --left "$t/im0.png" --right "$t/im1.png" --calib "$t/calib.txt" --out "$work/teddy.json" >/dev/null 2>&1 ||
    fail "stereo on Teddy failed"
  python3 - "$work/teddy.json" <<'PY' || fail "stereo JSON is wrong"
import json, sys
doc = json.load(open(sys.argv[1]))
assert len(doc["matches"]) >= 200, len(doc["matches"])
for m in doc["matches"]:
    assert len(m["left_px"]) == 2 and len(m["right_px"]) == 2
    assert 0 <= m["left"] < len(doc["left_points"]) and 0 <= m["right"] < len(doc["right_points"])
    assert abs(m["left_px"][1] - m["right_px"][1]) < 1.5      # rectified pair: same row
    assert m["left_px"][0] - m["right_px"][0] > 0             # positive disparity
    assert m["point"][2] > 0
PY
  expect_error "empty image" "empty.png" "$saccade" stereo --left "$work/empty.png" --right "$t/im1.png" --calib "$t/calib.txt" --out "$work/x.json"
  expect_error "garbage image" "garbage.png" "$saccade" stereo --left "$t/im0.png" --right "$work/garbage.png" --calib "$t/calib.txt" --out "$work/x.json"
  expect_error "size mismatch" "450x375" "$saccade" stereo --left "$t/im0.png" --right "$t/im1.png" \
    --calib "$(dirname "$0")/../../assets/head/peripheral_stereo.yml" --out "$work/x.json"
else
  note_skipped "$data/middlebury/Teddy"
fi
if [ -f "$data/opencv-stereo-calib/stereo_calib.xml" ]; then
  "$saccade" calibrate --pairs "$data/opencv-stereo-calib/stereo_calib.xml" --board 9x6 --out "$work/cal.yml" >"$work/cal.txt" 2>&1 ||
    fail "calibrate failed: $(cat "$work/cal.txt")"
  python3 - "$work/cal.txt" <<'PY' || fail "calibrate RMS above 0.6 px: $(cat "$work/cal.txt")"
import re, sys
rms = float(re.search(r"RMS reprojection error ([0-9.]+) px", open(sys.argv[1]).read()).group(1))
assert rms <= 0.6, rms
PY
  grep -q "^M1:" "$work/cal.yml" && grep -q "^R:" "$work/cal.yml" && grep -q "^T:" "$work/cal.yml" || fail "calibration file lacks M1/R/T"
  expect_error "bad board" "--board" "$saccade" calibrate --pairs "$data/opencv-stereo-calib/stereo_calib.xml" --board 9by6 --out "$work/c.yml"
else
  note_skipped "$data/opencv-stereo-calib"
fi
expect_error "calibration missing R" "'R'" "$saccade" stereo --left "$work/empty.png" --right "$work/empty.png" --calib "$work/no_r.yml" --out "$work/x.json"
expect_error "missing calibration" "nothing.yml" "$saccade" stereo --left a.png --right b.png --calib "$work/nothing.yml" --out "$work/x.json"
expect_error "missing image list" "list.xml" "$saccade" calibrate --pairs "$work/list.xml" --out "$work/c.yml"

finish "cli engine tests"
