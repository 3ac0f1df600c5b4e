#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang with ASan + UBSan) in build/fuzz and runs each one
# for a bounded time, starting from its corpus in tests/fuzz/corpus/<name>/. A crash, a sanitizer
# report or a parser that refuses a file without naming it stops the run with status 1 and the
# input saved in build/fuzz/findings/<name>/ (add it to a regression test, then to the corpus).
#   scripts/fuzz.sh [--seconds N] [--merge] [NAME...]
#     --seconds N  each fuzzer's run (default 30)
#     --merge      afterwards, add the new inputs that cover more to tests/fuzz/corpus/<name>/
set -euo pipefail
SACCADE_ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$SACCADE_ROOT/scripts/common.sh"
seconds=30
merge=0
names=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --merge) merge=1; shift ;;
    *) names+=("$1"); shift ;;
  esac
done
[[ ${#names[@]} -gt 0 ]] || names=(scene device_file calibration middlebury obj db_import)

build="$SACCADE_ROOT/build/fuzz"
mkdir -p "$build"
CC=clang CXX=clang++ SACCADE_TARGET=saccade_fuzzers saccade_build "$build" -DSACCADE_FUZZ=ON -DSACCADE_BUILD_UI=OFF \
  -DSACCADE_BUILD_TESTS=OFF -DSACCADE_BUILD_BENCHMARKS=OFF

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
for name in "${names[@]}"; do
  corpus="$SACCADE_ROOT/tests/fuzz/corpus/$name"
  [[ -d "$corpus" ]] || { echo "fuzz: no corpus $corpus" >&2; exit 1; }
  work="$build/work/$name"
  findings="$build/findings/$name"
  rm -rf "$work"
  mkdir -p "$work" "$findings"
  seeds=$(find "$corpus" -type f | wc -l)
  # New inputs go to $work, never into the repository's corpus (unless --merge).
  if "$build/tests/fuzz/fuzz_$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
       -artifact_prefix="$findings/" -print_final_stats=1 "$work" "$corpus" >"$build/fuzz_$name.log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/fuzz_$name.log")
    cov=$(grep -o 'cov: [0-9]*' "$build/fuzz_$name.log" | tail -1 | cut -d' ' -f2)
    echo "fuzz $name: ${seconds} s, ${runs:-?} inputs run, coverage ${cov:-?} edges; corpus $seeds seeds + $(find "$work" -type f | wc -l) new"
  elif grep -q "ERROR: libFuzzer: timeout" "$build/fuzz_$name.log" &&
       grep -q "in cv::FileStorage::Impl::open" "$build/fuzz_$name.log"; then
    # OpenCV 4.6's YAML parser never returns on some malformed files (README, "Fuzzing"); the ones
    # found are refused before it sees them, and a new one is reported, not counted.
    echo "fuzz $name: stopped by a known hang of OpenCV's YAML parser (cv::FileStorage::open), input in $findings/"
  else
    echo "fuzz $name: FAILED, input saved in $findings/" >&2
    # Not OpenCV's own log lines ("[ERROR:0@...] ... OpenJPEG2000: Stream too short"), which a
    # target that decodes images prints by the hundred and which hid the finding at stop 21.
    grep -vE '^\[(ERROR|WARN|INFO):[0-9]' "$build/fuzz_$name.log" |
      grep -E "ERROR|SUMMARY|fuzz: |runtime error|deadly signal" | head -20 >&2 || true
    status=1
  fi
  if [[ $merge -eq 1 ]]; then
    "$build/tests/fuzz/fuzz_$name" -merge=1 "$corpus" "$work" >"$build/fuzz_${name}_merge.log" 2>&1
    echo "fuzz $name: corpus now $(find "$corpus" -type f | wc -l) files"
  fi
done
exit $status
