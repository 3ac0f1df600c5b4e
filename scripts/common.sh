# Shared by scripts/run.sh and scripts/test.sh: configure and build one configuration.
#   saccade_build DIR [cmake options...]     (SACCADE_TARGET=T builds only target T)
saccade_build() {
  local dir="$1"
  shift
  cmake -S "$SACCADE_ROOT" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >"$dir.configure.log" 2>&1 || {
    cat "$dir.configure.log"
    echo "configure of $dir failed" >&2
    return 1
  }
  cmake --build "$dir" -j "$(nproc)" ${SACCADE_TARGET:+--target "$SACCADE_TARGET"}
}

# Runs a command under Xvfb when there is no X display (the simulator renders through GLX).
with_display() {
  if [[ -n "${DISPLAY:-}" ]]; then
    "$@"
  else
    xvfb-run -a -s "-screen 0 1280x800x24 -noreset" "$@"
  fi
}
