#!/usr/bin/python3
"""Writes a latentslam flight (HDF5, format v1) as a ROS 1 bag with the real rosbag writer:
camera frames as sensor_msgs/Image (rgb8) on /camera/image_raw and odometry as
nav_msgs/Odometry on /odom, both stamped base + the flight's timestamps, odometry first at each
stamp. For lslam-ros tests and demos (docs/ros.md).

    /usr/bin/python3 tools/ros/flight_to_bag.py FLIGHT.h5 OUT.bag [--base 1000]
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
    a = ap.parse_args()
    with h5py.File(a.flight, "r") as f:
        rgb, t, odo = f["camera/rgb"], f["camera/timestamp"][:], f["odometry/pose"][:]
        with rosbag.Bag(a.bag, "w") as bag:
            for i in range(len(t)):
                stamp = rospy.Time.from_sec(a.base + float(t[i]))
                o = Odometry()
                o.header.stamp, o.header.frame_id = stamp, "odom"
                x, y, z, yaw = (float(v) for v in odo[i])
                o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z = x, y, z
                o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
                bag.write("/odom", o, stamp)
                frame = rgb[i]
                im = Image()
                im.header.stamp, im.header.frame_id = stamp, "camera"
                im.height, im.width = frame.shape[0], frame.shape[1]
                im.encoding, im.step = "rgb8", frame.shape[1] * 3
                im.data = frame.tobytes()
                bag.write("/camera/image_raw", im, stamp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
