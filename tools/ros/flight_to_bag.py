#!/usr/bin/python3
"""Writes a latentslam flight (HDF5, format v1) as a ROS 1 bag with the real rosbag writer:
camera frames as sensor_msgs/Image (rgb8) on /camera/image_raw and odometry as
nav_msgs/Odometry on /odom, both stamped base + the flight's timestamps, odometry first at each
stamp, header.seq counting each topic's messages from 1. With --odometry-rate, odometry also
comes between the frames at that rate (interpolated linearly, the yaw along the shorter turn), as
a flight controller's does. For lslam-ros tests and demos (docs/ros.md).

    /usr/bin/python3 tools/ros/flight_to_bag.py FLIGHT.h5 OUT.bag [--base 1000] [--odometry-rate HZ]
"""
import argparse
import math
import sys

import h5py
import rosbag
import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Image


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("flight")
    ap.add_argument("bag")
    ap.add_argument("--base", type=float, default=1000.0, help="stamp of the flight's time 0 (s)")
    ap.add_argument("--odometry-rate", type=float, default=0.0, help="odometry between frames too, at this rate (Hz)")
    a = ap.parse_args()
    if not (a.odometry_rate >= 0 and math.isfinite(a.odometry_rate)):
        ap.error("--odometry-rate: must be a number >= 0")
    with h5py.File(a.flight, "r") as f:
        rgb, t, odo = f["camera/rgb"], f["camera/timestamp"][:], f["odometry/pose"][:]
        with rosbag.Bag(a.bag, "w") as bag:
            seq = {"/odom": 0, "/camera/image_raw": 0}

            def write(topic, msg, stamp):
                seq[topic] += 1
                msg.header.seq, msg.header.stamp = seq[topic], stamp
                bag.write(topic, msg, stamp)

            def odometry(time, pose):
                o = Odometry()
                o.header.frame_id = "odom"
                x, y, z, yaw = (float(v) for v in pose)
                o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z = x, y, z
                o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
                write("/odom", o, rospy.Time.from_sec(a.base + time))

            for i in range(len(t)):
                odometry(float(t[i]), odo[i])
                frame = rgb[i]
                im = Image()
                im.header.frame_id = "camera"
                im.height, im.width = frame.shape[0], frame.shape[1]
                im.encoding, im.step = "rgb8", frame.shape[1] * 3
                im.data = frame.tobytes()
                write("/camera/image_raw", im, rospy.Time.from_sec(a.base + float(t[i])))
                if a.odometry_rate > 0 and i + 1 < len(t):
                    t0, t1 = float(t[i]), float(t[i + 1])
                    turn = math.remainder(float(odo[i + 1][3]) - float(odo[i][3]), 2 * math.pi)
                    k = 1
                    while t0 + k / a.odometry_rate < t1 - 1e-9:
                        w = k / a.odometry_rate / (t1 - t0)
                        pose = [(1 - w) * float(odo[i][j]) + w * float(odo[i + 1][j]) for j in range(3)]
                        odometry(t0 + k / a.odometry_rate, pose + [float(odo[i][3]) + w * turn])
                        k += 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
