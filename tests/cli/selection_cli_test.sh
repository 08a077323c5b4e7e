#!/usr/bin/env bash
# `annloc experiment selection` through its flags: a tiny grid end
# to end, shards merged equal to the unsharded run, a killed run resumed
# equal to an uninterrupted one, and bad names / shards exit 2 naming the
# valid ones.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/lib.sh"

# A FANN .data file: 16 rows, y = 0.5 x0 - 0.25 x1 (x1 in {-1, 0, 1}).
python3 - "$SCRATCH/tiny.data" <<'PY'
import sys
rows = [(-1 + i / 8, (i % 3) - 1) for i in range(16)]
with open(sys.argv[1], "w") as f:
    f.write("16 2 1\n")
    for a, b in rows:
        f.write(f"{a} {b}\n{0.5 * a - 0.25 * b}\n")
PY

# The tiny grid: the FANN data and the built-in 'line' problem (reduced with
# --set, which must keep working beside the flags), 2 methods, 2 trainable
# functions plus THRESHOLD (listed as skipped): 2 x (2 + 2 x 2) = 12 cells.
GRID=(--data "$SCRATCH/tiny.data" --problems line --set line_points=8 --set line_headings=2
      --methods rprop,batch --activations LINEAR,SIGMOID_SYMMETRIC,THRESHOLD
      --epochs 30 --seeds 2 --seed 5)

# --- end to end ---------------------------------------------------------------
expect_ok "$ANNLOC" experiment selection "${GRID[@]}" --threads 2 -o "$SCRATCH/full"
grep -q "^selection: 12 of 12 cells done (12 trained" "$SCRATCH/out.txt" && pass ||
  fail "summary line: $(cat "$SCRATCH/out.txt")"
python3 - "$SCRATCH/full" <<'PY' && pass || fail "selection.json content"
import json, math, sys
d = json.load(open(sys.argv[1] + "/selection.json"))
assert d["complete"] and d["cells_total"] == 12 and d["cells_done"] == 12, d["cells_done"]
assert [p["name"] for p in d["problems"]] == ["line", "tiny"], d["problems"]
s = d["settings"]
assert s["epochs"] == 30 and s["seeds"] == 2 and s["seed"] == "5", s
assert s["methods"] == ["rprop", "batch"], s["methods"]
assert s["hidden_activations"] == ["LINEAR", "SIGMOID_SYMMETRIC"], s
assert len(d["method_grid"]) == 4 and len(d["activation_grid"]) == 8
for c in d["method_grid"] + d["activation_grid"]:
    assert c["status"] in ("ok", "diverged", "nan"), c
    assert len(c["per_seed"]) == 2, c
    for k in ("train_mse_fann", "train_mse", "test_mse", "best_epoch"):
        assert k in c, (k, c)
    if c["status"] != "nan":
        assert math.isfinite(c["test_mse"]) and 1 <= c["best_epoch"] <= 30, c
skipped = {s["function"]: s["reason"] for s in d["skipped_activations"]}
assert "THRESHOLD" in skipped and "derivative" in skipped["THRESHOLD"], skipped
for k in ("wall_seconds", "compute_seconds", "cells_per_second"):
    assert k not in json.dumps(d), k
PY
md="$SCRATCH/full/selection.md"
grep -q 'hidden \\ output' "$md" && pass || fail "no hidden x output table in selection.md"
grep -q 'The index of activation functions' "$md" && pass || fail "no function index table"
grep -q 'THRESHOLD: not trainable' "$md" && pass || fail "THRESHOLD not listed as skipped"
grep -q ' \*' "$md" && pass || fail "no best cell marked in the tables"
for f in method_test_mse activation_tiny_test_mse activation_line_train_mse_fann; do
  grep -q '^set object 1 rectangle' "$SCRATCH/full/figures/$f.gp" && pass ||
    fail "$f.gp outlines no best cell"
  if command -v gnuplot >/dev/null; then
    head -c 8 "$SCRATCH/full/figures/$f.png" | od -An -tx1 | grep -q "89 50 4e 47" && pass ||
      fail "$f.png is not a PNG"
  fi
done
grep -q 'Skipped THRESHOLD' "$SCRATCH/full/report.md" && pass || fail "report.md lacks the skip"

# A rerun trains nothing and leaves selection.json as it was (resume).
cp "$SCRATCH/full/selection.json" "$SCRATCH/full.json"
expect_ok "$ANNLOC" experiment selection "${GRID[@]}" --threads 1 -o "$SCRATCH/full"
grep -q "(0 trained .* 12 found done)" "$SCRATCH/out.txt" && pass ||
  fail "rerun retrained: $(cat "$SCRATCH/out.txt")"
cmp -s "$SCRATCH/full.json" "$SCRATCH/full/selection.json" && pass || fail "rerun changed selection.json"

# --- shards + merge -------------------------------------------------------------
expect_ok "$ANNLOC" experiment selection "${GRID[@]}" --threads 2 --shard 1/2 -o "$SCRATCH/s1"
grep -q "6 of 12 cells done (6 trained.*incomplete" "$SCRATCH/out.txt" && pass ||
  fail "shard 1/2: $(cat "$SCRATCH/out.txt")"
