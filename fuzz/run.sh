#!/usr/bin/env bash
# Runs every libFuzzer target for SECONDS each on its corpus, with its
# dictionary, after replaying its regression inputs (every crash found so
# far). Usage: fuzz/run.sh BUILD_DIR SECONDS|--runs=N [TARGET...]
# With SECONDS, new inputs go to BUILD_DIR/fuzz-corpus/<target> (the seeds in
# fuzz/corpus are never modified). With --runs=N each target makes N
# mutations from the seeds alone with a fixed random seed, so a smoke run
# gives the same inputs on every machine; a crash is copied to
# fuzz/regressions/<target>/ and the script fails. Prints one line per
# target: execs/s, coverage (edges) and features.
set -u
BUILD=$(cd "$1" && pwd) SECONDS_EACH=$2; shift 2
RUNS=
case $SECONDS_EACH in --runs=*) RUNS=${SECONDS_EACH#--runs=} ;; esac
HERE=$(cd "$(dirname "$0")" && pwd)
TARGETS=("$@")
# rosbag is run when named: librosbag loads its encryption plugin at every
# open (about 100 runs a second), so the smoke run gives it its own count.
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(image map_yaml world fann_net fann_data carmen carmen_file dataset config model)
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$HERE/lsan.supp
status=0
for t in "${TARGETS[@]}"; do
  bin=$BUILD/fuzz/fuzz_$t
  [ -x "$bin" ] || { echo "fuzz: $bin not built" >&2; status=1; continue; }
  work=$BUILD/fuzz-corpus/$t
  [ -n "$RUNS" ] && work=$BUILD/fuzz-smoke/$t && rm -rf "$work"
  mkdir -p "$work" "$HERE/regressions/$t"
  # Regression inputs first: each must parse or be rejected cleanly.
  if [ -n "$(ls -A "$HERE/regressions/$t" 2>/dev/null)" ]; then
    if ! "$bin" -runs=0 "$HERE/regressions/$t"/* >"$work.regress.log" 2>&1; then
      echo "fuzz: $t: a regression input fails again (see $work.regress.log)" >&2
      status=1
      continue
    fi
  fi
  dict=()
  [ -f "$HERE/dict/$t.dict" ] && dict=(-dict="$HERE/dict/$t.dict")
  budget=(-max_total_time="$SECONDS_EACH")
  [ -n "$RUNS" ] && budget=(-runs="$RUNS" -seed=1)
  (cd "$work" && "$bin" "${dict[@]}" "${budget[@]}" -max_len=65536 \
      -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -artifact_prefix="$work/" \
      "$work" "$HERE/corpus/$t") >"$work.log" 2>&1
  rc=$?
  stats=$(grep -E '^#[0-9]+.*(DONE|pulse|NEW|REDUCE|INITED)' "$work.log" | tail -1)
  execs=$(grep -oE 'stat::average_exec_per_sec: *[0-9]+' "$work.log" | grep -oE '[0-9]+$')
  label="${SECONDS_EACH} s"
  [ -n "$RUNS" ] && label="$RUNS runs"
  echo "fuzz: $t: $label, ${execs:-?} execs/s, ${stats#*\#}"
  if [ $rc -ne 0 ]; then
    for a in "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-*; do
      [ -e "$a" ] && cp "$a" "$HERE/regressions/$t/" && echo "fuzz: $t: found $(basename "$a"), kept in fuzz/regressions/$t" >&2
    done
    tail -40 "$work.log" >&2
    status=1
  fi
done
exit $status
