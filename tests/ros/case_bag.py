#!/usr/bin/python3
"""Copies a bag for one case of node_test.sh, played to a node that has
already run other bags: LEAD seconds of bag time before the first message
it puts an /initialpose (with --initialpose X Y YAW: frame map, 0.1 m and
5 deg standard deviations, latched) or else an empty /annloc_test/lead message, and
moves the /tf_static messages to LEAD / 2 before it. rosbag play's clock
then jumps back before any transform arrives (tf clears its buffer on such
a jump), and the node has its start pose before the first scan.

  case_bag.py IN.bag OUT.bag [--initialpose X Y YAW] [--lead S]
"""
import argparse
import math

import rosbag
import rospy
from geometry_msgs.msg import PoseWithCovarianceStamped
from std_msgs.msg import Empty


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--initialpose", type=float, nargs=3, metavar=("X", "Y", "YAW"))
    ap.add_argument("--lead", type=float, default=2.0)
    a = ap.parse_args()
    with rosbag.Bag(a.src) as b, rosbag.Bag(a.dst, "w") as out:
        first = b.get_start_time()
        start = rospy.Time.from_sec(first - a.lead)
        if a.initialpose:
            x, y, yaw = a.initialpose
            m = PoseWithCovarianceStamped()
            m.header.frame_id = "map"
            m.header.stamp = start
            m.pose.pose.position.x, m.pose.pose.position.y = x, y
            m.pose.pose.orientation.z = math.sin(yaw / 2)
            m.pose.pose.orientation.w = math.cos(yaw / 2)
            cov = [0.0] * 36
            cov[0] = cov[7] = 0.01
            cov[35] = math.radians(5.0) ** 2
            m.pose.covariance = cov
            # Latched, as rostopic pub -1 sends it: a node that connects to
            # rosbag play late still gets it.
            out.write("/initialpose", m, start, connection_header={
                "topic": "/initialpose", "type": m._type, "md5sum": m._md5sum,
                "message_definition": m._full_text, "callerid": "/case_bag", "latching": "1"})
        else:
            out.write("/annloc_test/lead", Empty(), start)
        static = rospy.Time.from_sec(first - a.lead / 2)
        for topic, msg, when, header in b.read_messages(return_connection_header=True):
            out.write(topic, msg, static if topic == "/tf_static" else when,
                      connection_header=header)


if __name__ == "__main__":
    main()
