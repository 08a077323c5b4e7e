#!/usr/bin/env bash
# train + replay on a shipped log excerpt, localize with a model, and the
# bad inputs of models: another laser, another map, a damaged file, a log
# too short to score.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/lib.sh"

json_get() { python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print($2)" "$1"; }

T=src/annloc/experiments/testdata/mit-csail
LOG=$T/csail-corrected.log.gz
M=$SCRATCH/csail_model
expect_ok "$ANNLOC" train "$LOG" --quick --seed 3 -o "$M"
[ -f "$M/model.json" ] && [ -f "$M/map.yaml" ] && pass || fail "model files missing"
[ "$(json_get "$M/model.json" "m['laser']['beams'], m['encoding']['features'], m['training']['seed']")" = "361 wall 3" ] \
  && pass || fail "model.json: $(json_get "$M/model.json" "m['laser'], m['encoding']")"
# Same inputs and seed: the same network files.
expect_ok "$ANNLOC" train "$LOG" --quick --seed 3 --threads 1 -o "$SCRATCH/again"
(cd "$M" && find . -name '*.net' -o -name '*.pgm' | sort | xargs sha256sum) >"$SCRATCH/a.sum"
(cd "$SCRATCH/again" && find . -name '*.net' -o -name '*.pgm' | sort | xargs sha256sum) >"$SCRATCH/b.sum"
cmp -s "$SCRATCH/a.sum" "$SCRATCH/b.sum" && [ -s "$SCRATCH/a.sum" ] && pass || fail "retraining changed the files"

# Replay the corrected log against its own poses (no TRUEPOS lines).
for method in sequence hybrid mcl; do
  expect_ok "$ANNLOC" replay "$LOG" --model "$M" --method $method --scenario global -o "$SCRATCH/r_$method"
  m="$SCRATCH/r_$method/metrics.json"
  [ "$(json_get "$m" "m['truth'], m['scans'], m['position_error_m']['count']")" = "log 60 60" ] \
    && pass || fail "$method scoring: $(json_get "$m" "m['truth'], m['position_error_m']")"
  [ "$(json_get "$m" "sorted(m['update_us'].keys())")" = "['median', 'p95']" ] && pass || fail "update_us"
done
# MCL and the hybrid find the robot on the map the model carries.
[ "$(json_get "$SCRATCH/r_hybrid/metrics.json" "m['success'] and m['position_error_m']['median'] < 0.3")" = "True" ] \
  && pass || fail "hybrid: $(json_get "$SCRATCH/r_hybrid/metrics.json" "m['position_error_m'], m['time_to_localize_scans']")"
# The raw log (its own odometry) with the pairing: every scan from the first
# paired one to the last, scored at the paired ones against their corrected
# poses, as the real-data experiment scores it.
RAW=$T/mit-csail.clf.gz PAIRS=$T/csail-corrected-to-raw.txt
expect_ok "$ANNLOC" replay "$RAW" --pairing "$PAIRS" --model "$M" --method mcl -o "$SCRATCH/paired"
m="$SCRATCH/paired/metrics.json"
[ "$(json_get "$m" "m['truth'], m['pairing'] == '$PAIRS', m['scans'], m['position_error_m']['count'], m['held_out_segments']['scans']")" = "pairing True 60 60 12" ] \
  && pass || fail "pairing scoring: $(json_get "$m" "m['truth'], m['scans'], m['position_error_m']")"
[ "$(json_get "$m" "m['position_error_m']['median'] < 0.3")" = "True" ] && pass || fail "paired mcl tracking"
expect_ok "$ANNLOC" replay "$LOG" --model "$M" --method mcl --truth none -o "$SCRATCH/unscored"
[ "$(json_get "$SCRATCH/unscored/metrics.json" "m['truth'], m['success']")" = "none False" ] && pass || fail "truth none"

# Bad input: exit 2, one line, no output directory.
expect_ok "$ANNLOC" drive arena-items --path loop --duration 10 --seed 7 --laser sick -o "$SCRATCH/sick.log"
expect_bad_input "$SCRATCH/bad1" "reads 361 beams.*has 181 beams" \
  "$ANNLOC" replay "$SCRATCH/sick.log" --model "$M" --map arena-items --method ann -o "$SCRATCH/bad1"
expect_bad_input "$SCRATCH/bad2" "trained on map fnv1a64:[0-9a-f]*, .* is map fnv1a64:" \
  "$ANNLOC" replay "$LOG" --model "$M" --map arena-items --method sequence -o "$SCRATCH/bad2"
cp -r "$M" "$SCRATCH/damaged"
head -c 100 "$M/member_0/region_0.net" >"$SCRATCH/damaged/member_0/region_0.net"
expect_bad_input "$SCRATCH/bad3" "damaged/member_0/region_0.net: checksum" \
  "$ANNLOC" replay "$LOG" --model "$SCRATCH/damaged" --method sequence -o "$SCRATCH/bad3"
cp "$M/member_0/region_0.net" "$SCRATCH/damaged/member_0/region_0.net"
rm "$SCRATCH/damaged/profile/region_0.net"
expect_bad_input "$SCRATCH/bad4" "region_0.net: missing" \
  "$ANNLOC" replay "$LOG" --model "$SCRATCH/damaged" --method sequence -o "$SCRATCH/bad4"
# A pairing that does not match the log names the file and its line.
expect_bad_input "$SCRATCH/bad6" "csail-corrected-to-raw.txt:3: raw odometry .* differs from scan 0 of" \
  "$ANNLOC" replay "$LOG" --pairing "$PAIRS" --model "$M" --method mcl -o "$SCRATCH/bad6"
awk '$1 == 59 { $2 = 99 } { print }' "$PAIRS" >"$SCRATCH/pairs.txt"
expect_bad_input "$SCRATCH/bad7" "pairs.txt:62: raw scan 99, but .* has 60 front-laser scans" \
  "$ANNLOC" replay "$RAW" --pairing "$SCRATCH/pairs.txt" --model "$M" --method mcl -o "$SCRATCH/bad7"
expect_bad_input "$SCRATCH/bad8" "with --pairing the reference poses are the pairing's" \
  "$ANNLOC" replay "$RAW" --pairing "$PAIRS" --truth log --model "$M" --method mcl -o "$SCRATCH/bad8"
expect_bad_input "$SCRATCH/bad9" "--truth pairing needs --pairing" \
  "$ANNLOC" replay "$LOG" --truth pairing --model "$M" --method mcl -o "$SCRATCH/bad9"
zcat "$LOG" | awk '/^FLASER/ { n++ } n <= 5 { print }' >"$SCRATCH/short.log"
expect_bad_input "$SCRATCH/bad5" "5 scans with a reference pose, at least 10 needed" \
  "$ANNLOC" replay "$SCRATCH/short.log" --model "$M" --method mcl --allow-other-map -o "$SCRATCH/bad5"
finish
