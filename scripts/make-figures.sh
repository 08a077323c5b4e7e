#!/usr/bin/env bash
# Renders the figures of README.md and docs/ into docs/images/ with annloc
# itself (the tool from build/release, or $ANNLOC). Each command is the one
# the figure's caption names; the runs are seeded, so the same tool gives the
# same pictures.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
annloc=${ANNLOC:-$root/build/release/apps/annloc}
[ -x "$annloc" ] || { echo "make-figures: error: no annloc at $annloc (build it or set ANNLOC)" >&2; exit 2; }
images=$root/docs/images
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$annloc" world render willow -o "$images/willow.png" >/dev/null 2>&1
"$annloc" localize rooms --method hybrid --scenario global --seed 1 -o "$tmp/hybrid" >/dev/null 2>&1
cp "$tmp/hybrid/map.png" "$images/rooms-hybrid-global.png"
"$annloc" localize rooms --method mcl --scenario global --seed 1 -o "$tmp/mcl" >/dev/null 2>&1
cp "$tmp/mcl/map.png" "$images/rooms-mcl-global.png"
echo "make-figures: wrote $images/{willow,rooms-hybrid-global,rooms-mcl-global}.png"
