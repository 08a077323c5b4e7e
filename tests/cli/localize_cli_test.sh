#!/usr/bin/env bash
# replay: the laser comes from the log's own scans unless --beams is given.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/lib.sh"

# json_get FILE PYTHON_EXPR: prints the expression of the parsed file 'm'.
json_get() { python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print($2)" "$1"; }

# A 181-beam, 180-degree run (FLASER lines) replayed in a world whose own
# laser is the 360-beam one.
expect_ok "$ANNLOC" drive arena-items --path loop --duration 10 --seed 7 --laser sick -o "$SCRATCH/sick.log"
expect_ok "$ANNLOC" replay "$SCRATCH/sick.log" --map arena-items --method mcl -o "$SCRATCH/sick"
m="$SCRATCH/sick/metrics.json"
[ "$(json_get "$m" "m['laser']['source'], m['laser']['beams'], m['laser']['fov_deg'], m['laser']['max_range_m']")" = "log 181 180.0 8.0" ] \
  && pass || fail "laser of sick.log: $(json_get "$m" "m['laser']")"
[ "$(json_get "$m" "m['laser']['first_beam_deg']")" = "-90.0" ] && pass || fail "first beam: $(json_get "$m" "m['laser']")"
# Tracking from the true start in the right world: well within 0.5 m.
[ "$(json_get "$m" "m['position_error_m']['median'] < 0.5")" = "True" ] && pass || fail "mcl median: $(json_get "$m" "m['position_error_m']")"
# With --beams the world's laser is used and every scan must match it.
expect_bad_input "" "sick.log:[0-9]*: scan's first beam" \
  "$ANNLOC" replay "$SCRATCH/sick.log" --map arena-items --method dr --beams 181 -o "$SCRATCH/b"

# A real log: the raw MIT CSAIL excerpt (361 beams, 81.91 m = no echo) on
# the map built from its corrected excerpt.
T=src/annloc/experiments/testdata/mit-csail
expect_ok "$ANNLOC" map "$T/csail-corrected.log.gz" -o "$SCRATCH/csail.yaml"
expect_ok "$ANNLOC" replay "$T/mit-csail.clf.gz" --map "$SCRATCH/csail.yaml" --method dr -o "$SCRATCH/csail"
m="$SCRATCH/csail/metrics.json"
[ "$(json_get "$m" "m['laser']['beams'], m['laser']['fov_deg'], round(m['laser']['max_range_m'], 2), m['scans']")" = "361 180.0 81.91 60" ] \
  && pass || fail "laser of the CSAIL excerpt: $(json_get "$m" "m['laser'], m['scans']")"

# A simulated global run starts at a point of the path drawn from its seed:
# seeds 1 and 2 start in different places (fixed seeds, deterministic).
for s in 1 2; do
  expect_ok "$ANNLOC" localize rooms --method dr --scenario global --duration 5 --seed $s \
    -o "$SCRATCH/start$s"
done
first_truth() { sed -n 2p "$1/trajectory.csv" | cut -d, -f2,3; }
[ "$(first_truth "$SCRATCH/start1")" != "$(first_truth "$SCRATCH/start2")" ] \
  && pass || fail "global starts: $(first_truth "$SCRATCH/start1") and $(first_truth "$SCRATCH/start2")"
finish
