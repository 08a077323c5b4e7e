#!/usr/bin/env bash
# Runs every benchmark program that was built, one after another (never in
# parallel: they measure the machine), and ends with one table of every
# ratio to a peer (annloc / FANN, annloc / MRPT) measured in this run, with
# the machine it ran on.
#
#   bench/run.sh [BUILD/bench] [--quick] [--only "PROG ..."] [--markdown FILE]
#
# --quick          short runs (smoke test; the figures are not meaningful)
# --only LIST      run only these programs (default: all that were built)
# Environment: ROUNDS (interleaved rounds of the nn programs, default 3),
# EPOCHS (nn_vs_fann's epochs per run, default 200), REPS (Google Benchmark
# repetitions, default 5), MCL_SCANS (first scans of the CSAIL log for
# mcl_vs_mrpt, default all); smaller values for a busy machine. SOAK_S
# (bag seconds of bench/ros_soak.sh, the node's soak; default 3600, 0 skips).
# --markdown FILE  also write the table and the full output as Markdown to
#                  FILE (docs/benchmarks.md is made this way, never by hand)
# --from-log LOG   run nothing: make the table (and --markdown) from LOG, the
#                  saved output of an earlier bench/run.sh
#
# Each program prints its ratios as lines
#   ratio: PAIR | WHAT | ANNLOC | PEER | RATIO
# (RATIO > 1: annloc is faster); this script only collects them, adding the
# load average at the moment each was printed (the machine is measured as it
# was: on a busy one the ratios are noisy).
set -euo pipefail
shopt -s extglob
dir=build/release/bench
quick=0
from_log=
only=
markdown=
all_args="$*"
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --markdown) markdown=${2:?--markdown needs a file}; shift ;;
    --only) only=${2:?--only needs a list}; shift ;;
    --from-log) from_log=${2:?--from-log needs a file}; shift ;;
    -*) echo "usage: bench/run.sh [BUILD/bench] [--quick] [--only LIST] [--markdown FILE]" >&2; exit 2 ;;
    *) dir=$1 ;;
  esac
  shift
done

cmdline="$(for v in ROUNDS EPOCHS REPS MCL_SCANS; do [ -z "${!v:-}" ] || printf '%s=%s ' "$v" "${!v}"; done)bench/run.sh ${all_args}"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
reps=${REPS:-5}
[ "$quick" = 1 ] && reps=1
machine() {
  local cpu cores load
  cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n1)
  cores=$(nproc)
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  echo "machine: ${cpu:-unknown CPU}, ${cores} hardware threads, $(uname -sr), load average ${load}"
}
if [ -n "$from_log" ]; then
  # The programs' output of that run, without its closing table.
  sed -e 's/\x1b\[[0-9;]*m//g' -e '/^== every ratio of this run/,$d' "$from_log" > "$log"
  start_machine=$(sed -n 's/ (at start)$//; /^machine: /{p;q}' "$log")
  end_machine=$(sed -n 's/ (at end)$//p' "$from_log" | grep '^machine: ' | tail -n1)
else
start_machine=$(machine)
{
  echo "$start_machine (at start)"
  echo "command: $cmdline"
  echo "date: $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
} | tee -a "$log"

run() {  # name, args...
  local b=$1
  shift
  if [ -n "$only" ] && [[ " $only " != *" $b "* ]]; then return 0; fi
  if [ -x "$dir/$b" ]; then
    echo "== $b $*" | tee -a "$log"
    # Each ratio line gets the 1-minute load average at the moment it was
    # printed, as a sixth field.
    "$dir/$b" "$@" 2>&1 | while IFS= read -r line; do
      line=${line//$'\e'\[*([0-9;])m/}  # colour codes (Google Benchmark's)
      case "$line" in
        ratio:*) printf '%s | %s\n' "$line" "$(cut -d' ' -f1 /proc/loadavg)" ;;
        *) printf '%s\n' "$line" ;;
      esac
    done | tee -a "$log"
  fi
}
gb=(--benchmark_repetitions=$reps --benchmark_report_aggregates_only=false --benchmark_color=false)
if [ "$quick" = 1 ]; then
  run nn_vs_fann --quick
  run nn_whole_job --quick
  run raycast_bench --benchmark_min_time=0.05 --benchmark_color=false --benchmark_filter='OneThread|Mrpt'
  run mcl_vs_mrpt --quick
  run cascade_vs_fann --quick
  run sim_bench --benchmark_min_time=0.05
  run localization_bench --benchmark_min_time=0.05
else
  run nn_whole_job --rounds "${ROUNDS:-3}"
  run nn_vs_fann --epochs "${EPOCHS:-200}" --rounds "${ROUNDS:-3}"
  run raycast_bench "${gb[@]}" --benchmark_display_aggregates_only=true
  run mcl_vs_mrpt ${MCL_SCANS:+--scans "$MCL_SCANS"}
  run cascade_vs_fann
  run sim_bench
  run localization_bench
  # Optional: the annloc_node soak (an hour of bag time; SOAK_S=0 skips it).
  if [ "${SOAK_S:-3600}" != 0 ] && [ -x "$dir/../ros/annloc_node" ] &&
     { [ -z "$only" ] || [[ " $only " == *" ros_soak "* ]]; }; then
    echo "== ros_soak" | tee -a "$log"
    bash "$(dirname "$0")/ros_soak.sh" "$dir/.." 2>&1 | tee -a "$log" || true
  fi
fi
end_machine=$(machine)
fi

table() {
  echo "| pair | what | annloc | peer | ratio (> 1: annloc faster) | load average |"
  echo "| --- | --- | --- | --- | --- | --- |"
  grep '^ratio: ' "$log" | sed 's/^ratio: //' |
    awk -F' [|] ' '{ printf "| %s | %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5, $6 }'
}
echo
echo "== every ratio of this run"
echo "$start_machine (at start)"
echo "$end_machine (at end)"
table

if [ -n "$markdown" ]; then
  mkdir -p "$(dirname "$markdown")"
  {
    echo "# Benchmarks"
    echo
    echo "Generated by \`$cmdline\` (do not edit by hand)."
    echo "Every ratio is measured in the same run against the peer (libfann 2.2, MRPT), on"
    echo "the machine below; timings on a machine shared with other work are noisy, so the"
    echo "programs interleave the engines and report medians of repetitions."
    echo
    echo "- $start_machine (at start)"
    echo "- $end_machine (at end)"
    echo
    echo "## Every ratio"
    echo
    table
    echo
    echo "## Full output"
    echo
    echo '```'
    grep -v '^ratio: ' "$log"
    echo '```'
  } | sed -e 's/\x1b\[[0-9;]*m//g' > "$markdown.tmp"
  mv "$markdown.tmp" "$markdown"
  echo "wrote $markdown"
fi
