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
skip_without() {  # skip_without FILE: ends the test (passing) with a message when the real data is absent
  if [ ! -e "$1" ]; then
    echo "skipped: real data not found: $1"
    exit 0
  fi
}
