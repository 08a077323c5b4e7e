#!/usr/bin/env bash
# world list/render and scan, with bad inputs.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/lib.sh"

expect_ok "$ANNLOC" world list
for w in arena arena-items rooms willow; do
  grep -q "$w" "$SCRATCH/out.txt" && pass || fail "world list lacks $w"
done
expect_ok "$ANNLOC" world render rooms -o "$SCRATCH/rooms.png"
head -c 8 "$SCRATCH/rooms.png" | od -An -tx1 | grep -q "89 50 4e 47" && pass || fail "render is not a PNG"

# One noise-free scan in the arena: JSON with 360 beams, all finite and > 0.
expect_ok "$ANNLOC" scan arena --pose 1.0 0.5 0.3 --noise off --json
python3 - "$SCRATCH/out.txt" <<'PY' && pass || fail "scan --json content"
import json, math, sys
d = json.load(open(sys.argv[1]))
assert d["pose"] == [1.0, 0.5, 0.3], d["pose"]
assert len(d["angles"]) == len(d["ranges"]) == 360
assert all(math.isfinite(r) and r > 0 for r in d["ranges"])
PY
# Same pose twice with noise off: identical.
"$ANNLOC" scan arena --pose 1.0 0.5 0.3 --noise off --json >"$SCRATCH/a.json"
"$ANNLOC" scan arena --pose 1.0 0.5 0.3 --noise off --json >"$SCRATCH/b.json"
cmp -s "$SCRATCH/a.json" "$SCRATCH/b.json" && pass || fail "scan not reproducible"

# Bad inputs: exit 2, one clear line, no output file.
expect_bad_input "$SCRATCH/x.png" "missing.yaml" "$ANNLOC" world render "$SCRATCH/missing.yaml" -o "$SCRATCH/x.png"
printf 'image: notanimage.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' >"$SCRATCH/bad_image.yaml"
echo "this is not an image" >"$SCRATCH/notanimage.pgm"
expect_bad_input "$SCRATCH/x.png" "notanimage" "$ANNLOC" world render "$SCRATCH/bad_image.yaml" -o "$SCRATCH/x.png"
cp worlds/arena/*.pgm "$SCRATCH/arena.pgm" 2>/dev/null || cp "$(ls worlds/arena/* | grep -E 'pgm|png' | head -1)" "$SCRATCH/arena.pgm"
printf 'image: arena.pgm\nresolution: -0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' >"$SCRATCH/neg_res.yaml"
expect_bad_input "$SCRATCH/x.png" "resolution" "$ANNLOC" world render "$SCRATCH/neg_res.yaml" -o "$SCRATCH/x.png"
printf 'image: arena.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nbogus_key: 1\n' >"$SCRATCH/unknown_key.yaml"
expect_bad_input "$SCRATCH/x.png" "bogus_key" "$ANNLOC" world render "$SCRATCH/unknown_key.yaml" -o "$SCRATCH/x.png"
expect_bad_input "" "" "$ANNLOC" scan arena --pose nan 0.5 0.3
expect_bad_input "" "" "$ANNLOC" scan arena --pose 0.0 0.0 0.0      # inside the outer wall
expect_bad_input "" "" "$ANNLOC" scan arena --pose 100 100 0        # outside the map
finish
