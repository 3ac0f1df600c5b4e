# Shared by the CLI tests (sourced): a scratch folder removed on exit, failure counting, and a
# check that a command fails with a given message.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
expect_error() {  # expect_error "what" "substring of the message" command...
  local what="$1" needle="$2"
  shift 2
  if "$@" >"$work/err.txt" 2>&1; then
    fail "$what: accepted"
  elif ! grep -q -- "$needle" "$work/err.txt"; then
    fail "$what: message lacks '$needle': $(cat "$work/err.txt")"
  fi
}
# The real data (../shared/data/README.md): where the program looks for it when the build names no
# directory (saccade --version says which).
if [ -n "${data+set}" ] && [ -z "$data" ] && [ -n "${saccade:-}" ]; then
  data=$("$saccade" --version 2>/dev/null | sed -n 's/^data: //p' | sed 's/ (.*)$//')
fi
# A test that needs it and does not find it ends with ctest's skip code (SKIP_RETURN_CODE 77 in
# tests/CMakeLists.txt), saying how to get it.
skip_code=77
data_hint="fetch it with scripts/fetch-data.sh, or set SACCADE_DATA_DIR to where it is"
skip_without() {  # skip_without FILE: ends the test as skipped when the real data is absent
  if [ ! -e "$1" ]; then
    echo "skipped: real data not found: $1 ($data_hint)"
    exit "$skip_code"
  fi
}
# A test whose other parts run without the data: note_skipped WHAT records a part left out, and
# finish NAME ends the test (failed, skipped when a part was left out, or passed).
skipped_parts=()
note_skipped() {
  echo "skipped: real data not found: $1 ($data_hint)"
  skipped_parts+=("$1")
}
finish() {
  if [ "$failures" -ne 0 ]; then
    echo "$1: $failures failed"
    exit 1
  fi
  if [ ${#skipped_parts[@]} -ne 0 ]; then
    echo "$1: the rest passed; skipped without the real data: ${skipped_parts[*]}"
    exit "$skip_code"
  fi
  echo "$1: all passed"
  exit 0
}
