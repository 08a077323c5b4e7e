#!/usr/bin/env bash
# Soak of annloc_node: the whole raw MIT CSAIL log as a bag (1988 scans,
# 424 s), looped for SOAK_S seconds of bag time (default 3600) at the
# fastest rate of RATES the node keeps up with (no scan dropped in one
# probe pass of the bag), with the hybrid on a model and the parameters of
# ros/config/csail.yaml. Prints the node's resident memory (VmRSS) after the
# first loop and after the last (each loop starts with a
# global_localization: the clock jumps back to the bag's start), their ratio, and the scans received /
# dropped; exits 1 when the last is more than 10 % above the first.
#
#   bench/ros_soak.sh [BUILD]        # BUILD: build/release
# Environment: SOAK_S (bag seconds, default 3600), RATES (playback rates
# tried, fastest first, default "8 4 2"), SOAK_MODEL_QUICK=1 (a quick
# model; default: the full `annloc train`).
#
# A private master on a free loopback port, private ROS_HOME / ROS_LOG_DIR;
# every process started here is ended by its pid on exit.
set -u
BUILD=${1:-build/release}
ANNLOC=$BUILD/apps/annloc
NODE=$BUILD/ros/annloc_node
SRC=$(cd "$(dirname "$0")/.." && pwd)
SOAK_S=${SOAK_S:-3600}
RATES=${RATES:-8 4 2}
PY=/usr/bin/python3
PLAY=/usr/lib/rosbag/play
[ -x "$NODE" ] || { echo "ros_soak: no $NODE (ROS 1 not installed?)"; exit 0; }
W=$(mktemp -d)
source "$SRC/tests/ros/procs.sh"
cleanup() {
  stop_all
  rm -rf "$W"
}
trap cleanup EXIT

"$ANNLOC" map "$SRC/data/mit-csail/csail-corrected.log.gz" -o "$W/map.yaml" --max-range 20 \
  2>/dev/null || exit 1
"$ANNLOC" bag from-carmen "$SRC/data/mit-csail/mit-csail.clf.gz" \
  --pairing "$SRC/data/mit-csail/csail-corrected-to-raw.txt" -o "$W/csail.bag" || exit 1
quick=()
[ "${SOAK_MODEL_QUICK:-0}" = 1 ] && quick=(--quick)
"$ANNLOC" train "$W/map.yaml" --beams 361 --fov-deg 180 --max-range 20 "${quick[@]}" \
  -o "$W/model" 2>/dev/null || exit 1
BAG_S=$($PY -c "import rosbag; b = rosbag.Bag('$W/csail.bag'); print(b.get_end_time() - b.get_start_time())")

export ROS_HOME="$W/ros_home" ROS_LOG_DIR="$W/ros_log" ROS_IP=127.0.0.1
unset ROS_HOSTNAME
PORT=$($PY -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$PORT
rosmaster --core -p "$PORT" >"$W/master.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do rosparam set /use_sim_time true 2>/dev/null && break; sleep 0.2; done

status_value() {  # KEY: the node's last ~status value of KEY
  timeout -k 1 10 rostopic echo -n 1 /annloc_node/status 2>/dev/null |
    grep -A1 "key: \"$1\"" | sed -n 's/.*value: "\([^"]*\)".*/\1/p'
}
start_node() {
  "$NODE" __name:=annloc_node _map_file:="$W/map.yaml" _model:="$W/model" _method:=hybrid \
    _min_particles:=2000 _max_particles:=5000 _laser_max_beams:=60 _resample_interval:=1 \
    _update_min_d:=0.0 _update_min_a:=0.0 _laser_max_range:=20.0 \
    _global_particles:=100000 _recovery_alpha_slow:=0.001 _recovery_alpha_fast:=0.1 >"$W/node.log" 2>&1 &
  NODE_PID=$!
  PIDS+=($NODE_PID)
  for _ in $(seq 150); do rosservice list 2>/dev/null | grep -qx /global_localization && return; sleep 0.2; done
  echo "ros_soak: the node did not come up: $(tail -3 "$W/node.log")"
  exit 1
}
rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status"; }
# Plays the bag once at RATE after a global_localization (the bag starts
# before its first reference pose); sets DROPPED.
play_once() {
  rosservice call /global_localization >/dev/null 2>&1
  "$PLAY" --clock -q -r "$1" -d 0.5 "$W/csail.bag" >/dev/null 2>&1
  sleep 2
  DROPPED=$(status_value scans_dropped)
}

# The fastest rate without a drop, on a fresh node each time.
RATE=
for r in $RATES; do
  start_node
  play_once "$r"
  stop_pid "$NODE_PID"
  echo "probe: rate ${r}x: ${DROPPED:-?} scans dropped"
  if [ "${DROPPED:-1}" = 0 ]; then RATE=$r; break; fi
done
[ -n "$RATE" ] || { echo "ros_soak: the node drops scans at every rate of '$RATES'"; exit 1; }

LOOPS=$($PY -c "import math; print(max(2, math.ceil($SOAK_S / $BAG_S)))")
echo "soak: $LOOPS loops of the ${BAG_S%.*} s bag at ${RATE}x (~$($PY -c "print(round($LOOPS * $BAG_S / $RATE / 60, 1))") min)"
start_node
cpu0=$(awk '{print $14 + $15}' /proc/$NODE_PID/stat)
t0=$(date +%s.%N)
for i in $(seq "$LOOPS"); do
  play_once "$RATE"
  rss=$(rss_kb "$NODE_PID")
  [ "$i" = 1 ] && first=$rss
  echo "loop $i: VmRSS $rss kB, scans received $(status_value scans_received), dropped $DROPPED"
done
last=$rss
cpu1=$(awk '{print $14 + $15}' /proc/$NODE_PID/stat)
t1=$(date +%s.%N)
stop_pid "$NODE_PID"
echo "rss_after_first_loop_kb: $first"
echo "rss_after_last_loop_kb: $last"
echo "rss_ratio_last_first: $($PY -c "print(round($last / $first, 4))")"
echo "node_cpu_share: $($PY -c "print(round(($cpu1 - $cpu0) / $(getconf CLK_TCK) / ($t1 - $t0) * 100, 1))") % of a core"
$PY -c "import sys; sys.exit(0 if $last <= 1.1 * $first else 1)" || {
  echo "ros_soak: FAIL: resident memory grew by more than 10 %"
  exit 1
}
