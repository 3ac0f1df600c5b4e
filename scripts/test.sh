#!/usr/bin/env bash
# Quick start, the tests: installs what is missing, then builds and runs the whole test suite in
# four configurations (under Xvfb when there is no display), and the fuzzers:
#   build/release  everything (engine, simulator, app; GCC), the soak test, and the Debian package
#                  (built, unpacked and run; then installed with apt on a clean Debian 12)
#   build/engine   the engine alone: -DSACCADE_BUILD_UI=OFF -DSACCADE_BUILD_DEVICES=OFF
#   build/asan     everything with AddressSanitizer + UndefinedBehaviorSanitizer (clang), and the
#                  libFuzzer targets (tests/fuzz), each run for SACCADE_FUZZ_SECONDS (default 30)
#   build/tsan     ThreadSanitizer (clang) over the tests of the multi-threaded code (tests/CMakeLists.txt)
# At its end (also when a stage fails) it prints each stage's build and test seconds and the ten
# slowest tests; build/test-times.tsv and the stages' junit-*.xml keep them.
#   scripts/test.sh [--quick]        --quick: only build/release
set -euo pipefail
SACCADE_ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$SACCADE_ROOT/scripts/common.sh"
quick=0
[[ "${1:-}" == "--quick" ]] && quick=1

"$SACCADE_ROOT/packaging/install-deps.sh"
mkdir -p "$SACCADE_ROOT/build"
export CTEST_OUTPUT_ON_FAILURE=1
times="$SACCADE_ROOT/build/test-times.tsv"
: >"$times"

# The release and engine builds compile the engine and its tests with the same flags: the
# compiler cache (in build/, started empty in a fresh clone) gives the second the objects the
# first made. Depend mode hashes what the compiler's own dependency file lists instead of running
# the preprocessor once more; the build directory is not part of the key.
export CCACHE_DIR="$SACCADE_ROOT/build/ccache" CCACHE_DEPEND=1 CCACHE_NOHASHDIR=1 CCACHE_MAXSIZE=4G
cached=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

stage_name="" stage_start=0 stage_build="" stage_junit=()
stage_begin() {
  stage_name="$1" stage_start=$SECONDS stage_build="" stage_junit=()
  echo "=== $stage_name: build"
}
stage_built() {
  stage_build=$((SECONDS - stage_start))
  echo "=== $stage_name: test"
}
stage_end() {
  [[ -n "$stage_name" ]] || return 0
  [[ -n "$stage_build" ]] || stage_build=$((SECONDS - stage_start))  # it stopped in its build
  printf '%s\t%s\t%s' "$stage_name" "$stage_build" "$((SECONDS - stage_start - stage_build))" >>"$times"
  [[ ${#stage_junit[@]} -eq 0 ]] || printf '\t%s' "${stage_junit[@]}" >>"$times"
  printf '\n' >>"$times"
  stage_name=""
}
# ctest in the stage's build directory (--display: under Xvfb when there is no display), its
# results in a JUnit file of the stage.
stage_ctest() {
  local display=()
  if [[ "$1" == --display ]]; then
    display=(with_display)
    shift
  fi
  local dir="$SACCADE_ROOT/build/$stage_name"
  local junit="$dir/junit-$((${#stage_junit[@]} + 1)).xml"
  stage_junit+=("$junit")
  (cd "$dir" && "${display[@]}" ctest --output-junit "$junit" "$@")
}
# At the end, and when a stage fails (which then reports how far it got).
trap 'stage_end; python3 "$SACCADE_ROOT/scripts/test_report.py" "$times" --slowest 10 || true' EXIT

stage_begin release
saccade_build "$SACCADE_ROOT/build/release" "${cached[@]}"
stage_built
stage_ctest --display -j 2 --timeout 600
stage_end

if [[ $quick -eq 0 ]]; then
  stage_begin engine
  saccade_build "$SACCADE_ROOT/build/engine" "${cached[@]}" -DSACCADE_BUILD_UI=OFF -DSACCADE_BUILD_DEVICES=OFF \
    -DSACCADE_BUILD_BENCHMARKS=OFF
  stage_built
  # Not the two COIL-100 evaluations: the release build ran them, on the same objects.
  stage_ctest -j 2 --timeout 600 -E '^CoilRecognition[.]'
  stage_end

  # ASan + UBSan, with the fuzzers' coverage: one build for the sanitizer suite and the fuzzers.
  export ASAN_OPTIONS="detect_leaks=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  stage_begin asan
  CC=clang CXX=clang++ saccade_build "$SACCADE_ROOT/build/asan" -DSACCADE_SANITIZE=ON -DSACCADE_FUZZ=ON \
    -DSACCADE_BUILD_BENCHMARKS=OFF
  stage_built
  # Not the two COIL-100 evaluations: cli.db runs the same vocabulary, image views, recognition
  # and unknown threshold on COIL-100 photographs here, and the evaluations run in the release
  # build.
  stage_ctest -j 2 --timeout 600 -LE display -E '^CoilRecognition[.]'
  # Tests that open an OpenGL context: Mesa unloads its driver before LeakSanitizer reports, so
  # the driver's allocations show as "<unknown module>" and cannot be suppressed by name; these
  # tests run with ASan and UBSan but without leak detection. All others keep it.
  # Not the tests that score a stage or the simulated teacher against ground truth over many
  # scenes (the learning test that teaches every YCB object; perception, gaze, validation,
  # recognition and the moved segment on the YCB scenes; the session's finding and placing of a
  # shown object, and the teacher's keeping it in view and showing it in full): the code they
  # score runs here in every session of the other learning tests, the other shown-object tests,
  # cli.experiment and the window tests, and the release build runs them.
  ASAN_OPTIONS="detect_leaks=0" stage_ctest --display -j 2 --timeout 600 -L display \
    -E '^(LearningOnSimulatedYcbScenes[.]ConfirmsPrecise|(Perception|Gaze|Validation|Recognition|MovedSegment)OnSimulatedYcbScenes[.]|ShowingObjects[.](AShownObjectIsPlaced|AnObjectWithoutAHypothesis|TheSimulatedTeacher))'
  stage_end
  unset ASAN_OPTIONS UBSAN_OPTIONS

  stage_begin fuzz
  stage_built  # with build/asan
  "$SACCADE_ROOT/scripts/fuzz.sh" --build "$SACCADE_ROOT/build/asan" --no-build --seconds "${SACCADE_FUZZ_SECONDS:-30}"
  stage_end

  # TSan: -O1, as its documentation advises.
  stage_begin tsan
  CC=clang CXX=clang++ saccade_build "$SACCADE_ROOT/build/tsan" -DSACCADE_TSAN=ON -DSACCADE_BUILD_BENCHMARKS=OFF \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
  stage_built
  # Not the CLI tests, nor the two COIL-100 recognition tests: single-threaded (the release and
  # ASan builds run them).
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$SACCADE_ROOT/tests/sanitizers/tsan.supp" \
    stage_ctest --display -j 2 --timeout 1200 -LE app -E '^CoilRecognition[.]'
  stage_end
fi
