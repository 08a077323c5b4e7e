#!/usr/bin/env bash
# annloc_node on a real ROS 1 master with real messages: the MIT CSAIL map
# built by `annloc map`, excerpts of the raw CSAIL log made bags by
# `annloc bag from-carmen`, played with --clock at RATE (4x real time) to one
# node (the hybrid on a model trained by `annloc train --quick` on the map,
# the filter settings of ros/config/csail.yaml), one after the other:
#   1. tracking from /initialpose (in the bag, before the first scan):
#      median error <= 5 cm at the reference poses, no relocalization;
#   2. a wrong /initialpose, 10 m off: the node relocalizes and holds the
#      robot (10 consecutive reference poses within 0.5 m) from scan 10 on;
#   3. a kidnapping: 40 scans of tracking, then the robot is 14 m away
#      (kidnap_bag.py: scans 400 on, odometry unaware of the jump): the node
#      finds it again (10 consecutive reference poses within 0.5 m);
#   4. global localization after the global_localization service: 10
#      consecutive reference poses within 0.5 m in the first 30 scans (one
#      seed here; tests/ros/node_core_test.cc runs three);
#   all four: map -> odom for every scan, no scan dropped (the node's count);
#   5. a scan of another geometry: one error, the node goes on with MCL; a
#      model for another laser: the same;
#   6. bad input: no map and no ~map_file, malformed parameters, a model
#      for another map, a bag without the chosen topic; the bag <-> CARMEN
#      round trip; `annloc replay` and `annloc train` reading a bag.
# The master runs on a free loopback port with a private ROS_HOME and
# ROS_LOG_DIR; every process started here is ended by its pid on exit.
#
#   node_test.sh ANNLOC ANNLOC_NODE SCRATCH
# Environment (not set by the test): ANNLOC_ROS_TEST_ONLY=tracking runs
# case 1 alone with MCL (ANNLOC_ROS_TEST_PARTICLES=N: N particles
# throughout), for the CPU figures of docs/ros.md; ANNLOC_ROS_TEST_RATE
# (default 4), ANNLOC_ROS_TEST_SEED (default 1).
set -u
ANNLOC=$1
NODE=$2
SCRATCH=$3
SRC=$(cd "$(dirname "$0")/../.." && pwd)
PY=/usr/bin/python3
RATE=${ANNLOC_ROS_TEST_RATE:-4}
# rosbag's C++ tools themselves: `rosbag play|record` are Python wrappers
# whose child would outlive a signal to the wrapper's pid.
ROSBAG_PLAY=/usr/lib/rosbag/play
ROSBAG_RECORD=/usr/lib/rosbag/record
rm -rf "$SCRATCH"
mkdir -p "$SCRATCH"
source "$SRC/tests/cli/lib.sh"

source "$SRC/tests/ros/procs.sh"
# At exit: the processes in PIDS by their pids, then the background jobs
# (bags, models) to their end.
trap 'stop_all; wait' EXIT
stop() { stop_pid "$1"; }

