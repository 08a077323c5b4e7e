#!/usr/bin/env bash
# Runs every benchmark program that was built, one after another (never in
# parallel: they measure the machine). Usage: bench/run.sh BUILD/bench
set -euo pipefail
dir=${1:-build/release/bench}
for b in nn_vs_fann raycast_bench sim_bench localization_bench; do
  if [ -x "$dir/$b" ]; then
    echo "== $b"
    "$dir/$b"
  fi
done
