#!/usr/bin/env bash
# Installs every Debian 12 package Saccade needs to build, test and run.
# Idempotent: packages already present are left alone; apt-get runs only when something is missing.
# Runs as root, or through sudo otherwise.
#
#   packaging/install-deps.sh            everything (engine, devices, UI, tests, tools)
#   packaging/install-deps.sh --engine   only what the engine and its tests need
set -euo pipefail

engine_pkgs=(
  build-essential cmake ninja-build pkg-config git python3
  libopencv-dev libeigen3-dev libsqlite3-dev
  liburdfdom-dev liborocos-kdl-dev
  libspdlog-dev libfmt-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
full_pkgs=(
  libvtk9-dev libglfw3-dev libimgui-dev libgl-dev libusb-1.0-0-dev
  xvfb xauth xdotool x11-apps imagemagick
  mesa-utils libgl1-mesa-dri
  clang-format ccache
  curl unzip
  clang libclang-rt-14-dev
  dpkg-dev librsvg2-bin desktop-file-utils debootstrap man-db
)

pkgs=("${engine_pkgs[@]}")
if [[ "${1:-}" != "--engine" ]]; then
  pkgs+=("${full_pkgs[@]}")
fi

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#pkgs[@]} packages already installed"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
  else
    echo "install-deps: not root and no sudo; install these packages: ${missing[*]}" >&2
    exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