export ROS_HOME="$SCRATCH/ros_home" ROS_LOG_DIR="$SCRATCH/ros_log" ROS_IP=127.0.0.1
unset ROS_HOSTNAME
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
PORT=$($PY -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$PORT
rosmaster --core -p "$PORT" >"$SCRATCH/master.log" 2>&1 &
PIDS+=($!)

# The map and the bags: scans 61..260 of the raw log (the first paired one
# on), 42 s of log; 61..160 for the global start and the wrong pose. The
# bags, the models and the master come up side by side (background jobs,
# each waited for by its pid).
FIRST=61
PAIRING="$SRC/data/mit-csail/csail-corrected-to-raw.txt"
RAW="$SRC/data/mit-csail/mit-csail.clf.gz"
"$ANNLOC" map "$SRC/data/mit-csail/csail-corrected.log.gz" -o "$SCRATCH/map.yaml" \
  --max-range 20 2>"$SCRATCH/map.err" || { fail "annloc map: $(cat "$SCRATCH/map.err")"; exit 1; }
# The start pose (the first scan's reference pose), and a wrong one: the
# first reference pose 10 m (+-0.5 m) from it, with its heading.
START=$(awk -v f=$FIRST '!/^#/ && $2 == f {print $8, $9, $10}' "$PAIRING")
WRONG=$(awk -v f=$FIRST '!/^#/ && $2 == f {x = $8; y = $9; a = $10}
  !/^#/ && $2 >= f && x != "" {d = sqrt(($8 - x)^2 + ($9 - y)^2)
    if (d > 9.5 && d < 10.5) {print $8, $9, a; exit}}' "$PAIRING")
[ -n "$WRONG" ] || { fail "no reference pose 10 m from the start"; exit 1; }
CASE_BAG="$SRC/tests/ros/case_bag.py"
make_bags() {
  "$ANNLOC" bag from-carmen "$RAW" --pairing "$PAIRING" --first $FIRST --count 200 \
    -o "$SCRATCH/track0.bag" 2>"$SCRATCH/bag.err" &&
    "$ANNLOC" bag from-carmen "$RAW" --pairing "$PAIRING" --first $FIRST --count 100 \
      -o "$SCRATCH/global.bag" 2>/dev/null &&
    "$ANNLOC" bag from-carmen "$RAW" --pairing "$PAIRING" --first $FIRST --count 460 \
      -o "$SCRATCH/long.bag" 2>/dev/null || return 1
  $PY "$CASE_BAG" "$SCRATCH/track0.bag" "$SCRATCH/track.bag" --initialpose $START &
  local p1=$!
  $PY "$CASE_BAG" "$SCRATCH/global.bag" "$SCRATCH/wrong.bag" --initialpose $WRONG &
  local p2=$!
  $PY "$CASE_BAG" "$SCRATCH/global.bag" "$SCRATCH/global_case.bag" &
  local p3=$!
  # The kidnapping: from the start pose, tracked for 40 scans, then the
  # robot is at scan 400 (14 m away).
  $PY "$SRC/tests/ros/kidnap_bag.py" "$SCRATCH/long.bag" "$SCRATCH/kidnap0.bag" 40 400 100 &&
    $PY "$CASE_BAG" "$SCRATCH/kidnap0.bag" "$SCRATCH/kidnap.bag" --initialpose $START &&
    wait $p1 && wait $p2 && wait $p3
}
make_bags >"$SCRATCH/bags.log" 2>&1 &
BAGS=$!
# For cases 5 and 6: a model for another laser (a 1-degree SICK, 181
# beams), one trained on another map (read from a bag), a simulated
# 360-degree laser's bag and the first scans of the CSAIL log.
(
  "$ANNLOC" train "$SCRATCH/map.yaml" --laser sick-lms-1deg --quick -o "$SCRATCH/model181" &&
    "$ANNLOC" bag from-carmen "$SRC/data/mit-csail/csail-corrected.log.gz" \
      -o "$SCRATCH/corrected.bag" &&
    "$ANNLOC" train "$SCRATCH/corrected.bag" --quick -o "$SCRATCH/model_other" &&
    "$ANNLOC" drive arena-items --path loop --duration 3 --seed 1 -o "$SCRATCH/other.log" &&
    "$ANNLOC" bag from-carmen "$SCRATCH/other.log" -o "$SCRATCH/other.bag" &&
    "$ANNLOC" bag from-carmen "$RAW" --first $FIRST --count 5 -o "$SCRATCH/first.bag" &&
    touch "$SCRATCH/models.done"
) >"$SCRATCH/models.log" 2>&1 &
MODELS=$!
# The model of the hybrid: trained on the map for the CSAIL laser.
"$ANNLOC" train "$SCRATCH/map.yaml" --beams 361 --fov-deg 180 --max-range 20 --quick \
  -o "$SCRATCH/model" 2>"$SCRATCH/train.err" || { fail "train: $(cat "$SCRATCH/train.err")"; exit 1; }
for _ in $(seq 100); do rosparam set /use_sim_time true 2>/dev/null && break; sleep 0.2; done
rosparam get /use_sim_time >/dev/null 2>&1 || { fail "the master did not start"; exit 1; }

# The filter settings of the real experiment's CSAIL runs.
PARAMS=(_map_file:="$SCRATCH/map.yaml" _min_particles:=2000 _laser_max_beams:=60
        _resample_interval:=1 _update_min_d:=0.0 _update_min_a:=0.0 _laser_max_range:=20.0)
# ros/config/csail.yaml's global start: 100000 particles spread, amcl's
# recovery (augmented MCL); a run is deterministic for a seed when no scan
# is dropped.
RECOVERY=(_global_particles:=100000 _recovery_alpha_slow:=0.001 _recovery_alpha_fast:=0.1)

wait_for_service() {
  for _ in $(seq 150); do rosservice list 2>/dev/null | grep -qx "$1" && return 0; sleep 0.2; done
  return 1
}
status_value() {  # STATUS KEY: KEY's value in a rostopic echo of ~status
  grep -A1 "key: \"$2\"" <<<"$1" | sed -n 's/.*value: "\([^"]*\)".*/\1/p'
}

# start_node NAME ARGS...: starts the node (NODE_PID), logging to NAME.node.log.
start_node() {
  local name=$1; shift
  "$NODE" __name:=annloc_node "$@" >"$SCRATCH/$name.node.log" 2>&1 &
  NODE_PID=$!
  PIDS+=($NODE_PID)
  wait_for_service /global_localization && return 0
  fail "$name: the node did not come up: $(tail -5 "$SCRATCH/$name.node.log")"
  return 1
}

# run NAME BAG CHECK_ARGS...: prepares the running node (the function
# prepare_NAME, if any), records, plays BAG at RATE until the node has
# worked off its queue, and starts the check of the recording
# (check_run.py NAME CHECK_ARGS, against the node's counters before the
# run) in the background; checks_done collects the results.
BEFORE=(0 0)
CHECKS=()
run() {
  local name=$1 bag=$2; shift 2
  if declare -F "prepare_$name" >/dev/null; then "prepare_$name"; fi
  "$ROSBAG_RECORD" -O "$SCRATCH/$name.rec.bag" /amcl_pose /tf /annloc_node/status \
    __name:=recorder >"$SCRATCH/$name.rec.log" 2>&1 &
  local rec=$!
  PIDS+=($rec)
  for _ in $(seq 100); do
    rostopic info /amcl_pose 2>/dev/null | grep -q '/recorder' && break; sleep 0.1
  done
  local cpu0 cpu1 w0 w1
  cpu0=$(awk '{print $14 + $15}' /proc/$NODE_PID/stat)
  w0=$(date +%s.%N)
  # --keep-alive: rosbag play would exit right after publishing the last
  # scan, before the node has it; it is stopped once its progress line
  # ("Duration: played / total") shows the whole bag played.
  "$ROSBAG_PLAY" --clock -r "$RATE" -d 0.5 -k "$SCRATCH/$bag" >"$SCRATCH/$name.play.log" 2>&1 &
  local play=$!
  PIDS+=($play)
  for _ in $(seq 1200); do
    sleep 0.2
    tr '\r' '\n' <"$SCRATCH/$name.play.log" |
      sed -n 's|.*Duration: \([0-9.][0-9.]*\) / \([0-9.][0-9.]*\) .*|\1 \2|p' | tail -1 |
      awk '{exit !($1 + 0 >= $2 + 0)} END {if (NR == 0) exit 1}' && break
  done
  # Then until the node has worked off its queue (~status, latched: as
  # many scans processed as received), at most 60 s.
  local st rcv
  for _ in $(seq 60); do
    st=$(timeout -k 1 5 rostopic echo -n 1 /annloc_node/status 2>/dev/null)
    rcv=$(status_value "$st" scans_received)
    [ -n "$rcv" ] && [ "$rcv" = "$(status_value "$st" scans_processed)" ] && break
    sleep 0.5
  done
  sleep 0.3
  stop $play
  cpu1=$(awk '{print $14 + $15}' /proc/$NODE_PID/stat)
  w1=$(date +%s.%N)
  stop $rec
  echo "$name: node CPU $(echo "($cpu1 - $cpu0) / $(getconf CLK_TCK) / ($w1 - $w0) * 100" | bc -l | \
    xargs printf '%.1f')% of a core over $(echo "$w1 - $w0" | bc -l | xargs printf '%.1f') s"
  $PY "$SRC/tests/ros/check_run.py" "$SCRATCH/$bag" "$SCRATCH/$name.rec.bag" "$@" \
    --before "${BEFORE[@]}" --json "$SCRATCH/$name.json" >"$SCRATCH/$name.check.txt" 2>&1 &
  CHECKS+=("$name:$!")
  BEFORE=("${rcv:-0}" "$(status_value "$st" relocalizations)")
  [ -n "${BEFORE[1]}" ] || BEFORE[1]=0
}
checks_done() {
  local c
  for c in "${CHECKS[@]}"; do
    if wait "${c#*:}"; then pass; else
      fail "${c%%:*}: $(grep FAIL "$SCRATCH/${c%%:*}.check.txt")"; fi
    cat "$SCRATCH/${c%%:*}.check.txt"
  done
  CHECKS=()
}

# The node of cases 1-5 comes up while the bags are made.
if [ "${ANNLOC_ROS_TEST_ONLY:-}" != tracking ]; then
  start_node hybrid "${PARAMS[@]}" "${RECOVERY[@]}" _method:=hybrid _model:="$SCRATCH/model" \
    _max_particles:=5000 _seed:="${ANNLOC_ROS_TEST_SEED:-1}" || exit 1
fi
wait $BAGS || { fail "bags: $(tail -3 "$SCRATCH/bags.log")"; exit 1; }
cat "$SCRATCH/bag.err"

# ANNLOC_ROS_TEST_ONLY=tracking: case 1 alone, with MCL.
if [ "${ANNLOC_ROS_TEST_ONLY:-}" = tracking ]; then
  ARGS=("${PARAMS[@]}" _method:=mcl _max_particles:=5000)
  if [ -n "${ANNLOC_ROS_TEST_PARTICLES:-}" ]; then
    ARGS+=(_min_particles:="$ANNLOC_ROS_TEST_PARTICLES" _max_particles:="$ANNLOC_ROS_TEST_PARTICLES")
  fi
  start_node tracking "${ARGS[@]}" && run tracking track.bag tracking
  stop "$NODE_PID"
  checks_done
  wait $MODELS
  finish
  exit
fi

# The CLI's bag commands, meanwhile (they need no master): `annloc replay`
# and `annloc train` read bags, a bag without the topic names those it has,
# and the bag <-> CARMEN round trip. Their counts join ours at the end.
cli_checks() {
  PASSES=0
  FAILS=0
  local top=$SCRATCH
  SCRATCH=$top/cli
  mkdir -p "$SCRATCH"
  expect_ok "$ANNLOC" replay "$top/global.bag" --map "$top/map.yaml" --method mcl -o "$SCRATCH/replay_bag"
  if $PY -c "import json,sys; m=json.load(open('$SCRATCH/replay_bag/metrics.json')); sys.exit(not (m['scans'] == 100 and m['position_error_m']['count'] == 23))"; then
    pass; else fail "replay of a bag: not 100 scans with 23 reference poses"; fi
  expect_bad_input "$SCRATCH/replay_nope" "has no topic '/base_scan' of type sensor_msgs/LaserScan (its topics: /base_pose_ground_truth" \
    "$ANNLOC" replay "$top/global.bag" --map "$top/map.yaml" -o "$SCRATCH/replay_nope" --scan-topic base_scan
  for _ in $(seq 900); do
    [ -e "$top/models.done" ] || kill -0 $MODELS 2>/dev/null || break
    [ -e "$top/models.done" ] && break
    sleep 0.2
  done
  [ -e "$top/models.done" ] || fail "models: $(tail -3 "$top/models.log")"
  expect_bad_input "$SCRATCH/model_nope" "has no topic '/nope' of type sensor_msgs/LaserScan (its topics: /scan" \
    "$ANNLOC" train "$top/corrected.bag" --quick -o "$SCRATCH/model_nope" --scan-topic nope
  expect_bad_input "$SCRATCH/x.log" "has no topic '/base_scan' of type sensor_msgs/LaserScan (its topics: /base_pose_ground_truth" \
    "$ANNLOC" bag to-carmen "$top/global.bag" -o "$SCRATCH/x.log" --scan-topic base_scan
  # The round trip: a bag's CARMEN log made a bag again gives the same log.
  expect_ok "$ANNLOC" bag to-carmen "$top/global.bag" -o "$SCRATCH/g1.log"
  expect_ok "$ANNLOC" bag from-carmen "$SCRATCH/g1.log" -o "$SCRATCH/g1.bag"
  expect_ok "$ANNLOC" bag to-carmen "$SCRATCH/g1.bag" -o "$SCRATCH/g2.log"
  if [ "$(grep -c '^FLASER 361 ' "$SCRATCH/g1.log")" -eq 100 ] && [ "$(grep -c '^TRUEPOS ' "$SCRATCH/g1.log")" -gt 10 ] &&
     cmp -s <(tail -n +3 "$SCRATCH/g1.log") <(tail -n +3 "$SCRATCH/g2.log"); then pass; else
    fail "bag -> CARMEN -> bag -> CARMEN is not a fixed point (or lost scans / reference poses)"; fi
  echo "$PASSES $FAILS" >"$top/cli.counts"
}

cli_checks >"$SCRATCH/cli.log" 2>&1 &
CLI=$!
# 1. Tracking from /initialpose: the reference pose of the first scan.
run tracking track.bag tracking
# 2. A wrong /initialpose, 10 m off.
run wrong wrong.bag wrong --within 10
# 3. The kidnapping.
run kidnap kidnap.bag kidnap
# 4. Global localization: the service, then the bag.
prepare_global() {
  rosservice call /global_localization >"$SCRATCH/global.srv.log" 2>&1 ||
    fail "global_localization: $(cat "$SCRATCH/global.srv.log")"
}
run global global_case.bag global
checks_done

# 5. A scan of another geometry (a simulated 360-degree laser after the
# CSAIL ones): one ROS_ERROR naming both, then MCL alone, said in ~status.
wait $MODELS || fail "models: $(tail -3 "$SCRATCH/models.log")"
"$ROSBAG_PLAY" --clock -d 0.5 -q "$SCRATCH/other.bag" >/dev/null 2>&1
status=$(timeout -k 1 10 rostopic echo -n 1 /annloc_node/status 2>&1)
sleep 0.5
if ! kill -0 $NODE_PID 2>/dev/null; then fail "mismatch: the node died: $(tail -3 "$SCRATCH/hybrid.node.log")"
elif [ "$(grep -c 'does not match' "$SCRATCH/hybrid.node.log")" -ne 1 ] ||
     ! grep 'does not match' "$SCRATCH/hybrid.node.log" | grep -q '361 beams.*360 beams\|360 beams.*361 beams'; then
  fail "mismatch: expected one error naming 361 and 360 beams: $(grep ERROR "$SCRATCH/hybrid.node.log" | head -3)"
elif ! grep -q 'fallback: scan geometry' <<<"$status"; then
  fail "mismatch: ~status does not say the node fell back: $status"
else pass; fi
stop $NODE_PID
# 6. Bad input: the node exits with RC and logs PATTERN, the four side by
# side, and beside them the node on a model for another laser. start_exit
# NAME ARGS... starts one; expect_exit RC PATTERN NAME
# checks it.
declare -A EXIT_PID
start_exit() {
  local name=$1; shift
  "$NODE" __name:="$name" "$@" >"$SCRATCH/$name.log" 2>&1 &
  EXIT_PID[$name]=$!
  PIDS+=($!)
}
expect_exit() {
  local rc=$1 pattern=$2 name=$3 p=${EXIT_PID[$3]} got
  for _ in $(seq 150); do kill -0 $p 2>/dev/null || break; sleep 0.1; done
  kill -0 $p 2>/dev/null && kill -KILL $p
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
start_exit nomap _map_timeout:=1.0
start_exit badparam _map_file:="$SCRATCH/map.yaml" _max_particles:=many
start_exit badmethod _map_file:="$SCRATCH/map.yaml" _method:=amcl
start_exit othermap _map_file:="$SCRATCH/map.yaml" _model:="$SCRATCH/model_other"
# A model for another laser (a 1-degree SICK, 181 beams): one error naming
# both geometries, MCL alone, said in ~status.
if start_node model181 "${PARAMS[@]}" _method:=hybrid _model:="$SCRATCH/model181"; then
  "$ROSBAG_PLAY" --clock -d 0.5 -q "$SCRATCH/first.bag" >/dev/null 2>&1
  status=$(timeout -k 1 10 rostopic echo -n 1 /annloc_node/status 2>&1)
  if ! kill -0 $NODE_PID 2>/dev/null; then fail "model181: the node died: $(tail -3 "$SCRATCH/model181.node.log")"
  elif [ "$(grep -c 'ERROR.*model181' "$SCRATCH/model181.node.log")" -ne 1 ] ||
       ! grep 'ERROR.*model181' "$SCRATCH/model181.node.log" | grep -q '181 beams.*361 beams'; then
    fail "model181: expected one error naming 181 and 361 beams: $(grep ERROR "$SCRATCH/model181.node.log" | head -3)"
  elif ! grep -q 'continuing with MCL alone' <<<"$status" || ! grep -A1 'key: "method"' <<<"$status" | grep -q '"mcl"'; then
    fail "model181: ~status does not say the node runs MCL alone: $status"
  else pass; fi
fi

stop $NODE_PID
expect_exit 1 "no map: nothing on topic '/map'" nomap
expect_exit 2 "parameter '~max_particles': expected an integer, got the string 'many'" badparam
expect_exit 2 "parameter '~method' is 'amcl'" badmethod
expect_exit 2 "parameter '~model' '$SCRATCH/model_other' was trained on map fnv1a64:.*, the map given is map fnv1a64:" \
  othermap

wait $CLI
read -r cli_passes cli_fails <"$SCRATCH/cli.counts" 2>/dev/null || { fail "the CLI bag checks did not finish"; cli_passes=0; cli_fails=0; }
sed -n 's/^FAIL/FAIL (bag CLI)/p' "$SCRATCH/cli.log" >&2
PASSES=$((PASSES + cli_passes))
FAILS=$((FAILS + cli_fails))
finish
