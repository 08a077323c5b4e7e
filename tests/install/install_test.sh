#!/usr/bin/env bash
# Installs annloc from BUILD_DIR into a scratch prefix, builds the outside
# project tests/install/ against the installed package, installs it beside
# bin/annloc and runs it; then checks that the installed tool reports its
# version, finds the installed worlds from its own location and runs an
# experiment with the installed config, from a folder outside the source tree.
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
         share/annloc/worlds/willow.yaml share/annloc/data/README.md \
         share/annloc/configs/kidnap.yaml share/annloc/configs/selection.yaml; do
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
# The experiments' configs: the installed one is the one read (a value only
# it has reaches config_used.yaml), and the experiment runs end to end.
cfg=$prefix/share/annloc/configs/kidnap.yaml
(cd "$scratch" && "$prefix/bin/annloc" experiment kidnap --help) | grep -qF "$cfg" ||
  { echo "install_test: experiment kidnap does not name $cfg" >&2; exit 1; }
grep -q '^  segment_s: 8$' "$cfg" || { echo "install_test: $cfg: no quick segment_s: 8" >&2; exit 1; }
sed -i 's/^  segment_s: 8$/  segment_s: 7/' "$cfg"
step "$scratch/experiment.log" \
  bash -c 'cd "$1" && "$2/bin/annloc" experiment kidnap --quick --seed 1 -o "$1/kidnap"' _ \
  "$scratch" "$prefix"
[ -s "$scratch/kidnap/metrics.json" ] || { echo "install_test: kidnap wrote no metrics.json" >&2; exit 1; }
grep -q '^segment_s: 7$' "$scratch/kidnap/config_used.yaml" ||
  { echo "install_test: kidnap did not read the installed $cfg" >&2; exit 1; }
echo "install_test: ok"
