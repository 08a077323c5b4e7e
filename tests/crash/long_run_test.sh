#!/usr/bin/env bash
# Long runs in bounded memory: `annloc localize` writes its trajectory, its
# replay frames and its scores as the run goes, so the peak resident memory
# of a run 4 times longer grows by less than GROWTH_MB (both runs are long
# enough for the replay page to hold its most frames; the records of a run
# kept whole take about 13 KB each: 78 MB more for the longer run here). A long run killed (SIGKILL) part way leaves no file under a final
# name, and one whose disk fills up ends with exit 2, one error line and
# nothing left.
#
#   long_run_test.sh ANNLOC SCRATCH [GROWTH_MB]   (default 8)
ANNLOC=$1 SCRATCH=$2 GROWTH_MB=${3:-8}
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/../cli/lib.sh"

# peak_kb CMD...: the command's peak resident set (KB, getrusage of the child).
peak_kb() {
  python3 - "$@" <<'PY'
import resource, subprocess, sys
rc = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss if rc == 0 else -1)
PY
}

run() { echo "$ANNLOC" localize rooms --method dr --duration "$1" -o "$2"; }
short=$(peak_kb $(run 800 "$SCRATCH/short"))
long=$(peak_kb $(run 3200 "$SCRATCH/long"))
if [ "$short" -lt 0 ] || [ "$long" -lt 0 ]; then fail "a localize run failed"; else
  growth=$(( (long - short) / 1024 ))
  echo "peak RSS: 800 s run $((short / 1024)) MB, 3200 s run $((long / 1024)) MB (+$growth MB)"
  if [ "$growth" -lt "$GROWTH_MB" ]; then pass; else
    fail "a 4x longer run takes $growth MB more (bound $GROWTH_MB MB)"; fi
  # Every record is in the trajectory (its header and one line each).
  scans=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["scans"])' "$SCRATCH/long/metrics.json")
  if [ "$(($(wc -l <"$SCRATCH/long/trajectory.csv") - 1))" -eq "$scans" ]; then pass; else
    fail "trajectory.csv does not have the $scans scans of metrics.json"; fi
fi

# Killed part way (while its outputs are being written): nothing under the
# final names.
for delay in 0.5 1.5; do
  out=$SCRATCH/killed_$delay
  $(run 2000 "$out") >/dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  left=$(cd "$out" 2>/dev/null && ls trajectory.csv metrics.json map.png view.html 2>/dev/null)
  if [ -z "$left" ]; then pass; else fail "killed at $delay s, left: $left"; fi
done

# A full disk part way through the trajectory.
for kb in 64 256; do
  out=$SCRATCH/full_$kb/out
  mkdir -p "$(dirname "$out")"
  ( trap '' XFSZ; ulimit -f "$kb"; exec $(run 2000 "$out") ) >"$SCRATCH/out.txt" 2>"$SCRATCH/err.txt"
  rc=$?
  left=$(find "$(dirname "$out")" -mindepth 1 2>/dev/null | head -3)
  if [ $rc -eq 2 ] && [ "$(grep -c '^annloc: error: ' "$SCRATCH/err.txt")" -eq 1 ] && [ -z "$left" ]; then
    echo "disk full at $kb KB: $(grep '^annloc: error: ' "$SCRATCH/err.txt")"
    pass
  else
    fail "disk full at $kb KB: exit $rc, left '$left': $(head -c 300 "$SCRATCH/err.txt")"
  fi
done
finish
