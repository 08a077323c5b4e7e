#!/usr/bin/env bash
# A building annloc was not tuned on, as a user brings one: a generated lab
# (building_map.py), a drive through it written as a SLAM-corrected CARMEN
# log (180-degree SICK, 181 beams), `annloc train LOG` and `annloc replay LOG`
# scored against the log's own poses; and in simulation `annloc train MAP`
# with a 270-degree Hokuyo and `annloc localize MAP --model M`. Quick
# models: seconds per step.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/lib.sh"

json_get() { python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print($2)" "$1"; }

python3 "$(dirname "$0")/building_map.py" lab "$SCRATCH/lab" 7
expect_ok "$ANNLOC" drive "$SCRATCH/lab.yaml" --path loop --duration 60 --laser sick --max-range 30 \
  --seed 3 -o "$SCRATCH/drive.log"
# As a SLAM-corrected log: the scans' and odometry's poses are the true ones,
# no TRUEPOS lines.
awk '$1 == "TRUEPOS" { t = $2 " " $3 " " $4; next }
     $1 == "FLASER" && t != "" { k = 3 + $2; split(t, p, " ");
       $k = p[1]; $(k+1) = p[2]; $(k+2) = p[3]; $(k+3) = p[1]; $(k+4) = p[2]; $(k+5) = p[3] }
     $1 == "ODOM" && t != "" { split(t, p, " "); $2 = p[1]; $3 = p[2]; $4 = p[3] }
     { print }' "$SCRATCH/drive.log" >"$SCRATCH/corrected.log"
[ "$(grep -c '^TRUEPOS' "$SCRATCH/corrected.log")" = 0 ] && pass || fail "TRUEPOS left"

M=$SCRATCH/model
expect_ok "$ANNLOC" train "$SCRATCH/corrected.log" --quick -o "$M"
[ "$(json_get "$M/model.json" "m['laser']['beams'], m['encoding']['features']")" = "181 wall" ] \
  && pass || fail "model laser: $(json_get "$M/model.json" "m['laser']")"
expect_ok "$ANNLOC" replay "$SCRATCH/corrected.log" --model "$M" --method hybrid --scenario global \
  -o "$SCRATCH/hybrid"
m=$SCRATCH/hybrid/metrics.json
[ "$(json_get "$m" "m['truth'], m['time_to_localize_scans'] is not None and m['time_to_localize_scans'] <= 30")" = "log True" ] \
  && pass || fail "hybrid global: $(json_get "$m" "m['time_to_localize_scans'], m['position_error_m']")"
[ "$(json_get "$m" "m['position_error_m']['median'] < 0.1")" = "True" ] && pass || fail "hybrid error"
expect_ok "$ANNLOC" replay "$SCRATCH/corrected.log" --model "$M" --method sequence --scenario global \
  -o "$SCRATCH/sequence"
[ "$(json_get "$SCRATCH/sequence/metrics.json" "m['truth'], m['position_error_m']['count']")" = "log 601" ] \
  && pass || fail "sequence scoring"

# In simulation, on the map itself, with a 270-degree laser: the model runs
# in `localize` and is scored against the simulated truth.
H=$SCRATCH/hokuyo
expect_ok "$ANNLOC" train "$SCRATCH/lab.yaml" --laser hokuyo-utm30lx --quick -o "$H"
[ "$(json_get "$H/model.json" "m['laser']['beams'], m['encoding']['features']")" = "1081 wall" ] \
  && pass || fail "hokuyo model: $(json_get "$H/model.json" "m['laser']")"
expect_ok "$ANNLOC" localize "$SCRATCH/lab.yaml" --model "$H" --laser hokuyo-utm30lx \
  --method sequence --scenario global --duration 20 --seed 2 -o "$SCRATCH/sim"
[ "$(json_get "$SCRATCH/sim/metrics.json" "m['truth'], m['scans'] >= 50, m['scans'] == m['position_error_m']['count']")" = "simulation True True" ] \
  && pass || fail "simulated scoring: $(json_get "$SCRATCH/sim/metrics.json" "m['truth'], m['scans']")"
finish
