#!/usr/bin/env bash
# scripts/fetch-data.sh against a mirror this test makes: per-object YCB archives in the
# publisher's layout (<object>_google_16k.tgz holding <object>/google_16k/textured.*) built from
# built-in objects; a COIL-100 and a Middlebury archive and an opencv-doc package of a few files;
# served on 127.0.0.1 with byte ranges (tests/data/mirror_server.py) and from a folder. A cut
# download is resumed, in the same run and in the next; a damaged archive and a file whose
# checksum differs from the list are refused and leave what was installed before as it was.
# Usage: fetch_data_test.sh SOURCE_DIR SACCADE_TEST_OBJECT
set -u
source_dir="$1"
test_object="$2"
source "$source_dir/tests/app/cli_common.sh"
fetch="$source_dir/scripts/fetch-data.sh"
here="$source_dir/tests/data"

# The publisher's layout, from two built-in objects.
mkdir -p "$work/up" "$work/mirror"
for name in soup_can tea_box; do
  "$test_object" write "$name" "$work/up/$name/google_16k" || fail "cannot write the built-in $name"
  echo "unused by the program" >"$work/up/$name/google_16k/nontextured.ply"
  tar -czf "$work/mirror/${name}_google_16k.tgz" -C "$work/up" "$name"
done
# The checksums of the program's layout (what the conversion must give).
for name in soup_can tea_box; do
  for f in textured.obj textured.mtl texture_map.png; do
    echo "$(sha256sum <"$work/up/$name/google_16k/$f" | cut -d' ' -f1)  ycb/$name/$f"
  done
done >"$work/sums"
# COIL-100 and Middlebury archives in their publishers' layouts, with files the program does not read.
python3 - "$work" <<'PY' || fail "cannot make the zip archives"
import os, sys, zipfile
work = sys.argv[1]
def data(name):  # distinct bytes per file; the conversion copies them unchanged
    return ("%s\n" % name).encode() * 50
with zipfile.ZipFile(os.path.join(work, "mirror", "coil-100.zip"), "w") as z:
    z.writestr("coil-100/convertGroupppm2png.pl", b"#!/usr/bin/perl\n")
    for deg in range(0, 360, 5):
        z.writestr("coil-100/obj1__%d.png" % deg, data("obj1__%d" % deg))
with zipfile.ZipFile(os.path.join(work, "mirror", "MiddEval3-data-Q.zip"), "w") as z:
    for f in ["im0.png", "im1.png", "calib.txt"]:
        z.writestr("MiddEval3/trainingQ/Teddy/" + f, data("Teddy/" + f))
    z.writestr("MiddEval3/testQ/Australia/im0.png", data("Australia"))
with zipfile.ZipFile(os.path.join(work, "mirror", "MiddEval3-GT0-Q.zip"), "w") as z:
    for f in ["disp0GT.pfm", "mask0nocc.png"]:
        z.writestr("MiddEval3/trainingQ/Teddy/" + f, data("Teddy/" + f))
with open(os.path.join(work, "sums"), "a") as sums:
    import hashlib
    for deg in range(0, 360, 10):
        sums.write("%s  coil-100/obj1__%d.png\n" % (hashlib.sha256(data("obj1__%d" % deg)).hexdigest(), deg))
    for f in ["im0.png", "im1.png", "calib.txt", "disp0GT.pfm", "mask0nocc.png"]:
        sums.write("%s  middlebury/Teddy/%s\n" % (hashlib.sha256(data("Teddy/" + f)).hexdigest(), f))
PY

# Debian's opencv-doc package, with the chessboard pairs where the real one has them.
deb_root="$work/deb/opencv-doc"
mkdir -p "$deb_root/DEBIAN" "$deb_root/usr/share/doc/opencv-doc/examples/data"
printf 'Package: opencv-doc\nVersion: 4.6.0+dfsg-12\nArchitecture: all\nMaintainer: test <test@localhost>\nDescription: test\n' \
  >"$deb_root/DEBIAN/control"
for f in stereo_calib.xml left01.jpg right01.jpg; do
  echo "chessboard $f" >"$deb_root/usr/share/doc/opencv-doc/examples/data/$f"
  echo "$(sha256sum <"$deb_root/usr/share/doc/opencv-doc/examples/data/$f" | cut -d' ' -f1)  opencv-stereo-calib/$f" >>"$work/sums"
