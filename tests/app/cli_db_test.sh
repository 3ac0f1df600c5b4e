#!/usr/bin/env bash
# End-to-end test of `saccade db`: learning from photographs (COIL-100), recognition, editing,
# export/import, and refusals of bad input.
# Usage: cli_db_test.sh SACCADE_BINARY DATA_DIR   (skipped without the data)
set -u
saccade="$1"
data="${SACCADE_DATA_DIR:-$2}"
source "$(dirname "$0")/cli_common.sh"
coil="$data/coil-100"
skip_without "$coil/obj1__0.png"
# Training views of objects 1-12 in the DIR/<label>/ layout (links, not copies).
for n in $(seq 1 12); do
  mkdir -p "$work/train/coil$n"
  for d in $(seq 0 20 340); do ln -s "$coil/obj${n}__$d.png" "$work/train/coil$n/"; done
done
db="$work/objects.db"
"$saccade" db learn-images --db "$db" --dir "$work/train" --words 200 >"$work/learn.txt" 2>&1 || fail "learn-images: $(cat "$work/learn.txt")"
grep -q "learned 216 views" "$work/learn.txt" || fail "learn-images did not learn 216 views: $(cat "$work/learn.txt")"
"$saccade" db list --db "$db" --json >"$work/list.json" || fail "list"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert len(d['objects'])==12 and d['vocabulary']==200, d" "$work/list.json" ||
  fail "list: not 12 objects with 200 words"
# Test views (10, 30, ... degrees) of objects 1-16, labelled coilN: 13-16 are unknown to the database.
mkdir -p "$work/test"
for n in $(seq 1 16); do for d in $(seq 10 20 350); do ln -s "$coil/obj${n}__$d.png" "$work/test/coil${n}__$d.png"; done; done
"$saccade" db recognize --db "$db" --dir "$work/test" --pattern '(coil[0-9]+)__[0-9]+\.png' --json >"$work/rec.json" 2>"$work/rec.err" ||
  fail "recognize: $(cat "$work/rec.err")"
python3 - "$work/rec.json" <<'PY' || fail "recognize results are wrong"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["images"] == 288 and d["known"]["images"] == 216 and d["unknown"]["images"] == 72, d["images"]
assert d["known"]["correct"] >= 0.95, d["known"]
assert d["unknown"]["rejected"] >= 0.5, d["unknown"]
assert sum(sum(r.values()) for r in d["confusion"].values()) == 288
assert all(a["answer"] == "unknown" or a["answer"].startswith("coil") for a in d["answers"])
assert all(len(a["nearest"]) >= 1 for a in d["answers"])
print("known %.3f, unknown rejected %.3f" % (d["known"]["correct"], d["unknown"]["rejected"]))
PY
# Editing.
"$saccade" db rename --db "$db" coil3 three >/dev/null || fail "rename"
"$saccade" db merge --db "$db" coil4 three >/dev/null || fail "merge"
"$saccade" db delete --db "$db" coil5 >/dev/null || fail "delete"
"$saccade" db show --db "$db" three --json --thumbnails "$work/thumbs" >"$work/show.json" || fail "show"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert len(d['views'])==36 and len(d['views'][0]['hue'])==32, len(d['views'])" "$work/show.json" ||
  fail "show: merged object lacks 36 views"
[ "$(ls "$work/thumbs" | wc -l)" -eq 36 ] || fail "show: not 36 thumbnails"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert len(d['objects'])==10, len(d['objects'])" <("$saccade" db list --db "$db" --json) ||
  fail "list after merge and delete: not 10 objects"
expect_error "rename to a taken name" "exists already" "$saccade" db rename --db "$db" three coil6
expect_error "unknown object" "no object named" "$saccade" db delete --db "$db" coil99
# Export and import.
"$saccade" db export --db "$db" --out "$work/three.json" three >/dev/null || fail "export"
"$saccade" db import --db "$work/other.db" --in "$work/three.json" >/dev/null || fail "import"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert [o['views'] for o in d['objects']]==[36], d" <("$saccade" db list --db "$work/other.db" --json) ||
  fail "import: not one object of 36 views"
expect_error "import twice" "exists already" "$saccade" db import --db "$work/other.db" --in "$work/three.json"
head -c 1000 "$work/three.json" >"$work/cut.json"
expect_error "truncated export file" "cut.json" "$saccade" db import --db "$work/other.db" --in "$work/cut.json"
# Bad databases are refused, named, and left unchanged.
echo "just text" >"$work/garbage.db"
cp "$work/garbage.db" "$work/garbage.before"
expect_error "garbage database" "garbage.db: not an SQLite database" "$saccade" db list --db "$work/garbage.db"
expect_error "garbage database (learn)" "not an SQLite database" "$saccade" db learn-images --db "$work/garbage.db" --dir "$work/train"
cmp -s "$work/garbage.db" "$work/garbage.before" || fail "garbage database was changed"
head -c 200000 "$db" >"$work/cut.db"
cp "$work/cut.db" "$work/cut.before"
expect_error "truncated database" "truncated" "$saccade" db learn-images --db "$work/cut.db" --dir "$work/train"
cmp -s "$work/cut.db" "$work/cut.before" || fail "truncated database was changed"
expect_error "missing database" "no such database" "$saccade" db list --db "$work/none.db"
# Bad photographs: named, and nothing is written.
mkdir -p "$work/bad/cup"
ln -s "$coil/obj1__0.png" "$work/bad/cup/a.png"
echo "not a png" >"$work/bad/cup/b.png"
expect_error "unreadable photograph" "b.png" "$saccade" db learn-images --db "$db" --dir "$work/bad"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert len(d['objects'])==10" <("$saccade" db list --db "$db" --json) ||
  fail "a failed learn-images changed the database"
expect_error "unreadable photograph, new database" "b.png" "$saccade" db learn-images --db "$work/new.db" --dir "$work/bad"
[ ! -e "$work/new.db" ] || fail "a failed learn-images left a new database behind"
mkdir -p "$work/nothing"
expect_error "no photographs" "no photographs found" "$saccade" db learn-images --db "$db" --dir "$work/nothing"
expect_error "pattern without a group" "needs a group" "$saccade" db recognize --db "$db" --dir "$work/test" --pattern 'coil.*'
expect_error "bad pattern" "--pattern" "$saccade" db recognize --db "$db" --dir "$work/test" --pattern '(coil'
if [ $failures -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
echo "all db command checks passed"
