#!/usr/bin/python3
"""Writes a small ROS 1 bag with the real rosbag writer (python3-rosbag), for the bag import
tests: the first N JPEGs of a folder as sensor_msgs/CompressedImage on /camera/compressed (their
bytes as they are), a pose per image as geometry_msgs/PoseStamped on /pose (along x at 0.5 m/s,
yaw 0.3 rad), and nav_msgs/Odometry on /truth at twice the rate. Stamps start at 1600000000 s,
10 images per second.

    write_bag.py OUT.bag IMAGE_DIR N [--compression none|bz2|lz4] [--reorder]

--reorder stamps the 6th pose before the 5th (a bad bag).
"""
import argparse
import math
import os

import rosbag
import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CompressedImage

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("bag")
ap.add_argument("images")
ap.add_argument("n", type=int)
ap.add_argument("--compression", default="none")
ap.add_argument("--reorder", action="store_true")
a = ap.parse_args()
files = sorted(f for f in os.listdir(a.images) if f.endswith(".jpg"))[: a.n]
base = 1600000000.0
with rosbag.Bag(a.bag, "w", compression=a.compression) as bag:
    for k in range(2 * len(files) + 2):  # ground truth from before the first image to after the last
        t = base - 0.05 + 0.05 * k
        o = Odometry()
        o.header.stamp = rospy.Time.from_sec(t)
        o.pose.pose.position.x = 0.5 * (t - base)
        o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(0.15), math.cos(0.15)
        bag.write("/truth", o, o.header.stamp)
    for i, name in enumerate(files):
        stamp = rospy.Time.from_sec(base + 0.1 * i)
        p = PoseStamped()
        p.header.stamp = rospy.Time.from_sec(base + 0.1 * 4 - 0.01) if a.reorder and i == 5 else stamp
        p.pose.position.x, p.pose.position.z = 0.5 * 0.1 * i, 1.0
        p.pose.orientation.z, p.pose.orientation.w = math.sin(0.15), math.cos(0.15)
        bag.write("/pose", p, stamp)
        im = CompressedImage()
        im.header.stamp, im.format = stamp, "jpeg"
        with open(os.path.join(a.images, name), "rb") as f:
            im.data = f.read()
        bag.write("/camera/compressed", im, stamp)
