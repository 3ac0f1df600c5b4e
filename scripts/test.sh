#!/usr/bin/env bash
# Quick start, the tests: installs what is missing, then builds and runs the whole test suite in
# three configurations (under Xvfb when there is no display):
#   build/release  everything (engine, simulator, app)
#   build/engine   the engine alone: -DSACCADE_BUILD_UI=OFF -DSACCADE_BUILD_DEVICES=OFF
#   build/asan     everything with AddressSanitizer + UndefinedBehaviorSanitizer
#   scripts/test.sh [--quick]        --quick: only build/release
set -euo pipefail
SACCADE_ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$SACCADE_ROOT/scripts/common.sh"
quick=0
[[ "${1:-}" == "--quick" ]] && quick=1

"$SACCADE_ROOT/packaging/install-deps.sh"
mkdir -p "$SACCADE_ROOT/build"
export CTEST_OUTPUT_ON_FAILURE=1
summary=()
run_suite() {
  local name="$1"
  shift
  local start=$SECONDS
  echo "=== $name: build"
  saccade_build "$SACCADE_ROOT/build/$name" "$@"
  echo "=== $name: test"
  if [[ "$name" == asan ]]; then
    # Tests that open an OpenGL context: Mesa unloads its driver before LeakSanitizer reports, so
    # the driver's allocations show as "<unknown module>" and cannot be suppressed by name; these
    # tests run with ASan and UBSan but without leak detection. All others keep it.
    (cd "$SACCADE_ROOT/build/$name" && ctest -j 2 --timeout 600 -LE display)
    (cd "$SACCADE_ROOT/build/$name" && ASAN_OPTIONS="detect_leaks=0" with_display ctest -j 2 --timeout 600 -L display)
  else
    (cd "$SACCADE_ROOT/build/$name" && with_display ctest -j 2 --timeout 600)
  fi
  summary+=("$name: passed in $((SECONDS - start)) s")
}

run_suite release
if [[ $quick -eq 0 ]]; then
  run_suite engine -DSACCADE_BUILD_UI=OFF -DSACCADE_BUILD_DEVICES=OFF -DSACCADE_BUILD_BENCHMARKS=OFF
  export ASAN_OPTIONS="detect_leaks=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  run_suite asan -DSACCADE_SANITIZE=ON -DSACCADE_BUILD_BENCHMARKS=OFF
fi
printf '%s\n' "${summary[@]}"
