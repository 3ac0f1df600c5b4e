#!/usr/bin/env bash
# Fetches the real data the tests, the benchmarks and `saccade experiment` use, converts it to the
# layout the program reads and checks it file by file.
#
#   scripts/fetch-data.sh [--from URL|DIR] [--only ycb|coil|middlebury|chessboard]
#                         [--objects A,B,...] [--checksums FILE] [DIR]
#
#   ycb         the 25 YCB objects of scripts/data/sha256sums, from the YCB benchmark's per-object
#               archives (<object>_google_16k.tgz)                          -> DIR/ycb/<object>/
#   coil        COIL-100 (coil-100.zip), the views every 10 degrees         -> DIR/coil-100/
#   middlebury  the 15 Middlebury 2014 training pairs at quarter resolution, with ground truth
#               (MiddEval3-data-Q.zip, MiddEval3-GT0-Q.zip)                 -> DIR/middlebury/<scene>/
#   chessboard  OpenCV's chessboard stereo pairs, from Debian's opencv-doc package
#               (apt-get download; opencv-doc_4.6.0+dfsg-12_all.deb on a mirror) -> DIR/opencv-stereo-calib/
#
# DIR: the data directory, by default $SACCADE_DATA_DIR, else the one `saccade --version` names,
# else ~/.local/share/saccade/data.
# --from: a mirror for machines without internet, a URL or a folder that holds the files above by
#   name; without it each file comes from its publisher.
# --objects: only these YCB objects (of those on record).
# --checksums: another list in sha256sum's format, paths in the program's layout (default
#   scripts/data/sha256sums: the files the project's figures were measured on, as their publishers
#   distribute them; of the YCB objects the meshes, since the material and texture of the data set
#   measured here were re-encoded as JPEG by a redistribution, and come as the archive has them).
#
# Downloads go to DIR/.downloads and are resumed when cut (in the same run, and by the next one).
# An archive that does not read back whole is refused. Each converted file that the list records
# must have its checksum, or its object (or scene, or data set) is refused. A refused archive is
# removed, to be downloaded anew by the next run; what is refused leaves what is already in DIR as
# it was. Exit status: 0 when everything asked for is in place, 1 otherwise,
# 2 for a bad command line.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

say() { echo "fetch-data: $*"; }
warn() { echo "fetch-data: $*" >&2; }
usage() {
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//' >&2
  exit 2
}
bad_usage() {
  warn "$1 (see --help)"
  exit 2
}

from="" only="" objects="" checksums="$root/scripts/data/sha256sums" dir=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h | --help) usage ;;
    --from) [[ $# -ge 2 ]] || bad_usage "--from needs a URL or a folder"; from="$2"; shift 2 ;;
    --only) [[ $# -ge 2 ]] || bad_usage "--only needs ycb, coil, middlebury or chessboard"; only="$2"; shift 2 ;;
    --objects) [[ $# -ge 2 ]] || bad_usage "--objects needs a list"; objects="$2"; shift 2 ;;
    --checksums) [[ $# -ge 2 ]] || bad_usage "--checksums needs a file"; checksums="$2"; shift 2 ;;
    -*) bad_usage "unknown option $1" ;;
    *) [[ -z "$dir" ]] || bad_usage "one data directory only (got $dir and $1)"; dir="$1"; shift ;;
  esac
done
case "$only" in
  "") datasets=(ycb coil middlebury chessboard) ;;
  ycb | coil | middlebury | chessboard) datasets=("$only") ;;
  *) bad_usage "--only $only: not ycb, coil, middlebury or chessboard" ;;
esac
[[ -f "$checksums" ]] || bad_usage "--checksums $checksums: no such file"
for tool in curl tar gzip unzip sha256sum dpkg-deb; do
  command -v "$tool" >/dev/null || { warn "$tool is missing: packaging/install-deps.sh installs it"; exit 1; }
done

