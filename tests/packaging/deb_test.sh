#!/usr/bin/env bash
# The Debian package: builds it with CPack from this build, unpacks it (dpkg-deb -x) into a scratch
# directory and runs the unpacked program from there: `saccade --version` must find the unpacked
# assets (not the source tree's), and `saccade move` must read the unpacked head and scene. Checks
# the control fields, that every shared library the program needs is a declared dependency, the
# desktop entry (desktop-file-validate; its Exec and Icon exist), the udev rule and the manual page
# (a section for every subcommand, rendered by man without warnings).
#   tests/packaging/deb_test.sh BUILD_DIR VERSION SCRATCH
set -euo pipefail
build="$1"
version="$2"
scratch="$3"
fail() { echo "FAIL: $*" >&2; exit 1; }

rm -rf "$scratch"
mkdir -p "$scratch"
(cd "$build" && cpack -G DEB -B "$scratch/pkg" >"$scratch/cpack.log" 2>&1) || { cat "$scratch/cpack.log"; fail "cpack"; }
deb="$scratch/pkg/saccade_${version}_amd64.deb"
[[ -f "$deb" ]] || fail "no $deb (cpack wrote: $(ls "$scratch/pkg"))"
echo "package: $deb ($(stat -c %s "$deb") bytes)"

field() { dpkg-deb -f "$deb" "$1"; }
[[ "$(field Package)" == saccade ]] || fail "Package: $(field Package)"
[[ "$(field Version)" == "$version" ]] || fail "Version: $(field Version)"
[[ "$(field Architecture)" == "$(dpkg --print-architecture)" ]] || fail "Architecture: $(field Architecture)"
depends=$(field Depends)
[[ -n "$depends" ]] || fail "no Depends"
echo "Depends: $depends"

root="$scratch/root"
dpkg-deb -x "$deb" "$root"
for f in usr/bin/saccade usr/share/applications/saccade.desktop usr/share/icons/hicolor/scalable/apps/saccade.svg \
         usr/share/icons/hicolor/48x48/apps/saccade.png usr/share/icons/hicolor/256x256/apps/saccade.png \
         usr/lib/udev/rules.d/70-saccade.rules usr/share/man/man1/saccade.1.gz \
         usr/share/saccade/assets/head/head.urdf usr/share/saccade/assets/head/foveal_stereo.yml \
         usr/share/saccade/assets/scenes/default.json; do
  [[ -f "$root/$f" ]] || fail "the package lacks /$f"
done
[[ -x "$root/usr/bin/saccade" ]] || fail "/usr/bin/saccade is not executable"
sections=$(readelf -S "$root/usr/bin/saccade")
if grep -q "\.debug_info" <<<"$sections"; then fail "/usr/bin/saccade is not stripped"; fi

