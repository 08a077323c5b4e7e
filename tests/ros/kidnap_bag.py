#!/usr/bin/python3
"""Makes a kidnapping of a bag written by `annloc bag from-carmen`: scans
[0, JUMP) of IN, then scans [TO, TO + COUNT - JUMP) moved back in time to
follow on, their odometry (tf odom -> base_link) re-expressed to go on from
where it was, unaware of the jump. Reference poses move with their scans.

  kidnap_bag.py IN.bag OUT.bag JUMP TO COUNT
"""
import math
import sys

import rosbag


def compose(a, b):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1],
            math.remainder(a[2] + b[2], 2 * math.pi))


def inverse(a):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2])


def yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def main():
    src, dst, jump, to, count = sys.argv[1], sys.argv[2], *map(int, sys.argv[3:6])
    with rosbag.Bag(src) as b:
        msgs = list(b.read_messages())
    stamps = sorted(m.header.stamp for t, m, _ in msgs if t == "/scan")
    if to + count - jump > len(stamps) or not 0 < jump < to:
        sys.exit("kidnap_bag.py: %s has %d scans" % (src, len(stamps)))
    index = {s: k for k, s in enumerate(stamps)}
    odom = {}
    for t, m, _ in msgs:
        if t == "/tf":
            for tr in m.transforms:
                if tr.child_frame_id == "base_link":
                    odom[tr.header.stamp] = (tr.transform.translation.x,
                                             tr.transform.translation.y, yaw(tr.transform.rotation))
    shift = stamps[to] - stamps[jump]
    base = compose(odom[stamps[jump - 1]], inverse(odom[stamps[to - 1]]))
    with rosbag.Bag(dst, "w") as out:
        for t, m, when in msgs:
            if t == "/tf_static":
                out.write(t, m, when)
                continue
            stamp = m.transforms[0].header.stamp if t == "/tf" else m.header.stamp
            k = index.get(stamp)
            if k is None or (jump <= k < to) or k >= to + count - jump:
                continue
            if k < jump:
                out.write(t, m, when)
                continue
            new = stamp - shift
            if t == "/tf":
                for tr in m.transforms:
                    tr.header.stamp = new
                    p = compose(base, (tr.transform.translation.x, tr.transform.translation.y,
                                       yaw(tr.transform.rotation)))
                    tr.transform.translation.x, tr.transform.translation.y = p[0], p[1]
                    tr.transform.rotation.z = math.sin(p[2] / 2)
                    tr.transform.rotation.w = math.cos(p[2] / 2)
            else:
                m.header.stamp = new
            out.write(t, m, when - shift)


if __name__ == "__main__":
    main()
