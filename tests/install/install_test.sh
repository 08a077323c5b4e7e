#!/usr/bin/env bash
# Installs annloc from BUILD_DIR into a scratch prefix, builds the outside
# project tests/install/ against the installed package, installs it beside
# bin/annloc and runs it; then checks that the installed tool reports its
# version and finds the installed worlds from its own location.
# Usage: install_test.sh BUILD_DIR SCRATCH_DIR VERSION CXX_COMPILER
set -euo pipefail
build=$1 scratch=$2 version=$3 cxx=$4
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$scratch"
mkdir -p "$scratch"
prefix=$scratch/prefix
# Runs a step quietly into LOG; on failure shows the log's end and stops.
step() {
  local log=$1; shift
  "$@" >>"$log" 2>&1 || { tail -n 40 "$log" >&2; echo "install_test: failed: $*" >&2; exit 1; }
}

step "$scratch/install.log" cmake --install "$build" --prefix "$prefix"
for f in bin/annloc include/annloc/version.h include/annloc/nn/network.h \
         lib/cmake/annloc/annlocConfig.cmake lib/cmake/annloc/annlocTargets.cmake \
         share/annloc/worlds/willow.yaml share/annloc/data/README.md; do
  [ -e "$prefix/$f" ] || { echo "install_test: $f not installed" >&2; exit 1; }
done
if find "$prefix/include" -name '*test*' | grep -q .; then
  echo "install_test: test headers installed" >&2; exit 1
fi

step "$scratch/configure.log" cmake -S "$here" -B "$scratch/build" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix"
step "$scratch/build.log" cmake --build "$scratch/build"
step "$scratch/install.log" cmake --install "$scratch/build" --prefix "$prefix"
env -u ANNLOC_WORLDS_DIR "$prefix/bin/annloc_install_probe"

got=$("$prefix/bin/annloc" --version)
[ "$got" = "annloc $version" ] || { echo "install_test: --version says '$got'" >&2; exit 1; }
# A world only the installed folder has: the installed tool must list it.
cp "$prefix/share/annloc/worlds/arena.yaml" "$prefix/share/annloc/worlds/installed-probe.yaml"
(cd "$scratch" && env -u ANNLOC_WORLDS_DIR "$prefix/bin/annloc" world list) |
  grep -q '^installed-probe ' || { echo "install_test: installed worlds not found" >&2; exit 1; }
echo "install_test: ok"
