#!/usr/bin/env bash
# `saccade experiment` on a small protocol (4 YCB objects in sets of 2, 2 learning moves, 1 test
# move): two seeds run as an aggregate (each in its own process, two at a time), one seed alone,
# and the paper's method. The outputs exist and hold together, the aggregate pools what the seeds
# wrote with Wilson intervals, a seed gives the same results alone as in the aggregate, the robot
# chooses, recognition runs again on a stored learning (the same trials with the same method), bad
# input is refused. With `once` (the sanitizer builds: the experiment's code under
# ASan, its figures checked by the release build) one seed alone runs, and bad input.
# Usage: cli_experiment_test.sh SACCADE_BINARY DATA_DIR [once] (skipped without the data)
set -u
saccade="$1"
data="${SACCADE_DATA_DIR:-$2}"
once=0
[ "${3:-}" = once ] && once=1
source "$(dirname "$0")/cli_common.sh"
ycb="$data/ycb"
skip_without "$ycb/003_cracker_box/textured.obj"
objects=003_cracker_box,004_sugar_box,005_tomato_soup_can,006_mustard_bottle
small=(--objects "$ycb" --select "$objects" --set-size 2 --learn-pushes 2 --test-pushes 1)
"$saccade" experiment "${small[@]}" --seed 3 --out "$work/one" >"$work/one.txt" 2>&1 ||
  fail "experiment --seed 3: $(tail -5 "$work/one.txt")"
for f in results.json table.md recognition.png confusion_peripheral.csv confusion_foveal_rbmf.csv \
  confusion_foveal_sff.csv objects.db scenes/learn_set_1.json scenes/test_set_2.json; do
  [ -s "$work/one/$f" ] || fail "experiment: missing $f"
done
grep -q "^learn  set 1/2" "$work/one.txt" || fail "no progress lines: $(head -3 "$work/one.txt")"
python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); assert d["tested"] == 4 and len(d["trials"]) == 24' \
  "$work/one/results.json" || fail "results.json of one seed is wrong"
if [ $once -eq 0 ]; then
"$saccade" experiment "${small[@]}" --seeds 3,4 --jobs 2 --out "$work/agg" >"$work/agg.txt" 2>&1 ||
  fail "experiment --seeds: $(tail -5 "$work/agg.txt")"
"$saccade" experiment "${small[@]}" --seed 3 --paper --out "$work/paper" >"$work/paper.txt" 2>&1 ||
  fail "experiment --paper: $(tail -5 "$work/paper.txt")"
for f in results.json table.md recognition.png confusion_peripheral.csv confusion_foveal_rbmf.csv \
  confusion_foveal_sff.csv objects.db scenes/learn_set_1.json scenes/test_set_2.json; do
  [ -s "$work/agg/seed-4/$f" ] || fail "experiment --seeds: missing seed-4/$f"
done
for f in aggregate.json table.md recognition.png; do
  [ -s "$work/agg/$f" ] || fail "experiment --seeds: missing $f"
done
grep -q "^seed 4 *recognise set 2/2" "$work/agg.txt" || fail "no progress lines per seed: $(head -3 "$work/agg.txt")"
python3 - "$work" <<'PY' || fail "results.json or aggregate.json is wrong, or a seed is not deterministic"
import json, math, sys
work = sys.argv[1]
load = lambda p: json.load(open(f"{work}/{p}"))
one, s3, s4, paper, agg = (load(p) for p in ("one/results.json", "agg/seed-3/results.json",
                                              "agg/seed-4/results.json", "paper/results.json", "agg/aggregate.json"))
reps = ("peripheral", "foveal_rbmf", "foveal_sff")
for d in (one, s3, s4, paper):
    assert d["protocol"]["objects"] == ["003_cracker_box", "004_sugar_box", "005_tomato_soup_can", "006_mustard_bottle"]
    assert d["tested"] == 4 and len(d["trials"]) == 4 * 2 * 3
    for rep in reps:
        rates = d["recognition_rate"][rep]
        assert len(rates) == 2 and all(0 <= r <= 1 for r in rates), rates
        for k in range(2):  # the rates are the trials' fractions
            n = sum(t["correct"] for t in d["trials"] if t["representation"] == rep and t["step"] == k)
            assert abs(rates[k] - n / 4) < 1e-9
    for t in d["trials"]:
        assert t["correct"] == (t["answer"] == t["truth"])
        assert t["chosen_by"] in ("robot", "teacher"), t
    # Every object is tested once; the robot chose most of them itself.
    initial = [t for t in d["trials"] if t["step"] == 0 and t["representation"] == "peripheral"]
    assert sorted(t["object"] for t in initial) == d["protocol"]["objects"], initial
    assert d["chosen_by"]["robot"] + d["chosen_by"]["teacher"] == 4
    assert d["chosen_by"]["robot"] == sum(t["chosen_by"] == "robot" for t in initial)
    assert d["idle_looks"]["no_object"] + d["idle_looks"]["tested_object"] == len(d["idle_looks"]["looks"])
    # The stages account for the wall time (in wall seconds, not a simulated head's move durations).
    total = sum(d["stage_seconds"].values())
    assert 0.9 * d["wall_seconds"] <= total <= d["wall_seconds"], (total, d["wall_seconds"], d["stage_seconds"])
assert sum(d["chosen_by"]["robot"] for d in (one, s4)) >= 4, (one["chosen_by"], s4["chosen_by"])
assert one["method"] == "saccade" and all(one["additions"].values())
assert paper["method"] == "paper" and not any(paper["additions"].values()) and len(paper["additions"]) >= 10
# The same seed alone and in the aggregate: the same results.
for d in (one, s3):
    d.pop("wall_seconds"); d.pop("stage_seconds")