done
echo "not a chessboard" >"$deb_root/usr/share/doc/opencv-doc/examples/data/aloeL.jpg"
dpkg-deb --build --root-owner-group "$deb_root" "$work/mirror/opencv-doc_4.6.0+dfsg-12_all.deb" >/dev/null ||
  fail "cannot build the opencv-doc package"

server_pid=""
start_server() {  # start_server FOLDER [faults...]: serves FOLDER; sets $url
  stop_server
  rm -f "$work/port"
  python3 "$here/mirror_server.py" "$1" "$work/port" "$work/requests.log" "${@:2}" &
  server_pid=$!
  for _ in $(seq 1 100); do
    [ -s "$work/port" ] && break
    sleep 0.05
  done
  [ -s "$work/port" ] || { fail "the mirror did not start"; exit 1; }
  url="http://127.0.0.1:$(cat "$work/port")"
}
stop_server() {
  if [ -n "$server_pid" ]; then
    kill "$server_pid" 2>/dev/null
    wait "$server_pid" 2>/dev/null
    server_pid=""
  fi
}
trap 'stop_server; rm -rf "$work"' EXIT
installed_ok() {  # installed_ok DATA NAME: the converted object is the built-in one
  "$test_object" check "$2" "$1/ycb/$2" >"$work/check.txt" 2>&1 || fail "$1/ycb/$2 is not the built-in $2: $(cat "$work/check.txt")"
}

# 1. A download cut halfway is resumed in the same run; the result is the program's layout.
archive_size=$(stat -c %s "$work/mirror/soup_can_google_16k.tgz")
half=$((archive_size / 2))
start_server "$work/mirror" --cut "soup_can_google_16k.tgz=$half"
data="$work/data"
"$fetch" --from "$url" --only ycb --objects soup_can,tea_box --checksums "$work/sums" "$data" >"$work/out1.txt" 2>&1 ||
  fail "fetch from the mirror failed: $(cat "$work/out1.txt")"
installed_ok "$data" soup_can
installed_ok "$data" tea_box
[ "$(ls "$data/ycb/soup_can")" = "$(printf 'texture_map.png\ntextured.mtl\ntextured.obj')" ] ||
  fail "the converted folder holds other files: $(ls "$data/ycb/soup_can")"
grep -qx "soup_can_google_16k.tgz bytes=$half-" "$work/requests.log" ||
  fail "the cut download was not resumed at byte $half: $(cat "$work/requests.log")"
grep -q "resuming at $half bytes" "$work/out1.txt" || fail "the resumption is not reported: $(cat "$work/out1.txt")"
grep -q "ycb/soup_can: installed (3 files as recorded)" "$work/out1.txt" || fail "no report of the checked files: $(cat "$work/out1.txt")"
[ ! -e "$data/.downloads" ] || fail "the downloads folder is left behind: $(ls -a "$data/.downloads")"
ls -d "$data"/.staging.* >/dev/null 2>&1 && fail "a staging folder is left behind"

# 2. A file whose checksum differs from the list is refused; the object installed before stays.
cp -r "$work/up/soup_can" "$work/bad_up"
python3 - "$work/bad_up/google_16k/texture_map.png" <<'PY'
import sys
p = sys.argv[1]
b = bytearray(open(p, "rb").read())
b[-20] ^= 0xFF  # inside the last chunk's data: a valid archive, a different texture
open(p, "wb").write(bytes(b))
PY
mkdir -p "$work/bad_mirror/tmp"
mv "$work/bad_up" "$work/bad_mirror/tmp/soup_can"
tar -czf "$work/bad_mirror/soup_can_google_16k.tgz" -C "$work/bad_mirror/tmp" soup_can
start_server "$work/bad_mirror"
if "$fetch" --from "$url" --only ycb --objects soup_can --checksums "$work/sums" "$data" >"$work/out2.txt" 2>&1; then
  fail "a texture with another checksum was accepted"
fi
grep -q "ycb/soup_can/texture_map.png has checksum" "$work/out2.txt" || fail "the refusal does not name the file: $(cat "$work/out2.txt")"
installed_ok "$data" soup_can

# 3. A damaged archive (a truncated file served whole) is refused and removed for the next run.
head -c "$half" "$work/mirror/tea_box_google_16k.tgz" >"$work/bad_mirror/tea_box_google_16k.tgz"
if "$fetch" --from "$url" --only ycb --objects tea_box --checksums "$work/sums" "$data" >"$work/out3.txt" 2>&1; then
  fail "a damaged archive was accepted"
fi
grep -q "tea_box_google_16k.tgz: the downloaded archive is damaged" "$work/out3.txt" ||
  fail "the damaged archive is not named: $(cat "$work/out3.txt")"