# The data directory, as the program chooses it.
default_dir() {
  if [[ -n "${SACCADE_DATA_DIR:-}" ]]; then
    echo "$SACCADE_DATA_DIR"
    return
  fi
  local saccade=""
  if [[ -x "$root/build/release/app/saccade" ]]; then
    saccade="$root/build/release/app/saccade"
  elif command -v saccade >/dev/null; then
    saccade=$(command -v saccade)
  fi
  if [[ -n "$saccade" ]]; then
    local named
    named=$("$saccade" --version 2>/dev/null | sed -n 's/^data: \(.*\)$/\1/p' | sed 's/ (.*)$//')
    if [[ -n "$named" && "$named" != "(none"* ]]; then
      echo "$named"
      return
    fi
  fi
  echo "${XDG_DATA_HOME:-$HOME/.local/share}/saccade/data"
}
[[ -n "$dir" ]] || dir=$(default_dir)
mkdir -p "$dir" || { warn "$dir: cannot create the data directory"; exit 1; }
dir=$(cd "$dir" && pwd)
downloads="$dir/.downloads"
mkdir -p "$downloads"
staging=$(mktemp -d "$dir/.staging.XXXXXX")
trap 'rm -rf "$staging"' EXIT
say "data directory $dir"

# The checksums on record: path in the program's layout -> sha256.
declare -A recorded=()
while read -r sum path; do
  [[ -n "$sum" && "$sum" != \#* ]] || continue
  recorded["$path"]="$sum"
done <"$checksums"

# Where each file comes from.
if [[ -n "$from" && -d "$from" ]]; then
  from="file://$(cd "$from" && pwd)"
fi
source_url() {  # source_url DATASET FILE
  if [[ -n "$from" ]]; then
    echo "${from%/}/$2"
    return
  fi
  case "$1" in
    ycb) echo "http://ycb-benchmarks.s3-website-us-east-1.amazonaws.com/data/google/$2" ;;
    coil) echo "https://www.cs.columbia.edu/CAVE/databases/SLAM_coil-20_coil-100/coil-100/$2" ;;
    middlebury) echo "https://vision.middlebury.edu/stereo/submit3/zip/$2" ;;
  esac
}

count() { [[ $1 -eq 1 ]] && echo "1 $2" || echo "$1 $2s"; }  # count N WORD: "1 file", "3 files"

failed=()
refuse() {  # refuse WHAT WHY
  warn "$1: $2"
  failed+=("$1")
}

# Downloads FILE of DATASET into $downloads, resuming what an earlier attempt or run left. Status
# 1 when it cannot be had, 2 when its server cannot be reached.
download() {
  local dataset="$1" file="$2" url out part attempt rc
  url=$(source_url "$dataset" "$file")
  out="$downloads/$file" part="$downloads/$file.part"
  if [[ -f "$out" ]]; then
    say "$file: downloaded before"
    return 0
  fi
  for attempt in 1 2 3; do
    if [[ -s "$part" ]]; then
      say "$file: resuming at $(stat -c %s "$part") bytes ($url)"
    else
      say "$file: downloading $url"
    fi
    rc=0
    curl --fail --silent --show-error --location --connect-timeout 30 --continue-at - --output "$part" "$url" || rc=$?
    if [[ $rc -eq 0 ]]; then
      mv "$part" "$out"
      return 0
    fi
    case $rc in
      22 | 37 | 78) # HTTP error, file or remote file not found: nothing to resume
        rm -f "$part"
        refuse "$file" "cannot be downloaded from $url (curl exit $rc)"
        return 1 ;;
      5 | 6 | 7) # the host cannot be resolved or reached: no network, or the wrong mirror
        [[ -s "$part" ]] || rm -f "$part"
        refuse "$file" "cannot reach the server of $url (curl exit $rc): without internet, --from takes a mirror"
        return 2 ;;
      33) # the server does not resume: start again from the beginning
        rm -f "$part" ;;
    esac
  done
  refuse "$file" "the download from $url was cut $attempt times; $(stat -c %s "$part" 2>/dev/null || echo 0) bytes are kept in $part: run the script again to resume"
  return 1
}

# An archive is whole when every member reads back with its CRC. One that is not is removed, so
# that the next run downloads it anew.
check_archive() {
  local file="$downloads/$1" ok=1
  case "$1" in
    *.tgz) gzip --test "$file" 2>/dev/null && tar -tzf "$file" >/dev/null 2>&1 || ok=0 ;;
    *.zip) unzip -tqq "$file" >/dev/null 2>&1 || ok=0 ;;
  esac
  if [[ $ok -eq 0 ]]; then
    rm -f "$file"
    refuse "$1" "the downloaded archive is damaged (it does not read back whole); removed, run the script again to download it anew"
    return 1
  fi
}

