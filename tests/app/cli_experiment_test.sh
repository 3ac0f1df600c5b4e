#!/usr/bin/env bash
# `saccade experiment` on a small protocol (4 YCB objects in sets of 2, 2 learning moves, 1 test
# move): its outputs exist and hold together, the same seed gives the same results, bad input is
# refused. Usage: cli_experiment_test.sh SACCADE_BINARY DATA_DIR (skipped without the data)
set -u
saccade="$1"
data="${SACCADE_DATA_DIR:-$2}"
source "$(dirname "$0")/cli_common.sh"
ycb="$data/ycb"
skip_without "$ycb/003_cracker_box/textured.obj"
objects=003_cracker_box,004_sugar_box,005_tomato_soup_can,006_mustard_bottle
for run in a b; do
  "$saccade" experiment --objects "$ycb" --select "$objects" --set-size 2 --learn-pushes 2 --test-pushes 1 \
    --seed 3 --out "$work/$run" >"$work/$run.txt" 2>&1 || fail "experiment $run: $(tail -5 "$work/$run.txt")"
done
for f in results.json table.md recognition.png confusion_peripheral.csv confusion_foveal_rbmf.csv \
  confusion_foveal_sff.csv objects.db scenes/learn_set_1.json scenes/test_set_2.json; do
  [ -s "$work/a/$f" ] || fail "experiment: missing $f"
done
grep -q "^learn  set 1/2" "$work/a.txt" || fail "no progress lines: $(head -3 "$work/a.txt")"
python3 - "$work/a/results.json" "$work/b/results.json" <<'PY' || fail "results.json is wrong or not deterministic"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert a["protocol"]["objects"] == ["003_cracker_box", "004_sugar_box", "005_tomato_soup_can", "006_mustard_bottle"]
for rep in ("peripheral", "foveal_rbmf", "foveal_sff"):
    rates = a["recognition_rate"][rep]
    assert len(rates) == 2 and all(0 <= r <= 1 for r in rates), rates
    assert a["features_after_last_push"][rep] >= 0
assert a["tested"] == 4 and len(a["trials"]) == 4 * 2 * 3
for t in a["trials"]:
    assert t["correct"] == (t["answer"] == t["truth"])
# The rates are the trials' fractions.
for rep in ("peripheral", "foveal_rbmf", "foveal_sff"):
    for k in range(2):
        n = sum(t["correct"] for t in a["trials"] if t["representation"] == rep and t["step"] == k)
        assert abs(a["recognition_rate"][rep][k] - n / 4) < 1e-9
# The stages account for the wall time (in wall seconds, not a simulated head's move durations).
for d in (a, b):
    total = sum(d["stage_seconds"].values())
    assert 0.9 * d["wall_seconds"] <= total <= d["wall_seconds"], (total, d["wall_seconds"], d["stage_seconds"])
    assert all(s >= 0 for s in d["stage_seconds"].values()), d["stage_seconds"]
for d in (a, b):
    d.pop("wall_seconds"); d.pop("stage_seconds")
assert a == b, "the same seed gave different results"
PY
head -1 "$work/a/table.md" | grep -q "initial hypothesis | push 1" || fail "table.md: $(head -2 "$work/a/table.md")"
expect_error "unknown object" "no object folder 'teapot'" "$saccade" experiment --objects "$ycb" --select teapot --out "$work/c"
expect_error "objects folder missing" "not a folder" "$saccade" experiment --objects "$work/nothing" --out "$work/c"
if [ $failures -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
echo "experiment checks passed"
