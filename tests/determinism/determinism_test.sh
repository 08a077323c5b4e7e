#!/usr/bin/env bash
# Same seed, same bytes, whatever the thread count: each experiment's
# `--quick` run three times (2 threads, 2 threads again, 1 thread) and
# `annloc train --quick` likewise; every metrics.json (timing fields
# dropped by name, compare_runs.py), every .net and every model file must be
# equal. `compare` is left out: its quick run is the longest (about a
# minute) and experiments_test's CompareExperimentTest.QuickRunGoldenAndDeterministic
# already pins its 2-thread run to a golden and to a second run.
#
#   determinism_test.sh ANNLOC SCRATCH [EXPERIMENT...]
ANNLOC=$1 SCRATCH=$2
shift 2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/../cli/lib.sh"
COMPARE="python3 $(dirname "$0")/compare_runs.py"

if [ $# -gt 0 ]; then
  experiments=("$@")
else
  experiments=()
  for e in $("$ANNLOC" experiment list | awk '{print $1}'); do
    [ "$e" = compare ] || experiments+=("$e")
  done
fi
[ $# -gt 0 ] || [ ${#experiments[@]} -ge 5 ] && pass || fail "only ${#experiments[@]} experiments listed"

# same NAME A B: the two trees agree.
same() {
  if $COMPARE "$2" "$3" >"$SCRATCH/cmp.txt"; then pass; else
    fail "$1: $(grep -v '^compared' "$SCRATCH/cmp.txt" | head -5 | tr '\n' ';')"; fi
}

for e in "${experiments[@]}"; do
  start=$(date +%s)
  for run in "a 2" "b 2" "c 1"; do
    set -- $run
    expect_ok "$ANNLOC" experiment "$e" --quick --seed 3 --threads "$2" -o "$SCRATCH/$1/$e"
  done
  same "$e twice with 2 threads" "$SCRATCH/a/$e" "$SCRATCH/b/$e"
  same "$e with 2 and 1 threads" "$SCRATCH/a/$e" "$SCRATCH/c/$e"
  echo "$e: $(( $(date +%s) - start )) s"
done

for run in "a 2" "b 2" "c 1"; do
  set -- $run
  expect_ok "$ANNLOC" train rooms --quick --seed 3 --threads "$2" -o "$SCRATCH/$1/model"
done
same "train twice with 2 threads" "$SCRATCH/a/model" "$SCRATCH/b/model"
same "train with 2 and 1 threads" "$SCRATCH/a/model" "$SCRATCH/c/model"
# Everything but model.json's timing is byte for byte.
if diff -r -x model.json "$SCRATCH/a/model" "$SCRATCH/c/model" >/dev/null; then pass; else
  fail "model directories differ outside model.json"; fi
finish