# Checks every file of staged ITEM (a path in the program's layout) that the list records.
verify_item() {
  local item="$1" sum rel matched=0 unrecorded=0
  # One sha256sum over the item's files (COIL-100 is 3,600 of them), paths relative to the staging.
  while read -r sum rel; do
    if [[ -z "${recorded[$rel]:-}" ]]; then
      unrecorded=$((unrecorded + 1))
      continue
    fi
    if [[ "$sum" != "${recorded[$rel]}" ]]; then
      refuse "$item" "$rel has checksum $sum, the list ($checksums) records ${recorded[$rel]}: not installed (the archive is removed: the next run downloads it anew)"
      return 1
    fi
    matched=$((matched + 1))
  done < <(cd "$staging" && find "$item" -type f -print0 | sort -z | xargs -0 -r sha256sum)
  item_report="$(count "$matched" file) as recorded"
  [[ $unrecorded -eq 0 ]] || item_report+=", $unrecorded not on record"
}

# Moves staged ITEM into the data directory in place of what was there.
install_item() {
  local item="$1"
  mkdir -p "$(dirname "$dir/$item")"
  rm -rf "$dir/$item.old"
  [[ ! -e "$dir/$item" ]] || mv "$dir/$item" "$dir/$item.old"
  mv "$staging/$item" "$dir/$item"
  rm -rf "$dir/$item.old"
}

# Verifies and installs staged ITEM; says what it did.
finish_item() {
  local item="$1"
  item_report=""
  verify_item "$item" || return 1
  install_item "$item"
  say "$item: installed ($item_report)"
}

