#!/usr/bin/env bash
# Installs the Debian packages the project needs, only those that are missing,
# then configures and builds the project in build/ (or $BUILD_DIR).
# A second run installs nothing and rebuilds only what changed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libnlopt-dev libnlopt-cxx-dev libboost-graph-dev
  libpcl-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  liblinear-dev libsqlite3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcairo2-dev chromium
  python3-dev pybind11-dev python3-numpy python3-pytest
)
# Extra packages a caller may ask for (e.g. chromium for the browser test).
if [[ -n "${EXTRA_PACKAGES:-}" ]]; then
  read -r -a extra <<< "$EXTRA_PACKAGES"
  PACKAGES+=("${extra[@]}")
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if (( ${#missing[@]} > 0 )); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

if [[ "${SETUP_NO_BUILD:-0}" != "1" ]]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)"
fi