[ ! -e "$data/.downloads/tea_box_google_16k.tgz" ] || fail "the damaged archive was kept"
installed_ok "$data" tea_box

# 4. A download cut on every attempt stops with what it kept, and the next run resumes it.
data2="$work/data2"
slice=$((archive_size / 5))
start_server "$work/mirror" --cut-every "soup_can_google_16k.tgz=$slice"
: >"$work/requests.log"
if "$fetch" --from "$url" --only ycb --objects soup_can --checksums "$work/sums" "$data2" >"$work/out4.txt" 2>&1; then
  fail "a download cut on every attempt succeeded"
fi
grep -q "run the script again to resume" "$work/out4.txt" || fail "the cut download's message: $(cat "$work/out4.txt")"
kept=$(stat -c %s "$data2/.downloads/soup_can_google_16k.tgz.part" 2>/dev/null || echo 0)
[ "$kept" -eq $((3 * slice)) ] || fail "kept $kept bytes of the cut download, expected $((3 * slice))"
start_server "$work/mirror"
"$fetch" --from "$url" --only ycb --objects soup_can --checksums "$work/sums" "$data2" >"$work/out5.txt" 2>&1 ||
  fail "the next run did not complete the download: $(cat "$work/out5.txt")"
grep -qx "soup_can_google_16k.tgz bytes=$kept-" "$work/requests.log" || fail "the next run did not resume at $kept: $(cat "$work/requests.log")"
installed_ok "$data2" soup_can
stop_server

# 5. A folder as the mirror; COIL-100 and Middlebury in their publishers' layouts.
"$fetch" --from "$work/mirror" --only coil --checksums "$work/sums" "$data2" >"$work/out6.txt" 2>&1 ||
  fail "COIL-100 from a folder failed: $(cat "$work/out6.txt")"
[ "$(ls "$data2/coil-100" | wc -l)" -eq 36 ] || fail "COIL-100: $(ls "$data2/coil-100" | wc -l) views, expected the 36 every 10 degrees"
[ -f "$data2/coil-100/obj1__350.png" ] && [ ! -e "$data2/coil-100/obj1__5.png" ] || fail "COIL-100: not the views every 10 degrees"
grep -q "coil-100: installed (36 files as recorded)" "$work/out6.txt" || fail "COIL-100's report: $(cat "$work/out6.txt")"
"$fetch" --from "$work/mirror" --only middlebury --checksums "$work/sums" "$data2" >"$work/out7.txt" 2>&1 ||
  fail "Middlebury from a folder failed: $(cat "$work/out7.txt")"
[ "$(ls "$data2/middlebury")" = Teddy ] || fail "Middlebury: $(ls "$data2/middlebury"), expected the training scene alone"
grep -q "middlebury/Teddy: installed (5 files as recorded)" "$work/out7.txt" || fail "Middlebury's report: $(cat "$work/out7.txt")"

"$fetch" --from "$work/mirror" --only chessboard --checksums "$work/sums" "$data2" >"$work/out8.txt" 2>&1 ||
  fail "the chessboard pairs from a folder failed: $(cat "$work/out8.txt")"
[ "$(ls "$data2/opencv-stereo-calib" | tr '\n' ' ')" = "left01.jpg right01.jpg stereo_calib.xml " ] ||
  fail "the chessboard pairs: $(ls "$data2/opencv-stereo-calib")"

# 6. Bad command lines and a missing file.
expect_error "unknown data set" "not ycb, coil, middlebury or chessboard" "$fetch" --only pictures "$data2"
expect_error "object not on record" "not a YCB object" "$fetch" --from "$work/mirror" --only ycb --objects no_such --checksums "$work/sums" "$data2"
expect_error "missing file on the mirror" "cannot be downloaded" "$fetch" --from "$work/up" --only coil --checksums "$work/sums" "$data2"
[ "$(ls "$data2/coil-100" | wc -l)" -eq 36 ] || fail "a failed fetch changed the installed COIL-100"
# A server that cannot be reached (nothing listens on port 1): said once, not for every object.
expect_error "unreachable server" "cannot reach the server" "$fetch" --from "http://127.0.0.1:1" --only ycb \
  --objects soup_can,tea_box --checksums "$work/sums" "$data2"
[ "$(grep -c "cannot reach" "$work/err.txt")" -eq 1 ] || fail "an unreachable server is reported per object: $(cat "$work/err.txt")"

finish "fetch-data tests"