expect_ok "$ANNLOC" experiment selection "${GRID[@]}" --threads 1 --shard 2/2 -o "$SCRATCH/s2"
expect_ok "$ANNLOC" experiment selection --merge "$SCRATCH/s1" "$SCRATCH/s2" -o "$SCRATCH/merged"
grep -q "12 of 12 cells done (0 trained" "$SCRATCH/out.txt" && pass ||
  fail "merge: $(cat "$SCRATCH/out.txt")"
cmp -s "$SCRATCH/full.json" "$SCRATCH/merged/selection.json" && pass ||
  fail "shard 1/2 + 2/2 merged differs from the unsharded selection.json"
# The comma form of --merge, into one of its inputs.
expect_ok "$ANNLOC" experiment selection --merge "$SCRATCH/s1,$SCRATCH/s2" -o "$SCRATCH/s1"
cmp -s "$SCRATCH/full.json" "$SCRATCH/s1/selection.json" && pass || fail "merge into an input"

# --- stop and resume ------------------------------------------------------------
# Deterministic: stop after 5 cells (max_cells), then rerun.
expect_ok "$ANNLOC" experiment selection "${GRID[@]}" --set max_cells=5 --threads 2 \
  -o "$SCRATCH/part"
grep -q "5 of 12 cells done.*incomplete" "$SCRATCH/out.txt" && pass || fail "partial run"
expect_ok "$ANNLOC" experiment selection "${GRID[@]}" --threads 2 -o "$SCRATCH/part"
grep -q "(7 trained .* 5 found done)" "$SCRATCH/out.txt" && pass || fail "resume: $(cat "$SCRATCH/out.txt")"
cmp -s "$SCRATCH/full.json" "$SCRATCH/part/selection.json" && pass || fail "resumed run differs"
# A real SIGKILL once the first cell file exists, then the same command again.
SLOW=(--data "$SCRATCH/tiny.data" --methods all --activations LINEAR,SIGMOID_SYMMETRIC,ELLIOT
      --epochs 4000 --seeds 2 --set hidden=8)
expect_ok "$ANNLOC" experiment selection "${SLOW[@]}" --threads 2 -o "$SCRATCH/slow_ref"
"$ANNLOC" experiment selection "${SLOW[@]}" --threads 2 -o "$SCRATCH/killed" \
  >"$SCRATCH/killed.out" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  compgen -G "$SCRATCH/killed/cells/*.json" >/dev/null && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
n=$(ls "$SCRATCH/killed/cells/" | grep -c '\.json$')
echo "killed with $n of 17 cell files written"
python3 - "$SCRATCH/killed/cells" <<'PY' && pass || fail "a cell file of the killed run is not valid JSON"
import json, os, sys
for f in os.listdir(sys.argv[1]):
    if f.endswith(".json"):
        json.load(open(os.path.join(sys.argv[1], f)))
PY
expect_ok "$ANNLOC" experiment selection "${SLOW[@]}" --threads 2 -o "$SCRATCH/killed"
cmp -s "$SCRATCH/slow_ref/selection.json" "$SCRATCH/killed/selection.json" && pass ||
  fail "killed + rerun differs from the uninterrupted run"

# --- bad input: exit 2, one line naming the valid choices, no output ----------------
X="$SCRATCH/never"
expect_bad_input "$X" "unknown training method 'levenberg'.*incremental, batch, rprop, quickprop, sarprop" \
  "$ANNLOC" experiment selection --data "$SCRATCH/tiny.data" --methods rprop,levenberg -o "$X"
expect_bad_input "$X" "--activations: unknown activation function 'SWISH'.*SIGMOID_SYMMETRIC" \
  "$ANNLOC" experiment selection --data "$SCRATCH/tiny.data" --activations SIGMOID,SWISH -o "$X"
expect_bad_input "$X" "unknown problem 'rotation'.*rotation-vacant, rotation-items, line" \
  "$ANNLOC" experiment selection --problems rotation,line -o "$X"
for bad in 0/2 3/2 x 1/0 2; do
  expect_bad_input "$X" "shard '$bad'" \
    "$ANNLOC" experiment selection --data "$SCRATCH/tiny.data" --shard "$bad" -o "$X"
done
expect_bad_input "$X" "--epochs" "$ANNLOC" experiment selection --epochs 0 -o "$X"
expect_bad_input "$X" "--data" "$ANNLOC" experiment selection --data "$SCRATCH/missing.data" -o "$X"
expect_bad_input "$X" "--epochs and --set epochs" \
  "$ANNLOC" experiment selection --data "$SCRATCH/tiny.data" --epochs 5 --set epochs=6 -o "$X"
expect_bad_input "$X" "no plan.json" "$ANNLOC" experiment selection --merge "$SCRATCH/nothing" -o "$X"
expect_bad_input "$X" "takes no grid options" \
  "$ANNLOC" experiment selection --merge "$SCRATCH/s1" --epochs 5 -o "$X"

# --help names the flags.
expect_ok "$ANNLOC" experiment selection --help
for f in --problems --data --methods --activations --epochs --seeds --threads --shard --merge; do
  grep -q -- "$f" "$SCRATCH/out.txt" && pass || fail "--help lacks $f"
done

finish
