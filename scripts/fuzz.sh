#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang with ASan + UBSan) and runs each one for a
# bounded time, as many at once as there are cores, starting from its corpus in
# tests/fuzz/corpus/<name>/. A crash, a sanitizer report or a parser that refuses a file without
# naming it stops the run with status 1 and the input saved in <build>/findings/<name>/ (add it
# to a regression test, then to the corpus).
#   scripts/fuzz.sh [--seconds N] [--jobs N] [--build DIR] [--build-only | --no-build] [--merge] [NAME...]
#     --seconds N  each fuzzer's run (default 30)
#     --jobs N     fuzzers run at once (default: the number of cores)
#     --build DIR  the build directory (default build/fuzz). scripts/test.sh passes build/asan,
#                  whose sanitizer build it shares: -DSACCADE_FUZZ=ON there gives the libraries
#                  libFuzzer's coverage and adds the targets.
#     --build-only, --no-build   only build them, or only run what is built
#     --merge      afterwards, add the new inputs that cover more to tests/fuzz/corpus/<name>/
set -euo pipefail
SACCADE_ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$SACCADE_ROOT/scripts/common.sh"
seconds=30
jobs=$(nproc)
build="$SACCADE_ROOT/build/fuzz"
do_build=1
do_run=1
merge=0
names=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --build-only) do_run=0; shift ;;
    --no-build) do_build=0; shift ;;
    --merge) merge=1; shift ;;
    *) names+=("$1"); shift ;;
  esac
done
[[ ${#names[@]} -gt 0 ]] || names=(scene device_file calibration middlebury obj db_import)

if [[ $do_build -eq 1 ]]; then
  mkdir -p "$build"
  if [[ "$build" == "$SACCADE_ROOT/build/fuzz" ]]; then
    # A build of its own: only what the fuzzers link.
    CC=clang CXX=clang++ SACCADE_TARGET=saccade_fuzzers saccade_build "$build" -DSACCADE_FUZZ=ON \
      -DSACCADE_BUILD_UI=OFF -DSACCADE_BUILD_TESTS=OFF -DSACCADE_BUILD_BENCHMARKS=OFF
  else
    SACCADE_TARGET=saccade_fuzzers saccade_build "$build"
  fi
fi
[[ $do_run -eq 1 ]] || exit 0

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

# Runs one fuzzer; its report line goes to $build/fuzz_$1.result, its status is the result.
run_one() {
  local name="$1"
  local corpus="$SACCADE_ROOT/tests/fuzz/corpus/$name"
  local work="$build/work/$name" findings="$build/findings/$name" log="$build/fuzz_$name.log"
  local result="$build/fuzz_$name.result"
  rm -rf "$work"
  mkdir -p "$work" "$findings"
  local seeds
  seeds=$(find "$corpus" -type f | wc -l)
  # New inputs go to $work, never into the repository's corpus (unless --merge).
  if "$build/tests/fuzz/fuzz_$name" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
       -artifact_prefix="$findings/" -print_final_stats=1 "$work" "$corpus" >"$log" 2>&1; then
    local runs cov
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
    echo "fuzz $name: ${seconds} s, ${runs:-?} inputs run, coverage ${cov:-?} edges; corpus $seeds seeds + $(find "$work" -type f | wc -l) new" >"$result"
  elif grep -q "ERROR: libFuzzer: timeout" "$log" && grep -q "in cv::FileStorage::Impl::open" "$log"; then
    # OpenCV 4.6's YAML parser never returns on some malformed files (docs/testing.md, Fuzzing);
    # the ones found are refused before it sees them, and a new one is reported, not counted.
    echo "fuzz $name: stopped by a known hang of OpenCV's YAML parser (cv::FileStorage::open), input in $findings/" >"$result"
  else
    {
      echo "fuzz $name: FAILED, input saved in $findings/"
      # Not OpenCV's own log lines ("[ERROR:0@...] ... OpenJPEG2000: Stream too short"), which a
      # target that decodes images prints by the hundred and which would hide the finding.
      grep -vE '^\[(ERROR|WARN|INFO):[0-9]' "$log" | grep -E "ERROR|SUMMARY|fuzz: |runtime error|deadly signal" | head -20 || true
    } >"$result"
    return 1
  fi
  if [[ $merge -eq 1 ]]; then
    "$build/tests/fuzz/fuzz_$name" -merge=1 "$corpus" "$work" >"$build/fuzz_${name}_merge.log" 2>&1
    echo "fuzz $name: corpus now $(find "$corpus" -type f | wc -l) files" >>"$result"
  fi
}

for name in "${names[@]}"; do
  [[ -d "$SACCADE_ROOT/tests/fuzz/corpus/$name" ]] || { echo "fuzz: no corpus tests/fuzz/corpus/$name" >&2; exit 1; }
  [[ -x "$build/tests/fuzz/fuzz_$name" ]] || { echo "fuzz: $build/tests/fuzz/fuzz_$name is not built" >&2; exit 1; }
done
# Each fuzzer is one process on one core: `jobs` of them at a time.
for name in "${names[@]}"; do
  rm -f "$build/fuzz_$name.result"
  while [[ $(jobs -rp | wc -l) -ge $jobs ]]; do wait -n || true; done
  run_one "$name" &
done
wait
status=0
for name in "${names[@]}"; do
  if [[ ! -s "$build/fuzz_$name.result" ]]; then
    echo "fuzz $name: FAILED, no result (see $build/fuzz_$name.log)" >&2
    status=1
  elif grep -q FAILED "$build/fuzz_$name.result"; then
    cat "$build/fuzz_$name.result" >&2
    status=1
  else
    cat "$build/fuzz_$name.result"
  fi
done
exit $status
