#!/usr/bin/env bash
# Installs the Debian 12 packages annloc needs to build, test and plot.
# Idempotent: prints nothing and installs nothing when everything is present.
#   scripts/install-deps.sh           install what is missing (needs root or sudo)
#   scripts/install-deps.sh --print   list every package on one line and exit
#                                     (for an administrator, or `apt-get install $(...)`)
#   scripts/install-deps.sh --bench   also the benchmark peers (MRPT)
set -euo pipefail

PACKAGES=(
  cmake ninja-build g++ pkg-config make
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libstb-dev
  zlib1g-dev gnuplot-nox
  # figures: lines and text drawn with Cairo, labels in DejaVu Sans
  libcairo2-dev fonts-dejavu-core
  libgtest-dev libgmock-dev libbenchmark-dev
  libfann-dev
  # ROS 1 (Debian's Noetic-era packages): the node annloc_node and `annloc bag`;
  # the master, rosbag play/record and the Python message modules for the tests.
  ros-core libroscpp-dev librosbag-dev libtf2-ros-dev libtf2-msgs-dev
  libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libstd-srvs-dev
  libdiagnostic-updater-dev
  python3-rosbag python3-rostopic python3-rosservice python3-sensor-msgs
  python3-nav-msgs python3-geometry-msgs python3-tf2-msgs python3-std-srvs
  python3-diagnostic-msgs
  chromium nodejs
  clang-14 libclang-rt-14-dev
)
# --bench: also the benchmark-only peers (never needed by the library or tests).
if [ "${1:-}" = "--bench" ]; then
  PACKAGES+=(libmrpt-dev)
fi

case "${1:-}" in
  --print) echo "${PACKAGES[*]}"; exit 0 ;;
  ""|--bench) ;;
  *) echo "install-deps: error: unknown option '$1' (use --print, --bench or nothing)" >&2; exit 2 ;;
esac

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing missing Debian packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=sudo
  else
    echo "install-deps: error: need root to install ${missing[*]} (run as root or install sudo)" >&2
    exit 1
  fi
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
