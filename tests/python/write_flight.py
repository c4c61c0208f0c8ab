"""Writes a small flight with plain h5py, the way another lab's recorder would (its own choices of
string storage and chunking), for the C++ reader to open. Usage: write_flight.py OUT.h5"""
import sys

import h5py
import numpy as np

n, h, w = 5, 6, 8
with h5py.File(sys.argv[1], "w") as f:
    f.attrs["format"] = "lslam-flight"
    f.attrs["version"] = np.int64(1)
    rgb = (np.arange(n * h * w * 3) % 251).astype(np.uint8).reshape(n, h, w, 3)
    f.create_dataset("camera/rgb", data=rgb, chunks=(1, h, w, 3), compression="gzip")
    f.create_dataset("camera/timestamp", data=np.arange(n) * 0.1 + 5.0)
    act = f.create_dataset("action", data=np.full((n, 4), 0.25, np.float32))
    act.attrs["names"] = np.array([b"yaw", b"pitch", b"roll", b"thrust"])  # fixed-length strings
    f.create_dataset("odometry/pose", data=np.arange(n * 4, dtype=np.float32).reshape(n, 4))
