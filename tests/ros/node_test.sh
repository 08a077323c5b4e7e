#!/usr/bin/env bash
# annloc_node on a real ROS 1 master with real messages: the MIT CSAIL map
# built by `annloc map`, an excerpt of the raw CSAIL log made a bag by
# `annloc bag from-carmen`, played at 2x real time with --clock.
#   1. tracking from /initialpose (MCL): median error <= 5 cm at the
#      reference poses;
#   2. global localization after the global_localization service (the
#      hybrid on a model trained by `annloc train --quick` on the map): 10
#      consecutive reference poses within 0.5 m in the first 30 scans
#      (one seed here; tests/ros/node_core_test.cc runs three);
#   3. a kidnapping: 40 scans of tracking, then the robot is 14 m away
#      (kidnap_bag.py: scans 400 on, odometry unaware of the jump): the node
#      finds it again (10 consecutive reference poses within 0.5 m);
#   all three: map -> odom for every scan, no scan dropped (the node's count);
#   4. a scan of another geometry: one error, the node goes on with MCL; a
#      model for another laser: the same;
#   5. bad input: no map and no ~map_file, malformed parameters, a model
#      for another map, a bag without the chosen topic; the bag <-> CARMEN
#      round trip; `annloc replay` and `annloc train` reading a bag.
# The master runs on a free loopback port with a private ROS_HOME and
# ROS_LOG_DIR; every process started here is ended by its pid on exit.
#
#   node_test.sh ANNLOC ANNLOC_NODE SCRATCH
set -u
ANNLOC=$1
NODE=$2
SCRATCH=$3
SRC=$(cd "$(dirname "$0")/../.." && pwd)
PY=/usr/bin/python3
# rosbag's C++ tools themselves: `rosbag play|record` are Python wrappers
# whose child would outlive a signal to the wrapper's pid.
ROSBAG_PLAY=/usr/lib/rosbag/play
ROSBAG_RECORD=/usr/lib/rosbag/record
rm -rf "$SCRATCH"
mkdir -p "$SCRATCH"
source "$SRC/tests/cli/lib.sh"

source "$SRC/tests/ros/procs.sh"
trap stop_all EXIT
stop() { stop_pid "$1"; }

# The map and the bag: scans 61..260 of the raw log (the first paired one
# on), 42 s of log.
FIRST=61
COUNT=${ANNLOC_ROS_TEST_SCANS:-200}
"$ANNLOC" map "$SRC/data/mit-csail/csail-corrected.log.gz" -o "$SCRATCH/map.yaml" \
  --max-range 20 2>"$SCRATCH/map.err" || { fail "annloc map: $(cat "$SCRATCH/map.err")"; exit 1; }
t0=$(date +%s.%N)
"$ANNLOC" bag from-carmen "$SRC/data/mit-csail/mit-csail.clf.gz" \
  --pairing "$SRC/data/mit-csail/csail-corrected-to-raw.txt" --first $FIRST --count "$COUNT" \
  -o "$SCRATCH/track.bag" 2>"$SCRATCH/bag.err" || { fail "bag: $(cat "$SCRATCH/bag.err")"; exit 1; }
cat "$SCRATCH/bag.err"
# Global localization needs the first 30 scans only.
"$ANNLOC" bag from-carmen "$SRC/data/mit-csail/mit-csail.clf.gz" \
  --pairing "$SRC/data/mit-csail/csail-corrected-to-raw.txt" --first $FIRST --count 100 \
  -o "$SCRATCH/global.bag" 2>"$SCRATCH/bag.err" || { fail "bag: $(cat "$SCRATCH/bag.err")"; exit 1; }

# The model of the hybrid: trained on the map for the CSAIL laser.
"$ANNLOC" train "$SCRATCH/map.yaml" --beams 361 --fov-deg 180 --max-range 20 --quick \
  -o "$SCRATCH/model" 2>"$SCRATCH/train.err" || { fail "train: $(cat "$SCRATCH/train.err")"; exit 1; }

