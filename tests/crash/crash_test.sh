#!/usr/bin/env bash
# Crash safety: `annloc experiment selection --quick` and `annloc train
# --quick` killed with SIGKILL at seeded random points leave no partial file
# under a final name (check_killed.py), and a rerun into the same place ends
# with the results of an uninterrupted run (compare_runs.py). A full disk
# (`ulimit -f` in a subshell, SIGXFSZ ignored so that writes fail with
# EFBIG) gives exit 2, one error line and nothing left.
#
#   crash_test.sh ANNLOC SCRATCH [KILLS]   (KILLS per command, default 4)
ANNLOC=$1 SCRATCH=$2 KILLS=${3:-4}
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/../cli/lib.sh"
HERE=$(dirname "$0")
RANDOM=2012  # the kill points are seeded

now_ms() { date +%s%3N; }

# killed_runs NAME REF_OUT CMD... (the output path is the last argument):
# KILLS runs killed at random points within the uninterrupted run's time,
# each checked, then rerun in the same place and compared with REF_OUT.
killed_runs() {
  local name=$1 ref=$2 ref_ms=$3 ignore=$4; shift 4
  local out=${*: -1} k delay
  for k in $(seq 1 "$KILLS"); do
    rm -rf "$out" "$(dirname "$out")/.$(basename "$out").tmp"
    # A point in the first 90% of the run (at least 50 ms in).
    delay=$(( 50 + (RANDOM * 32768 + RANDOM) % (ref_ms * 9 / 10 + 1) ))
    "$@" >/dev/null 2>&1 &
    local pid=$!
    sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    if python3 "$HERE/check_killed.py" "$ref" "$out" >"$SCRATCH/check.txt"; then pass; else
      fail "$name killed at ${delay} ms: $(grep -v '^compared' "$SCRATCH/check.txt" | head -3 | tr '\n' ';')"
    fi
    expect_ok "$@"
    if python3 "$HERE/../determinism/compare_runs.py" "$ref" "$out" --ignore "$ignore" >"$SCRATCH/cmp.txt"; then pass; else
      fail "$name rerun after a kill at ${delay} ms: $(grep -v '^compared' "$SCRATCH/cmp.txt" | head -3 | tr '\n' ';')"
    fi
    echo "$name: killed at ${delay} ms of ${ref_ms}, $(tail -1 "$SCRATCH/check.txt")"
  done
}

# The uninterrupted runs.
t0=$(now_ms)
expect_ok "$ANNLOC" experiment selection --quick --threads 2 -o "$SCRATCH/ref/selection"
sel_ms=$(( $(now_ms) - t0 ))
t0=$(now_ms)
expect_ok "$ANNLOC" train rooms --quick --threads 2 -o "$SCRATCH/ref/model"
train_ms=$(( $(now_ms) - t0 ))

# A resumed selection computes only the cells the killed run did not finish.
killed_runs selection "$SCRATCH/ref/selection" "$sel_ms" cells_computed,cells_skipped_existing \
  "$ANNLOC" experiment selection --quick --threads 2 -o "$SCRATCH/killed/selection"
killed_runs train "$SCRATCH/ref/model" "$train_ms" "" \
  "$ANNLOC" train rooms --quick --threads 2 -o "$SCRATCH/killed/model"

# full_disk KB CMD... (output path last): exit 2, one error line, nothing left.
full_disk() {
  local kb=$1; shift
  local out=${*: -1}
  rm -rf "$(dirname "$out")"; mkdir -p "$(dirname "$out")"
  ( trap '' XFSZ; ulimit -f "$kb"; exec "$@" ) >"$SCRATCH/out.txt" 2>"$SCRATCH/err.txt"
  local rc=$?
  if [ $rc -ne 2 ]; then fail "disk full at $kb KB: exit $rc: $* $(head -c 300 "$SCRATCH/err.txt")"; return; fi
  if ! grep -q '^annloc: error: ' "$SCRATCH/err.txt" || [ "$(grep -c '^annloc: error: ' "$SCRATCH/err.txt")" -ne 1 ]; then
    fail "disk full at $kb KB: not one error line: $(cat "$SCRATCH/err.txt")"; return; fi
  local left
  left=$(find "$(dirname "$out")" -mindepth 1 2>/dev/null | head -3)
  if [ -n "$left" ]; then fail "disk full at $kb KB left: $left"; return; fi
  echo "disk full at $kb KB: $(grep '^annloc: error: ' "$SCRATCH/err.txt")"
  pass
}
for kb in 4 16 64; do
  full_disk "$kb" "$ANNLOC" experiment selection --quick --threads 2 -o "$SCRATCH/full_sel_$kb/out"
  full_disk "$kb" "$ANNLOC" train rooms --quick --threads 2 -o "$SCRATCH/full_train_$kb/model"
done
finish
