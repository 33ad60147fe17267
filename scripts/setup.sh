#!/usr/bin/env bash
# Installs the Debian packages the project needs, only those that are missing,
# then configures and builds the project in build/ (or $BUILD_DIR).
# A second run installs nothing and rebuilds only what changed.
#
# By default everything is installed and built. The heavy optional parts can
# be left out:
#   --without-pcl       or SETUP_WITHOUT_PCL=1: no libpcl-dev; configures with
#                       -DCA_WITH_PCL=OFF (no table extraction, no PCD clouds:
#                       recordings with clouds cannot be read)
#   --without-chromium  or SETUP_WITHOUT_CHROMIUM=1: no chromium; the replay
#                       page's browser test then reports itself skipped
#   --minimal           or SETUP_MINIMAL=1: both of the above
# Other environment variables: BUILD_DIR, EXTRA_PACKAGES, SETUP_NO_BUILD=1.
set -euo pipefail

WITHOUT_PCL="${SETUP_WITHOUT_PCL:-0}"
WITHOUT_CHROMIUM="${SETUP_WITHOUT_CHROMIUM:-0}"
if [[ "${SETUP_MINIMAL:-0}" == "1" ]]; then WITHOUT_PCL=1; WITHOUT_CHROMIUM=1; fi
for arg in "$@"; do
  case "$arg" in
    --without-pcl) WITHOUT_PCL=1 ;;
    --without-chromium) WITHOUT_CHROMIUM=1 ;;
    --minimal) WITHOUT_PCL=1; WITHOUT_CHROMIUM=1 ;;
    -h|--help) sed -n '2,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libnlopt-dev libnlopt-cxx-dev libboost-graph-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  liblinear-dev libsqlite3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcairo2-dev
  python3-dev pybind11-dev python3-numpy python3-pytest
  librosbag-dev libsensor-msgs-dev libgeometry-msgs-dev libvisualization-msgs-dev libtf2-msgs-dev
  python3-rosbag
)
if [[ "$WITHOUT_PCL" != "1" ]]; then PACKAGES+=(libpcl-dev); fi
if [[ "$WITHOUT_CHROMIUM" != "1" ]]; then PACKAGES+=(chromium); fi
CA_WITH_PCL=ON
if [[ "$WITHOUT_PCL" == "1" ]]; then CA_WITH_PCL=OFF; fi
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
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCA_WITH_PCL="$CA_WITH_PCL" >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)"
fi