export ROS_HOME="$SCRATCH/ros_home" ROS_LOG_DIR="$SCRATCH/ros_log" ROS_IP=127.0.0.1
unset ROS_HOSTNAME
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
PORT=$($PY -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$PORT
rosmaster --core -p "$PORT" >"$SCRATCH/master.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do rosparam set /use_sim_time true 2>/dev/null && break; sleep 0.2; done
rosparam get /use_sim_time >/dev/null 2>&1 || { fail "the master did not start"; exit 1; }

# The filter settings of the real experiment's CSAIL runs.
PARAMS=(_map_file:="$SCRATCH/map.yaml" _min_particles:=2000 _laser_max_beams:=60
        _resample_interval:=1 _update_min_d:=0.0 _update_min_a:=0.0 _laser_max_range:=20.0)

wait_for_service() {
  for _ in $(seq 150); do rosservice list 2>/dev/null | grep -qx "$1" && return 0; sleep 0.2; done
  return 1
}

# run NAME NODE_ARGS...: starts the node, prepares it (the function named
# prepare_NAME), records, plays the bag at 2x, stops everything.
run() {
  local name=$1; shift
  "$NODE" __name:=annloc_node "$@" >"$SCRATCH/$name.node.log" 2>&1 &
  local node=$!
  PIDS+=($node)
  wait_for_service /global_localization || { fail "$name: the node did not come up: \
$(tail -5 "$SCRATCH/$name.node.log")"; stop $node; return; }
  "prepare_$name"
  "$ROSBAG_RECORD" -O "$SCRATCH/$name.rec.bag" /amcl_pose /tf /annloc_node/status \
    __name:=recorder >"$SCRATCH/$name.rec.log" 2>&1 &
  local rec=$!
  PIDS+=($rec)
  for _ in $(seq 100); do
    rostopic info /amcl_pose 2>/dev/null | grep -q '/recorder' && break; sleep 0.1
  done
  local cpu0 cpu1 w0 w1
  cpu0=$(awk '{print $14 + $15}' /proc/$node/stat)
  w0=$(date +%s.%N)
  # --keep-alive: rosbag play would exit right after publishing the last
  # scan, before the node has it; it is stopped once its progress line
  # ("Duration: played / total") shows the whole bag played, plus 1 s.
  "$ROSBAG_PLAY" --clock -r 2 -d 0.5 -k "$SCRATCH/$BAG" >"$SCRATCH/$name.play.log" 2>&1 &
  local play=$!
  PIDS+=($play)
  for _ in $(seq 1200); do
    sleep 0.2
    tr '\r' '\n' <"$SCRATCH/$name.play.log" |
      sed -n 's|.*Duration: \([0-9.][0-9.]*\) / \([0-9.][0-9.]*\) .*|\1 \2|p' | tail -1 |
      awk '{exit !($1 + 0 >= $2 + 0)} END {if (NR == 0) exit 1}' && break
  done
  # Then until the node has worked off its queue (~status: as many scans
  # processed as received), at most 60 s.
  local st rcv prc
  for _ in $(seq 60); do
    st=$(timeout 5 rostopic echo -n 1 /annloc_node/status 2>/dev/null)
    rcv=$(grep -A1 'key: "scans_received"' <<<"$st" | sed -n 's/.*value: "\([0-9]*\)".*/\1/p')
    prc=$(grep -A1 'key: "scans_processed"' <<<"$st" | sed -n 's/.*value: "\([0-9]*\)".*/\1/p')
    [ -n "$rcv" ] && [ "$rcv" = "$prc" ] && break
    sleep 1
  done
  sleep 0.5
  stop $play
  cpu1=$(awk '{print $14 + $15}' /proc/$node/stat)
  w1=$(date +%s.%N)
  stop $rec
  stop $node
  echo "$name: node CPU $(echo "($cpu1 - $cpu0) / $(getconf CLK_TCK) / ($w1 - $w0) * 100" | bc -l | \
    xargs printf '%.1f')% of a core over $(echo "$w1 - $w0" | bc -l | xargs printf '%.1f') s"
  if $PY "$SRC/tests/ros/check_run.py" "$SCRATCH/$BAG" "$SCRATCH/$name.rec.bag" "$name" \
      --json "$SCRATCH/$name.json" >"$SCRATCH/$name.check.txt" 2>&1; then
    pass
  else
    fail "$name: $(grep FAIL "$SCRATCH/$name.check.txt")"
  fi
  cat "$SCRATCH/$name.check.txt"
}

# 1. Tracking from /initialpose: the reference pose of the first scan.
# publish_initialpose X Y A: /initialpose with 0.1 m and 5 deg deviations.
publish_initialpose() {
  local x=$1 y=$2 a=$3 qz qw
  qz=$(echo "s($a / 2)" | bc -l)
  qw=$(echo "c($a / 2)" | bc -l)
  rostopic pub -1 /initialpose geometry_msgs/PoseWithCovarianceStamped \
    "{header: {frame_id: map}, pose: {pose: {position: {x: $x, y: $y}, orientation: {z: $qz, \
w: $qw}}, covariance: [0.01,0,0,0,0,0, 0,0.01,0,0,0,0, 0,0,0,0,0,0, 0,0,0,0,0,0, 0,0,0,0,0,0, \
0,0,0,0,0,0.0076]}}" >"$SCRATCH/initialpose.log" 2>&1
}
prepare_tracking() {
  local pose
  pose=$(awk -v f=$FIRST '!/^#/ && $2 == f {print $8, $9, $10}' \
    "$SRC/data/mit-csail/csail-corrected-to-raw.txt")
  publish_initialpose $pose
}
TRACK_ARGS=("${PARAMS[@]}" _method:=mcl _max_particles:=5000)
# ANNLOC_ROS_TEST_PARTICLES=N: N particles throughout (min = max), for the
# CPU figures of docs/ros.md; not set by the test.
if [ -n "${ANNLOC_ROS_TEST_PARTICLES:-}" ]; then
  TRACK_ARGS+=(_min_particles:="$ANNLOC_ROS_TEST_PARTICLES" _max_particles:="$ANNLOC_ROS_TEST_PARTICLES")
fi
BAG=track.bag
[ "${ANNLOC_ROS_TEST_ONLY:-}" = global ] || run tracking "${TRACK_ARGS[@]}"

# 2. Global localization: the service, then the bag.
prepare_global() {
  rosservice call /global_localization >"$SCRATCH/global.srv.log" 2>&1 ||
    fail "global_localization: $(cat "$SCRATCH/global.srv.log")"
}
[ "${ANNLOC_ROS_TEST_ONLY:-}" = tracking ] && { finish; exit; }
# The parameters of ros/config/csail.yaml's global start: 100000 particles
# spread, amcl's recovery (augmented MCL); the run is deterministic for a
# seed since no scan is dropped.
RECOVERY=(_global_particles:=100000 _recovery_alpha_slow:=0.001 _recovery_alpha_fast:=0.1)
BAG=global.bag
run global "${PARAMS[@]}" "${RECOVERY[@]}" _method:="${ANNLOC_ROS_TEST_GLOBAL_METHOD:-hybrid}" \
  _model:="$SCRATCH/model" _max_particles:=5000 _seed:="${ANNLOC_ROS_TEST_SEED:-1}"

# 3. A kidnapping: from the first reference pose, tracked for 40 scans,
# then the robot is at scan 400 (14 m away).
prepare_kidnap() { prepare_tracking; }
"$ANNLOC" bag from-carmen "$SRC/data/mit-csail/mit-csail.clf.gz" \
  --pairing "$SRC/data/mit-csail/csail-corrected-to-raw.txt" --first $FIRST --count 460 \
  -o "$SCRATCH/long.bag" 2>/dev/null
$PY "$SRC/tests/ros/kidnap_bag.py" "$SCRATCH/long.bag" "$SCRATCH/kidnap.bag" 40 400 100 ||
  fail "kidnap_bag.py failed"
BAG=kidnap.bag
run kidnap "${PARAMS[@]}" "${RECOVERY[@]}" _method:=hybrid _model:="$SCRATCH/model" \
  _max_particles:=5000

# 4. A scan of another geometry (a simulated 360-degree laser after the
# CSAIL one): one ROS_ERROR naming both, then MCL alone, said in ~status.
"$ANNLOC" drive arena-items --path loop --duration 3 --seed 1 -o "$SCRATCH/other.log" 2>/dev/null
"$ANNLOC" bag from-carmen "$SCRATCH/other.log" -o "$SCRATCH/other.bag" 2>/dev/null
"$ANNLOC" bag from-carmen "$SRC/data/mit-csail/mit-csail.clf.gz" --first $FIRST --count 5 \
  -o "$SCRATCH/first.bag" 2>/dev/null
"$NODE" __name:=annloc_node "${PARAMS[@]}" _method:=mcl >"$SCRATCH/mismatch.node.log" 2>&1 &
node=$!
PIDS+=($node)
if wait_for_service /global_localization; then
  "$ROSBAG_PLAY" --clock -d 0.5 -q "$SCRATCH/first.bag" >/dev/null 2>&1
  "$ROSBAG_PLAY" --clock -d 0.5 -q "$SCRATCH/other.bag" >/dev/null 2>&1
  status=$(rostopic echo -n 1 /annloc_node/status 2>&1)
  sleep 0.5
  if ! kill -0 $node 2>/dev/null; then fail "mismatch: the node died: $(tail -3 "$SCRATCH/mismatch.node.log")"
  elif [ "$(grep -c 'does not match' "$SCRATCH/mismatch.node.log")" -ne 1 ] ||
       ! grep 'does not match' "$SCRATCH/mismatch.node.log" | grep -q '361 beams.*360 beams\|360 beams.*361 beams'; then
    fail "mismatch: expected one error naming 361 and 360 beams: $(grep ERROR "$SCRATCH/mismatch.node.log" | head -3)"
  elif ! grep -q 'fallback: scan geometry' <<<"$status"; then
    fail "mismatch: ~status does not say the node fell back: $status"
  else pass; fi
else
  fail "mismatch: the node did not come up"
fi
stop $node
# A model for another laser (a 1-degree SICK, 181 beams): one error naming
# both geometries, MCL alone, said in ~status.
"$ANNLOC" train "$SCRATCH/map.yaml" --laser sick-lms-1deg --quick -o "$SCRATCH/model181" 2>/dev/null
"$NODE" __name:=annloc_node "${PARAMS[@]}" _method:=hybrid _model:="$SCRATCH/model181" \
  >"$SCRATCH/model181.node.log" 2>&1 &
node=$!
PIDS+=($node)
if wait_for_service /global_localization; then
  "$ROSBAG_PLAY" --clock -d 0.5 -q "$SCRATCH/first.bag" >/dev/null 2>&1
  status=$(rostopic echo -n 1 /annloc_node/status 2>&1)
  if ! kill -0 $node 2>/dev/null; then fail "model181: the node died: $(tail -3 "$SCRATCH/model181.node.log")"
  elif [ "$(grep -c 'ERROR.*model181' "$SCRATCH/model181.node.log")" -ne 1 ] ||
       ! grep 'ERROR.*model181' "$SCRATCH/model181.node.log" | grep -q '181 beams.*361 beams'; then
    fail "model181: expected one error naming 181 and 361 beams: $(grep ERROR "$SCRATCH/model181.node.log" | head -3)"
  elif ! grep -q 'continuing with MCL alone' <<<"$status" || ! grep -A1 'key: "method"' <<<"$status" | grep -q '"mcl"'; then
    fail "model181: ~status does not say the node runs MCL alone: $status"
  else pass; fi
else
  fail "model181: the node did not come up"
fi
stop $node

# 5. Bad input.
# expect_node_exit RC PATTERN NAME ARGS...: the node exits with RC and logs
# PATTERN.
expect_node_exit() {
  local rc=$1 pattern=$2 name=$3; shift 3
  "$NODE" __name:="$name" "$@" >"$SCRATCH/$name.log" 2>&1 &
  local p=$!
  PIDS+=($p)
  local got=0
  for _ in $(seq 100); do kill -0 $p 2>/dev/null || break; sleep 0.1; done
  wait $p
  got=$?
  local keep=() q
  for q in "${PIDS[@]}"; do [ "$q" != "$p" ] && keep+=("$q"); done
  PIDS=("${keep[@]}")
  if [ "$got" -ne "$rc" ]; then fail "$name: exit $got, expected $rc: $(tail -2 "$SCRATCH/$name.log")"
  elif ! grep -q -- "$pattern" "$SCRATCH/$name.log"; then
    fail "$name: log does not match '$pattern': $(tail -2 "$SCRATCH/$name.log")"
  else pass; fi
}
expect_node_exit 1 "no map: nothing on topic '/map'" nomap _map_timeout:=1.0
expect_node_exit 2 "parameter '~max_particles': expected an integer, got the string 'many'" \
  badparam _map_file:="$SCRATCH/map.yaml" _max_particles:=many
expect_node_exit 2 "parameter '~method' is 'amcl'" badmethod _map_file:="$SCRATCH/map.yaml" \
  _method:=amcl
"$ANNLOC" bag from-carmen "$SRC/data/mit-csail/csail-corrected.log.gz" -o "$SCRATCH/corrected.bag" 2>/dev/null
"$ANNLOC" train "$SCRATCH/corrected.bag" --quick -o "$SCRATCH/model_other" 2>/dev/null
expect_node_exit 2 "parameter '~model' '$SCRATCH/model_other' was trained on map fnv1a64:.*, the map given is map fnv1a64:" \
  othermap _map_file:="$SCRATCH/map.yaml" _model:="$SCRATCH/model_other"
# replay and train read bags; a bag without the topic names those it has.
expect_ok "$ANNLOC" replay "$SCRATCH/global.bag" --map "$SCRATCH/map.yaml" --method mcl -o "$SCRATCH/replay_bag"
if $PY -c "import json,sys; m=json.load(open('$SCRATCH/replay_bag/metrics.json')); sys.exit(not (m['scans'] == 100 and m['position_error_m']['count'] == 23))"; then
  pass; else fail "replay of a bag: not 100 scans with 23 reference poses"; fi
expect_bad_input "$SCRATCH/replay_nope" "has no topic '/base_scan' of type sensor_msgs/LaserScan (its topics: /base_pose_ground_truth" \
  "$ANNLOC" replay "$SCRATCH/global.bag" --map "$SCRATCH/map.yaml" -o "$SCRATCH/replay_nope" --scan-topic base_scan
expect_bad_input "$SCRATCH/model_nope" "has no topic '/nope' of type sensor_msgs/LaserScan (its topics: /scan" \
  "$ANNLOC" train "$SCRATCH/corrected.bag" --quick -o "$SCRATCH/model_nope" --scan-topic nope
expect_bad_input "$SCRATCH/x.log" "has no topic '/base_scan' of type sensor_msgs/LaserScan (its topics: /base_pose_ground_truth" \
  "$ANNLOC" bag to-carmen "$SCRATCH/global.bag" -o "$SCRATCH/x.log" --scan-topic base_scan
# The round trip: a bag's CARMEN log made a bag again gives the same log.
expect_ok "$ANNLOC" bag to-carmen "$SCRATCH/global.bag" -o "$SCRATCH/g1.log"
expect_ok "$ANNLOC" bag from-carmen "$SCRATCH/g1.log" -o "$SCRATCH/g1.bag"
expect_ok "$ANNLOC" bag to-carmen "$SCRATCH/g1.bag" -o "$SCRATCH/g2.log"
if [ "$(grep -c '^FLASER 361 ' "$SCRATCH/g1.log")" -eq 100 ] && [ "$(grep -c '^TRUEPOS ' "$SCRATCH/g1.log")" -gt 10 ] &&
   cmp -s <(tail -n +3 "$SCRATCH/g1.log") <(tail -n +3 "$SCRATCH/g2.log"); then pass; else
  fail "bag -> CARMEN -> bag -> CARMEN is not a fixed point (or lost scans / reference poses)"; fi
finish
