#!/usr/bin/python3
"""Scores a run of annloc_node recorded with rosbag record against the bag it
played: the node's amcl_pose at each scan with a reference pose, the
map -> odom transforms and the node's ~status counters.

  check_run.py PLAYED.bag RECORDED.bag MODE [--status-topic T] [--json OUT]

MODE 'tracking': the median position error over the reference poses must be
<= 0.05 m, and the node relocalized at none of them. MODE 'wrong' (a wrong
initialpose, more than 5 m off): the first estimate more than 5 m off, a
relocalization, then a run of 10 consecutive reference poses with an error
<= 0.5 m (and heading within 10 degrees) starting within the first
--within scans. MODE 'global': a run of 10 consecutive reference poses with an
error <= 0.5 m (and heading within 10 degrees) must start within the first
30 scans. MODE 'kidnap' (the robot moved at scan --jump, kidnap_bag.py):
every reference pose before the jump within 0.5 m, the first after it
more than 5 m off, then such a run of 10 starting within 60 scans of the
jump. All: one map -> odom transform per played scan (stamped scan time
+ tolerance), every scan received and none dropped. The node's counters
are cumulative: --before RECEIVED RELOCALIZATIONS gives their values
before this run. Prints the
figures; exits 1 when a check fails.
"""
import argparse
import json
import math
import sys

import rosbag


def yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("played")
    ap.add_argument("recorded")
    ap.add_argument("mode", choices=["tracking", "wrong", "global", "kidnap"])
    ap.add_argument("--status-topic", default="/annloc_node/status")
    ap.add_argument("--tolerance", type=float, default=0.1)
    ap.add_argument("--jump", type=int, default=40)
    ap.add_argument("--within", type=int, default=30)
    ap.add_argument("--before", type=int, nargs=2, default=[0, 0])
    ap.add_argument("--json")
    a = ap.parse_args()

    scans, truth = [], {}
    with rosbag.Bag(a.played) as b:
        for topic, m, _ in b.read_messages(topics=["/scan", "/base_pose_ground_truth"]):
            st = m.header.stamp.to_sec()
            if topic == "/scan":
                scans.append(st)
            else:
                truth[round(st, 6)] = (m.pose.pose.position.x, m.pose.pose.position.y,
                                       yaw(m.pose.pose.orientation))
    est, map_odom, status = {}, set(), None
    with rosbag.Bag(a.recorded) as b:
        for topic, m, _ in b.read_messages():
            if topic == "/amcl_pose":
                p = m.pose.pose
                est[round(m.header.stamp.to_sec(), 6)] = (p.position.x, p.position.y,
                                                          yaw(p.orientation))
            elif topic == "/tf":
                for t in m.transforms:
                    if t.header.frame_id == "map" and t.child_frame_id == "odom":
                        map_odom.add(round(t.header.stamp.to_sec() - a.tolerance, 6))
            elif topic == a.status_topic:
                status = {kv.key: kv.value for kv in m.status[0].values}

    fails = []
    out = {"mode": a.mode, "scans": len(scans), "reference_poses": len(truth)}
    # Errors at the reference poses, in scan order.
    errs = []
    for i, st in enumerate(scans):
        k = round(st, 6)
        if k not in truth:
            continue
        t = truth[k]
        e = est.get(k)
        if e is None:
            errs.append((i, math.inf, math.inf))
        else:
            d = math.hypot(e[0] - t[0], e[1] - t[1])
            h = abs(math.degrees(math.remainder(e[2] - t[2], 2 * math.pi)))
            errs.append((i, d, h))
    if not errs:
        fails.append("no reference pose in the played bag")
    pos = sorted(d for _, d, _ in errs)
    med = pos[len(pos) // 2] if len(pos) % 2 else 0.5 * (pos[len(pos) // 2 - 1] + pos[len(pos) // 2])
    out["position_error_median_m"] = med
    out["position_error_p95_m"] = pos[min(len(pos) - 1, int(0.95 * len(pos)))]
    out["amcl_pose_messages"] = len(est)
    out["errors_m"] = [[i, round(d, 3)] for i, d, _ in errs]
    received_before, relocs_before = a.before
    relocs = None if status is None else int(status.get("relocalizations", 0)) - relocs_before
    out["relocalizations"] = relocs
    if a.mode == "tracking":
        if not med <= 0.05:
            fails.append("tracking: median position error %.4f m > 0.05 m" % med)
        if relocs != 0:
            fails.append("tracking: %s relocalizations" % relocs)
    else:
        # The scan index of the first of 10 consecutive good reference poses
        # (scans without a reference pose neither extend nor break a run).
        first = None
        run, start = 0, None
        after = a.jump if a.mode == "kidnap" else 0
        for i, d, h in errs:
            if i < after:
                continue
            if d <= 0.5 and h <= 10.0:
                if run == 0:
                    start = i
                run += 1
            else:
                run = 0
            if run == 10:
                first = start
                break
        out["localized_at_scan"] = first
        if a.mode == "kidnap":
            before = [d for i, d, _ in errs if i < a.jump]
            jumped = [d for i, d, _ in errs if i >= a.jump]
            out["relocalized_after_scans"] = None if first is None else first - a.jump
            if not before or max(before) > 0.5:
                fails.append("kidnap: not tracking before the jump (errors %s)" % before)
            if not jumped or not jumped[0] > 5.0:
                fails.append("kidnap: the first estimate after the jump is not > 5 m off")
            if first is None or first >= a.jump + 60:
                fails.append("kidnap: no 10 consecutive reference poses within 0.5 m / 10 deg "
                             "starting within 60 scans of the jump (first such run at scan %s)" %
                             first)
        elif first is None or first >= a.within:
            fails.append("%s: no 10 consecutive reference poses within 0.5 m / 10 deg "
                         "starting within the first %d scans (first such run at scan %s)" %
                         (a.mode, a.within, first))
        if a.mode == "wrong":
            if not errs or not errs[0][1] > 5.0:
                fails.append("wrong: the first estimate is not > 5 m off (%s m)" % (errs[0][1] if errs else None))
            if not relocs:
                fails.append("wrong: the node did not relocalize")
    missing = [st for st in scans if round(st, 6) not in map_odom]
    out["scans_without_map_odom"] = len(missing)
    if missing:
        fails.append("%d of %d scans have no map -> odom transform (first at %.6f)" %
                     (len(missing), len(scans), missing[0]))
    if status is None:
        fails.append("no message on %s" % a.status_topic)
    else:
        out["status"] = status
        if int(status["scans_dropped"]) != 0:
            fails.append("%s scans dropped" % status["scans_dropped"])
        if int(status["scans_received"]) - received_before != len(scans):
            fails.append("the node received %d of %d scans" %
                         (int(status["scans_received"]) - received_before, len(scans)))
    print(json.dumps(out, indent=1, sort_keys=True))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1, sort_keys=True)
    for f in fails:
        print("FAIL: " + f, file=sys.stderr)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
