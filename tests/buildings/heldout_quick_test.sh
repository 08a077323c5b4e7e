#!/usr/bin/env bash
# The held-out building check (scripts/heldout_buildings.py) on one small
# generated building with one laser and quick models: every user command
# exits 0 and writes a complete metrics.json with finite errors. Quick
# models carry no accuracy promise, so no thresholds on them.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/../cli/lib.sh"
ROOT=$(cd "$(dirname "$0")/../.." && pwd)

expect_ok python3 "$ROOT/scripts/heldout_buildings.py" "$ANNLOC" "$SCRATCH" --quick \
  --buildings lab --lasers sick-lms-1deg --seeds 1 --duration 30 --jobs 1
python3 - "$SCRATCH/heldout.csv" <<'PY' && pass || fail "table: $(cat "$SCRATCH/heldout.csv")"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
# 2 logs x (sequence, hybrid global, mcl) + 1 simulated seed
assert len(rows) == 7, len(rows)
for r in rows:
    assert r['exit'] == '0', r
    assert math.isfinite(float(r['median_error_m'])), r
PY
for m in "$SCRATCH"/lab/sick-lms-1deg/*/metrics.json; do
  python3 -c "
import json, math, sys
m = json.load(open(sys.argv[1])); e = m['position_error_m']
assert m['scans'] > 0 and e['count'] == m['scans'], (m['scans'], e)
assert all(math.isfinite(e[k]) for k in ('median', 'mean', 'max')), e" "$m" \
    && pass || fail "incomplete $m"
done
[ -s "$SCRATCH/heldout.md" ] && pass || fail "no markdown table"
finish