assert one == s3, "seed 3 gave different results alone and in the aggregate"
# The aggregate pools the seeds' trials; each cell's interval is Wilson's.
assert agg["seeds"] == [3, 4] and agg["method"] == "saccade"
z = 1.959963984540054
for rep in reps:
    cells = agg["recognition_rate"][rep]
    assert len(cells) == 2
    for k, c in enumerate(cells):
        trials = [t for d in (s3, s4) for t in d["trials"] if t["representation"] == rep and t["step"] == k]
        n, right = len(trials), sum(t["correct"] for t in trials)
        assert c["trials"] == n == 8 and abs(c["rate"] - right / n) < 1e-12, (c, right, n)
        p = right / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        assert abs(c["low"] - max(0, centre - half)) < 1e-9 and abs(c["high"] - min(1, centre + half)) < 1e-9, c
        none = sum(t["answer"] == "none" for t in trials)
        assert agg["none_answers"][rep][k]["successes"] == none
    assert len(agg["features"][rep]) == 2
assert set(agg["per_object"]) == set(one["protocol"]["objects"])
PY
# Recognition again on a stored learning: the same method gives the same trials; another
# recognition (here without the fallback to unconfirmed views) recognises the same learned objects
# in the same arrangements.
"$saccade" experiment "${small[@]}" --seed 3 --learned "$work/one" --out "$work/again" >"$work/again.txt" 2>&1 ||
  fail "experiment --learned: $(tail -5 "$work/again.txt")"
[ -e "$work/again/objects.db" ] && fail "experiment --learned: wrote a database of its own"
grep -q "^learn " "$work/again.txt" && fail "experiment --learned: learned again: $(grep -m1 '^learn ' "$work/again.txt")"
"$saccade" experiment "${small[@]}" --seeds 3,4 --jobs 2 --without unconfirmed-views --learned "$work/agg" \
  --out "$work/agg-other" >"$work/agg-other.txt" 2>&1 || fail "experiment --seeds --learned: $(tail -5 "$work/agg-other.txt")"
python3 - "$work" <<'PY' || fail "recognition on a stored learning differs from the run that learned"
import json, sys
work = sys.argv[1]
load = lambda p: json.load(open(f"{work}/{p}"))
one, again = load("one/results.json"), load("again/results.json")
assert len(one["learned_facing_rad"]) == 4 and one["learned_from"] is None
assert again["learned_from"] == f"{work}/one/objects.db", again["learned_from"]
for d in (one, again):
    for key in ("wall_seconds", "stage_seconds", "learned_from"):
        d.pop(key)
assert one == again, [k for k in one if one[k] != again[k]]
for seed in (3, 4):
    learned, other = load(f"agg/seed-{seed}/results.json"), load(f"agg-other/seed-{seed}/results.json")
    assert learned["method"] == "saccade" and other["additions"]["unconfirmed-views"] is False
    assert other["learned"] == learned["learned"] and other["learned_facing_rad"] == learned["learned_facing_rad"]
    assert other["tested"] == 4 and len(other["trials"]) == 24
    # The same objects in the same arrangements, each recognised: its initial answers are those of
    # the run that learned (the fallback acts after a move only).
    initial = lambda d: [(t["object"], t["representation"], t["answer"]) for t in d["trials"] if t["step"] == 0]
    assert initial(other) == initial(learned), (initial(other), initial(learned))
    assert sum(t["correct"] for t in other["trials"]) >= 6, other["trials"]
assert not any("learn  set" in m for m in open(f"{work}/agg-other.txt"))
PY
expect_error "--learned without a run" "results.json: cannot be read" \
  "$saccade" experiment "${small[@]}" --seed 3 --learned "$work/nothing" --out "$work/c"
expect_error "--learned, another seed" "learned with seed 3, not 4" \
  "$saccade" experiment "${small[@]}" --seed 4 --learned "$work/one" --out "$work/c"
expect_error "--learned, views described otherwise" "learned with chroma-levels on, and this method has it off" \
  "$saccade" experiment "${small[@]}" --seed 3 --paper --learned "$work/one" --out "$work/c"
head -1 "$work/one/table.md" | grep -q "initial hypothesis | push 1" || fail "table.md: $(head -2 "$work/one/table.md")"
grep -q "| paper: foveal (RBMF) | 60 % | 95 %" "$work/agg/table.md" || fail "aggregate table.md: $(head -12 "$work/agg/table.md")"
fi
expect_error "unknown object" "no object folder 'teapot'" "$saccade" experiment --objects "$ycb" --select teapot --out "$work/c"
expect_error "objects folder missing" "not a folder" "$saccade" experiment --objects "$work/nothing" --out "$work/c"
expect_error "bad seed list" "'x' is not a seed" "$saccade" experiment "${small[@]}" --seeds 1,x --out "$work/c"
expect_error "a seed twice" "seed 1 comes twice" "$saccade" experiment "${small[@]}" --seeds 1,1 --out "$work/c"
expect_error "unknown addition" "no addition 'teleport' (there are near-hypothesis" \
  "$saccade" experiment "${small[@]}" --without teleport --out "$work/c"
expect_error "--seed and --seeds" "excludes" "$saccade" experiment "${small[@]}" --seed 1 --seeds 2 --out "$work/c"
if [ $failures -ne 0 ]; then
  echo "$failures failures"
  exit 1
fi
echo "experiment checks passed"
