#!/usr/bin/env bash
# `annloc drive` logs read by other tools: Unix timestamps from the fixed
# start 1,600,000,000 s (so the same seed gives the same bytes), a ROS bag
# made from one, and, when Debian's mrpt-apps is installed, MRPT's
# carmen2rawlog + rawlog-edit --info reading every observation (exit 77,
# skipped, without it).
#   carmen_mrpt_test.sh ANNLOC SCRATCH
set -u
ANNLOC=$1
SCRATCH=$2
SRC=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$SCRATCH"
mkdir -p "$SCRATCH"
source "$SRC/tests/cli/lib.sh"

expect_ok "$ANNLOC" drive arena-items --path loop --duration 20 --seed 7 -o "$SCRATCH/a.log"
expect_ok "$ANNLOC" drive arena-items --path loop --duration 20 --seed 7 -o "$SCRATCH/b.log"
if cmp -s "$SCRATCH/a.log" "$SCRATCH/b.log"; then pass; else fail "same seed, other bytes"; fi
# The first step at the start time, the last 20 s later (0.1 s steps).
first=$(awk '$1 == "ODOM" {print $(NF-2); exit}' "$SCRATCH/a.log")
last=$(awk '$1 == "ODOM" {t = $(NF-2)} END {print t}' "$SCRATCH/a.log")
if [ "$first" = "1600000000.000000" ] && [ "$last" = "1600000020.000000" ]; then pass; else
  fail "drive timestamps run $first .. $last, expected 1600000000.000000 .. 1600000020.000000"; fi
scans=$(grep -c '^ROBOTLASER1 ' "$SCRATCH/a.log")
# A bag needs valid ROS times; it keeps every scan and reference pose.
expect_ok "$ANNLOC" bag from-carmen "$SCRATCH/a.log" -o "$SCRATCH/a.bag"
expect_ok "$ANNLOC" bag to-carmen "$SCRATCH/a.bag" -o "$SCRATCH/a2.log"
if [ "$(grep -c '^ROBOTLASER1 ' "$SCRATCH/a2.log")" -eq "$scans" ] &&
   [ "$(grep -c '^TRUEPOS ' "$SCRATCH/a2.log")" -eq "$scans" ]; then pass; else
  fail "drive -> bag -> CARMEN lost scans or reference poses"; fi

if ! command -v carmen2rawlog >/dev/null || ! command -v rawlog-edit >/dev/null; then
  finish >/dev/null
  [ "$FAILS" -eq 0 ] || exit 1
  echo "mrpt-apps is not installed: MRPT round trip skipped"
  exit 77
fi
expect_ok carmen2rawlog -q -w -i "$SCRATCH/a.log" -o "$SCRATCH/a.rawlog"
rawlog-edit --info -i "$SCRATCH/a.rawlog" >"$SCRATCH/info.txt" 2>&1
# One odometry and one laser observation per scan.
odo=$(sed -n 's|^Sensor.*: *ODOMETRY / *\([0-9]*\) .*|\1|p' "$SCRATCH/info.txt")
las=$(sed -n 's|^Sensor.*: *ROBOTLASER1 / *\([0-9]*\) .*|\1|p' "$SCRATCH/info.txt")
if [ "$odo" = "$scans" ] && [ "$las" = "$scans" ]; then pass; else
  fail "rawlog-edit --info: $odo odometry and $las laser observations, expected $scans each: \
$(cat "$SCRATCH/info.txt")"; fi
# The TRUEPOS poses reach MRPT's ground-truth file (MRPT 2.5.8 scales the
# CARMEN time by 1e-6 instead of 1e6, so its stamps all fall within a few
# microseconds and the file keeps at least one pose, not one per stamp).
if [ -f "$SCRATCH/a.gt.txt" ] && [ "$(grep -vc '^%' "$SCRATCH/a.gt.txt")" -ge 1 ]; then pass; else
  fail "no ground-truth pose in $SCRATCH/a.gt.txt"; fi
finish