# Every library the program loads comes from a package named in Depends.
needed=$(readelf -d "$root/usr/bin/saccade" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
[[ -n "$needed" ]] || fail "readelf found no NEEDED library in /usr/bin/saccade"
declared=$(printf '%s\n' "$depends" | tr ',|' '\n\n' | sed -e 's/(.*)//' -e 's/ //g' -e '/^$/d' | sort -u)
# ldd resolves the whole tree, which must all be found. Its lines are "soname => path (address)",
# or "path (address)" for the dynamic loader, which a binary may name in NEEDED as well.
ldd_out=$(ldd "$root/usr/bin/saccade") || fail "ldd /usr/bin/saccade: $ldd_out"
declare -A resolved
while read -r first second third _; do
  if [[ "$second" == "=>" ]]; then
    [[ -n "$third" && -e "$third" ]] || fail "ldd: $first not found ($first $second $third)"
    resolved[$first]=$third
  elif [[ "$first" == /* ]]; then
    resolved[$(basename "$first")]=$first
  fi
done <<<"$ldd_out"
# Only the binary's own NEEDED entries must be declared (asking dpkg about the hundreds of others
# took two minutes).
checked=0
while read -r lib; do
  path=${resolved[$lib]:-}
  [[ -n "$path" ]] || fail "ldd does not resolve $lib, which the binary needs; ldd printed:
$ldd_out"
  pkg=""
  for p in "$path" "$(readlink -f "$path")" "${path#/usr}" "$(readlink -f "$path" | sed 's|^/usr||')"; do
    pkg=$(dpkg -S "$p" 2>/dev/null | sed -n '1s/:.*//p') && [[ -n "$pkg" ]] && break
  done
  [[ -n "$pkg" ]] || fail "no package owns $path ($lib)"
  # The package, or a virtual package it provides (libspdlog1.10 provides libspdlog1.10-fmt9).
  names=$(printf '%s\n%s\n' "$pkg" "$(dpkg-query -W -f='${Provides}' "$pkg" | tr ',' '\n' | sed -e 's/(.*)//' -e 's/ //g')")
  grep -qxF -f <(printf '%s\n' "$declared") <<<"$names" \
    || fail "$lib comes from $pkg, which Depends does not name"
  checked=$((checked + 1))
done <<<"$needed"
echo "every directly needed library's package is declared ($checked)"

# The unpacked program finds the unpacked assets beside its bin/.
out=$(env -u SACCADE_ASSETS_DIR "$root/usr/bin/saccade" --version)
printf '%s\n' "$out"
[[ "$(sed -n 1p <<<"$out")" == "saccade $version" ]] || fail "--version: $out"
grep -qx "assets: $root/usr/share/saccade/assets" <<<"$out" || fail "--version does not name the unpacked assets"

# A headless command from the unpacked files: the teacher moves the soup can of the packaged scene.
env -u SACCADE_ASSETS_DIR "$root/usr/bin/saccade" move --scene "$root/usr/share/saccade/assets/scenes/default.json" \
  --object soup --seed 3 --out "$scratch/moved.json" >"$scratch/move.log" 2>&1 || { cat "$scratch/move.log"; fail "saccade move"; }
python3 - "$root/usr/share/saccade/assets/scenes/default.json" "$scratch/moved.json" <<'PY' || fail "the move"
import json, math, sys
before = {o["name"]: o for o in json.load(open(sys.argv[1]))["objects"]}
after = {o["name"]: o for o in json.load(open(sys.argv[2]))["objects"]}
d = math.dist(before["soup"]["position"], after["soup"]["position"])
print(f"soup moved {d * 100:.1f} cm")
assert 0.03 - 1e-9 <= d <= 0.10 + 1e-9, d
assert all(before[n]["position"] == after[n]["position"] for n in before if n != "soup")
PY

# The desktop entry: valid, and what it starts and shows is in the package.
desktop-file-validate "$root/usr/share/applications/saccade.desktop" || fail "desktop-file-validate"
exec_cmd=$(sed -n 's/^Exec=\([^ ]*\).*/\1/p' "$root/usr/share/applications/saccade.desktop")
[[ -x "$root/usr/bin/$exec_cmd" ]] || fail "Exec=$exec_cmd is not in /usr/bin"
icon=$(sed -n 's/^Icon=//p' "$root/usr/share/applications/saccade.desktop")
[[ -f "$root/usr/share/icons/hicolor/scalable/apps/$icon.svg" ]] || fail "Icon=$icon is not in the package"

# The udev rule is the one in the repository.
cmp -s "$root/usr/lib/udev/rules.d/70-saccade.rules" "$(dirname "$0")/../../packaging/udev/70-saccade.rules" \
  || fail "the packaged udev rule differs from packaging/udev/70-saccade.rules"

# The manual: a section for every subcommand (nested ones too), rendered without warnings.
man_src=$(zcat "$root/usr/share/man/man1/saccade.1.gz")
subs() { awk '/^Subcommands:/ {on = 1; next} on && /^  [a-z][a-z0-9-]* / {print $1}'; }
count=0
for sub in $("$root/usr/bin/saccade" --help | subs); do
  grep -qx ".SS \"saccade $sub\"" <<<"$man_src" || fail "the manual has no section for $sub"
  count=$((count + 1))
  for nested in $("$root/usr/bin/saccade" "$sub" --help | subs); do
    grep -qx ".SS \"saccade $sub $nested\"" <<<"$man_src" || fail "the manual has no section for $sub $nested"
    count=$((count + 1))
  done
done
warnings=$(MANWIDTH=100 man --warnings -l "$root/usr/share/man/man1/saccade.1.gz" 2>&1 >/dev/null || true)
[[ -z "$warnings" ]] || fail "man: $warnings"
rendered=$(MANWIDTH=100 man -l "$root/usr/share/man/man1/saccade.1.gz" 2>/dev/null)
grep -q "saccade db import" <<<"$rendered" || fail "the manual does not render"
echo "manual: $count subcommands"
echo "PASS"
