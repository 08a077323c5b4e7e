#!/usr/bin/env bash
# Installs the Debian 12 packages annloc needs to build, test and plot.
# Idempotent: prints nothing and installs nothing when everything is present.
set -euo pipefail

PACKAGES=(
  cmake ninja-build g++ pkg-config make
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libstb-dev
  zlib1g-dev gnuplot-nox
  libgtest-dev libgmock-dev libbenchmark-dev
  libfann-dev
  clang-14 libclang-rt-14-dev
)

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
