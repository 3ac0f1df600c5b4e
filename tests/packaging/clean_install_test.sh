#!/usr/bin/env bash
# The package on a clean Debian 12: debootstrap makes a minimal bookworm system in a scratch
# directory, apt installs the .deb there (pulling in every dependency it declares and nothing the
# build machine happens to have), and the installed program runs: --version names
# /usr/share/saccade/assets and ~/.local/share/saccade/data, `saccade move` reads the installed head and scene, `saccade render`
# without a display says so with status 1, and dpkg lists the desktop entry, icon, udev rule and
# manual. Then apt removes it and nothing of it is left. Needs root and the Debian archive;
# without root, or with an archive too slow to fetch what the machine's cache lacks, it is
# skipped (status 77).
#   tests/packaging/clean_install_test.sh DEB SCRATCH
# SACCADE_DEBIAN_MIRROR overrides the archive (default: the first URI of the machine's sources).
set -euo pipefail
deb="$1"
scratch="$2"
fail() { echo "FAIL: $*" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || { echo "SKIP: needs root (debootstrap, chroot)"; exit 77; }
[[ -f "$deb" ]] || fail "no package $deb (the test package.deb_unpacked builds it)"
command -v debootstrap >/dev/null || fail "debootstrap is not installed (packaging/install-deps.sh installs it)"

mirror="${SACCADE_DEBIAN_MIRROR:-}"
if [[ -z "$mirror" ]]; then
  mirror=$(sed -n 's/^URIs: *\(http[^ ]*debian\)$/\1/p' /etc/apt/sources.list.d/*.sources 2>/dev/null | sed -n 1p)
  [[ -n "$mirror" ]] || mirror=$(awk '$1 == "deb" && $2 ~ /^http/ {print $2; exit}' /etc/apt/sources.list 2>/dev/null)
  [[ -n "$mirror" ]] || mirror=http://deb.debian.org/debian
fi

root="$scratch/bookworm"
cleanup() { umount "$root/proc" 2>/dev/null || true; }
trap cleanup EXIT
cleanup
rm -rf "$scratch"
mkdir -p "$scratch"
# The build machine's package cache (packaging/install-deps.sh filled it with much of what the
# package depends on) seeds the clean system's: debootstrap and apt check every cached .deb
# against the archive's index and download only the rest. A download slower than its deadline is
# the archive's, not the package's: the test is skipped (77) and says so.
seed_cache() {
  mkdir -p "$1"
  find /var/cache/apt/archives -maxdepth 1 -name '*.deb' -exec cp -l -t "$1" {} + 2>/dev/null ||
    find /var/cache/apt/archives -maxdepth 1 -name '*.deb' -exec cp -t "$1" {} + 2>/dev/null || true
}
skip_slow() {  # STATUS WHAT SECONDS
  [[ $1 -eq 124 ]] || return 0
  echo "SKIP: $2 did not finish in $3 s: the Debian archive at $mirror is too slow here"
  exit 77
}
seed_cache "$scratch/debs"
start=$SECONDS
set +e
timeout 300 debootstrap --variant=minbase --cache-dir="$scratch/debs" bookworm "$root" "$mirror" \
  >"$scratch/debootstrap.log" 2>&1
rc=$?
set -e
skip_slow $rc debootstrap 300
[[ $rc -eq 0 ]] || { tail -20 "$scratch/debootstrap.log"; fail "debootstrap from $mirror"; }
echo "debootstrap: $((SECONDS - start)) s"
mount -t proc proc "$root/proc"
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root DEBIAN_FRONTEND=noninteractive "$@"; }
[[ ! -e "$root/usr/bin/saccade" ]] || fail "the clean system already has saccade"

cp "$deb" "$root/tmp/saccade.deb"
start=$SECONDS
in_root apt-get update -qq >"$scratch/apt.log" 2>&1 || { cat "$scratch/apt.log"; fail "apt-get update"; }
seed_cache "$root/var/cache/apt/archives"
set +e
timeout 300 chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -q --no-install-recommends --download-only /tmp/saccade.deb >>"$scratch/apt.log" 2>&1
rc=$?
set -e
skip_slow $rc "downloading the package's dependencies" 300
[[ $rc -eq 0 ]] || { tail -30 "$scratch/apt.log"; fail "apt-get could not fetch the dependencies of ./saccade.deb"; }
in_root apt-get install -y -q --no-install-recommends /tmp/saccade.deb >>"$scratch/apt.log" 2>&1 \
  || { tail -30 "$scratch/apt.log"; fail "apt-get install ./saccade.deb on a clean bookworm"; }
echo "apt-get install: $((SECONDS - start)) s, $(grep -c '^Setting up' "$scratch/apt.log") packages set up"

version=$(in_root saccade --version) || fail "saccade --version"
printf '%s\n' "$version"
grep -qx "assets: /usr/share/saccade/assets" <<<"$version" || fail "the installed program does not use /usr/share/saccade/assets"
# The build machine's data directory does not exist here: the user's data home is named instead.
grep -qx "data: /root/.local/share/saccade/data (does not exist: put the data there or set SACCADE_DATA_DIR)" <<<"$version" \
  || fail "the installed program's data directory"
in_root saccade move --scene /usr/share/saccade/assets/scenes/default.json --object tea --seed 5 --out /tmp/moved.json \
  || fail "saccade move with the installed head and scene"
grep -q '"tea"' "$root/tmp/moved.json" || fail "saccade move wrote no scene"
set +e
msg=$(in_root saccade render --out /tmp/render 2>&1)
rc=$?
set -e
[[ $rc -eq 1 ]] || fail "saccade render without a display: status $rc ($msg)"
grep -qi "display" <<<"$msg" || fail "saccade render without a display does not say so: $msg"
files=$(in_root dpkg -L saccade)
for f in /usr/bin/saccade /usr/share/applications/saccade.desktop /usr/share/icons/hicolor/scalable/apps/saccade.svg \
         /usr/lib/udev/rules.d/70-saccade.rules /usr/share/man/man1/saccade.1.gz; do
  grep -qx "$f" <<<"$files" || fail "dpkg -L saccade lacks $f"
done
in_root apt-get purge -y -q saccade >>"$scratch/apt.log" 2>&1 || fail "apt-get purge saccade"
[[ ! -e "$root/usr/bin/saccade" && ! -e "$root/usr/share/saccade" ]] || fail "files left after purge"
cleanup
rm -rf "$scratch"
echo "PASS"