fetch_ycb() {
  local names=() name archive unpacked mtl texture
  mapfile -t names < <(printf '%s\n' "${!recorded[@]}" | sed -n 's|^ycb/\([^/]*\)/.*|\1|p' | sort -u)
  if [[ -n "$objects" ]]; then
    local wanted=() w
    IFS=, read -r -a wanted <<<"$objects"
    for w in "${wanted[@]}"; do
      printf '%s\n' "${names[@]}" | grep -qx -- "$w" || bad_usage "--objects: $w is not a YCB object of $checksums"
    done
    names=("${wanted[@]}")
  fi
  [[ ${#names[@]} -gt 0 ]] || { refuse ycb "$checksums records no YCB object"; return 0; }
  for name in "${names[@]}"; do
    archive="${name}_google_16k.tgz"
    local got=0
    download ycb "$archive" || got=$?
    [[ $got -ne 2 ]] || break  # the server cannot be reached: not for the other objects either
    [[ $got -eq 0 ]] || continue
    check_archive "$archive" || continue
    unpacked="$staging/unpacked/$name"
    mkdir -p "$unpacked" "$staging/ycb/$name"
    if ! tar -xzf "$downloads/$archive" -C "$unpacked" --no-same-owner --no-same-permissions "$name/google_16k" 2>/dev/null; then
      refuse "ycb/$name" "$archive has no $name/google_16k folder"
      continue
    fi
    local src="$unpacked/$name/google_16k"
    if [[ ! -f "$src/textured.obj" || ! -f "$src/textured.mtl" ]]; then
      refuse "ycb/$name" "$archive has no textured.obj and textured.mtl in $name/google_16k"
      continue
    fi
    # The texture the material names (its last word: map_Kd may carry options and a trailing space).
    texture=$(awk '{ sub(/\r$/, "") } $1 == "map_Kd" && NF > 1 { print $NF; exit }' "$src/textured.mtl")
    if [[ -z "$texture" || "$texture" == */* || ! -f "$src/$texture" ]]; then
      refuse "ycb/$name" "$archive: the texture that textured.mtl names (${texture:-none}) is not beside it"
      continue
    fi
    cp "$src/textured.obj" "$src/textured.mtl" "$src/$texture" "$staging/ycb/$name/"
    rm -rf "$unpacked"
    # Installed or refused, the archive has been used: a refused one is downloaded anew next time.
    finish_item "ycb/$name" || true
    rm -f "$downloads/$archive"
  done
  return 0
}

fetch_coil() {
  local archive=coil-100.zip unpacked="$staging/unpacked/coil" file base degrees count=0
  download coil "$archive" || return 0
  check_archive "$archive" || return 0
  mkdir -p "$unpacked" "$staging/coil-100"
  unzip -qq -o "$downloads/$archive" 'coil-100/obj*__*.png' -d "$unpacked" 2>/dev/null || true
  # The program's protocol uses the views every 10 degrees (train 0, 20, ...; test 10, 30, ...).
  for file in "$unpacked"/coil-100/obj*__*.png; do
    [[ -f "$file" ]] || continue
    base=$(basename "$file")
    degrees="${base##*__}"
    degrees="${degrees%.png}"
    [[ "$degrees" =~ ^[0-9]+$ && $((degrees % 10)) -eq 0 ]] || continue
    mv "$file" "$staging/coil-100/$base"
    count=$((count + 1))
  done
  rm -rf "$unpacked"
  if [[ $count -eq 0 ]]; then
    refuse coil-100 "$archive holds no coil-100/obj<N>__<degrees>.png"
    return 0
  fi
  finish_item coil-100 || true
  rm -f "$downloads/$archive"
  return 0
}

fetch_middlebury() {
  local images=MiddEval3-data-Q.zip truth=MiddEval3-GT0-Q.zip unpacked="$staging/unpacked/middlebury" scene name f ok
  download middlebury "$images" || return 0
  download middlebury "$truth" || return 0
  check_archive "$images" || return 0
  check_archive "$truth" || return 0
  mkdir -p "$unpacked"
  unzip -qq -o "$downloads/$images" 'MiddEval3/trainingQ/*' -d "$unpacked" 2>/dev/null || true
  unzip -qq -o "$downloads/$truth" 'MiddEval3/trainingQ/*' -d "$unpacked" 2>/dev/null || true
  local installed=0
  for scene in "$unpacked"/MiddEval3/trainingQ/*/; do
    [[ -d "$scene" ]] || continue
    name=$(basename "$scene")
    ok=1
    for f in im0.png im1.png calib.txt disp0GT.pfm mask0nocc.png; do
      [[ -f "$scene/$f" ]] || { refuse "middlebury/$name" "the archives hold no trainingQ/$name/$f"; ok=0; break; }
    done
    [[ $ok -eq 1 ]] || continue
    mkdir -p "$staging/middlebury/$name"
    for f in im0.png im1.png calib.txt disp0GT.pfm mask0nocc.png; do mv "$scene/$f" "$staging/middlebury/$name/"; done
    if finish_item "middlebury/$name"; then installed=$((installed + 1)); fi
  done
  rm -rf "$unpacked"
  if [[ $installed -eq 0 ]]; then
    refuse middlebury "$images and $truth hold no MiddEval3/trainingQ/<scene>"
    return 0
  fi
  rm -f "$downloads/$images" "$downloads/$truth"
  return 0
}

fetch_chessboard() {
  local deb unpacked="$staging/unpacked/chessboard" examples f
  if [[ -n "$from" ]]; then
    # A mirror holds Debian 12's package by its file name.
    deb="opencv-doc_4.6.0+dfsg-12_all.deb"
    download chessboard "$deb" || return 0
  else
    command -v apt-get >/dev/null || { refuse opencv-stereo-calib "apt-get is missing: the pairs come from Debian's opencv-doc package"; return 0; }
    say "opencv-doc: apt-get download (Debian's archive verifies the package)"
    if ! (cd "$downloads" && apt-get download opencv-doc >/dev/null 2>"$staging/apt.err"); then
      refuse opencv-stereo-calib "apt-get download opencv-doc failed: $(tail -n 1 "$staging/apt.err")"
      return 0
    fi
    deb=$(cd "$downloads" && ls opencv-doc_*_all.deb | head -n 1)
  fi
  mkdir -p "$unpacked" "$staging/opencv-stereo-calib"
  if ! dpkg-deb -x "$downloads/$deb" "$unpacked" 2>/dev/null; then
    rm -f "$downloads/$deb"
    refuse "$deb" "not a readable Debian package; removed, run the script again to download it anew"
    return 0
  fi
  examples="$unpacked/usr/share/doc/opencv-doc/examples/data"
  for f in stereo_calib.xml intrinsics.yml left_intrinsics.yml "$examples"/left[0-9]*.jpg "$examples"/right[0-9]*.jpg; do
    f=$(basename "$f")
    [[ -f "$examples/$f" ]] && cp "$examples/$f" "$staging/opencv-stereo-calib/"
  done
  rm -rf "$unpacked"
  if [[ ! -f "$staging/opencv-stereo-calib/stereo_calib.xml" ]]; then
    refuse opencv-stereo-calib "$deb holds no examples/data/stereo_calib.xml"
  else
    finish_item opencv-stereo-calib || true
  fi
  rm -f "$downloads/$deb"
  return 0
}

for dataset in "${datasets[@]}"; do
  "fetch_$dataset"
done
rmdir "$downloads" 2>/dev/null || true
if [[ ${#failed[@]} -gt 0 ]]; then
  warn "not in place: ${failed[*]}"
  exit 1
fi
say "done: ${datasets[*]} in $dir"
