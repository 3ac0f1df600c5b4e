#!/usr/bin/env bash
# Quick start, the tests: installs what is missing, then builds and runs the whole test suite in
# four configurations (under Xvfb when there is no display), and the fuzzers:
#   build/release  everything (engine, simulator, app), the soak test, and the Debian package
#                  (built, unpacked and run; then installed with apt on a clean Debian 12)
#   build/engine   the engine alone: -DSACCADE_BUILD_UI=OFF -DSACCADE_BUILD_DEVICES=OFF
#   build/asan     everything with AddressSanitizer + UndefinedBehaviorSanitizer
#   build/tsan     ThreadSanitizer over the tests of the multi-threaded code (tests/CMakeLists.txt)
#   build/fuzz     the libFuzzer targets (clang), each run for SACCADE_FUZZ_SECONDS (default 30)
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
    # Not the two COIL-100 evaluations (361 of the test-seconds here, clean-clone run at 2e47bf1):
    # cli.db runs the same vocabulary, image views, recognition and unknown threshold on COIL-100
    # photographs under ASan, and the evaluations run in the release and engine builds.
    (cd "$SACCADE_ROOT/build/$name" && ctest -j 2 --timeout 600 -LE display -E '^CoilRecognition[.]')
    # Not the learning test that teaches every YCB object (up to 50 sessions of 3 moves; 334 of 1,917
    # test-seconds of these tests under ASan, clean-clone run at a302937): the same session code
    # runs under ASan in the other learning tests, cli.experiment and the GUI tests, and that
    # test runs in the release build. With it, CI's whole run took 5,010 of its 5,400 s (stop 21).
    (cd "$SACCADE_ROOT/build/$name" && ASAN_OPTIONS="detect_leaks=0" with_display ctest -j 2 --timeout 600 -L display \
      -E '^LearningOnSimulatedYcbScenes[.]ConfirmsPreciseFeaturesAndAccumulatesMoreInTheFovea$')
  elif [[ "$name" == tsan ]]; then
    # Not the CLI tests, nor the two COIL-100 recognition tests: single-threaded, and 1,003 of the
    # 1,113 test-seconds of the engine and device tests under TSan (measured).
    (cd "$SACCADE_ROOT/build/$name" &&
      TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$SACCADE_ROOT/tests/sanitizers/tsan.supp" \
        with_display ctest -j 2 --timeout 1200 -LE app -E '^CoilRecognition[.]')
  else
    (cd "$SACCADE_ROOT/build/$name" && with_display ctest -j 2 --timeout 600)
  fi
  summary+=("$name: passed in $((SECONDS - start)) s")
}

run_suite release
if [[ $quick -eq 0 ]]; then
  # The engine alone: the release build's optimisation without its debug info, which it does not
  # need and which costs compile and link time.
  run_suite engine -DSACCADE_BUILD_UI=OFF -DSACCADE_BUILD_DEVICES=OFF -DSACCADE_BUILD_BENCHMARKS=OFF \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -DNDEBUG"
  export ASAN_OPTIONS="detect_leaks=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # ASan: the release build's -O2 (the same code as the tests it passed with) and -g1: the line
  # tables and function names its reports need, without the full debug info that made its build
  # 1,232 of its 2,667 s (clean-clone run at 2860f35, on 2 cores).
  run_suite asan -DSACCADE_SANITIZE=ON -DSACCADE_BUILD_BENCHMARKS=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
  unset ASAN_OPTIONS UBSAN_OPTIONS
  # TSan: -O1, as its documentation advises, and -g1: line tables and function names, which its
  # stack traces need, with less debug info to compile and link than -g.
  run_suite tsan -DSACCADE_TSAN=ON -DSACCADE_BUILD_BENCHMARKS=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
  start=$SECONDS
  echo "=== fuzz"
  "$SACCADE_ROOT/scripts/fuzz.sh" --seconds "${SACCADE_FUZZ_SECONDS:-30}"
  summary+=("fuzz: passed in $((SECONDS - start)) s")
fi
printf '%s\n' "${summary[@]}"
