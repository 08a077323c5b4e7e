#!/usr/bin/env bash
# collect and drive: outputs exist, same seed gives the same bytes, bad input.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/lib.sh"

expect_ok "$ANNLOC" collect arena --pattern rotation --headings 36 --seed 3 -o "$SCRATCH/rot.dataset" --fann "$SCRATCH/rot.data"
[ -s "$SCRATCH/rot.dataset" ] && pass || fail "no dataset"
head -1 "$SCRATCH/rot.data" | grep -qE '^[0-9]+ 360 [0-9]+' && pass || fail "FANN header: $(head -1 "$SCRATCH/rot.data")"

expect_ok "$ANNLOC" drive arena-items --path loop --duration 20 --seed 7 -o "$SCRATCH/a.log"
expect_ok "$ANNLOC" drive arena-items --path loop --duration 20 --seed 7 -o "$SCRATCH/b.log"
cmp -s "$SCRATCH/a.log" "$SCRATCH/b.log" && pass || fail "same seed, different log"
grep -q '^TRUEPOS' "$SCRATCH/a.log" && pass || fail "log lacks TRUEPOS"
grep -q '^ODOM' "$SCRATCH/a.log" && pass || fail "log lacks ODOM"
grep -qE '^(FLASER|ROBOTLASER1)' "$SCRATCH/a.log" && pass || fail "log lacks laser lines"
expect_ok "$ANNLOC" drive arena-items --path loop --duration 20 --seed 8 -o "$SCRATCH/c.log"
cmp -s "$SCRATCH/a.log" "$SCRATCH/c.log" && fail "different seeds, same log" || pass
expect_ok "$ANNLOC" world render arena-items -o "$SCRATCH/run.png" --log "$SCRATCH/a.log"

expect_bad_input "$SCRATCH/x.log" "nosuchworld" "$ANNLOC" drive nosuchworld --path loop -o "$SCRATCH/x.log"
expect_bad_input "$SCRATCH/x.log" "" "$ANNLOC" drive arena --path nosuchpath -o "$SCRATCH/x.log"
expect_bad_input "$SCRATCH/x.ds" "" "$ANNLOC" collect arena --pattern nosuchpattern -o "$SCRATCH/x.ds"
finish
