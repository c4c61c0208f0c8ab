"""Reads a flight file with plain h5py (no latentslam code) and compares it with what the C++
writer was given. Usage: read_flight.py FLIGHT.h5 DIR_WITH_EXPECTED_FILES. Exit 0 when equal."""
import json
import sys

import h5py
import numpy as np


def text(v):
    """Strings are fixed-length UTF-8: h5py gives them as bytes."""
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)


def main(path, expected_dir):
    with open(f"{expected_dir}/expected.json") as f:
        want = json.load(f)
    rgb_want = np.fromfile(f"{expected_dir}/expected_rgb.bin", dtype=np.uint8)
    with h5py.File(path, "r") as f:
        assert text(f.attrs["format"]) == "lslam-flight", f.attrs["format"]
        assert int(f.attrs["version"]) == 1
        rgb = f["camera/rgb"]
        assert rgb.dtype == np.uint8 and list(rgb.shape) == want["shape"], (rgb.dtype, rgb.shape)
        assert rgb.chunks == (1,) + tuple(want["shape"][1:]), rgb.chunks
        assert rgb.compression == "gzip", rgb.compression
        assert rgb.fletcher32 and f["odometry/pose"].fletcher32, "every dataset carries Fletcher-32 checksums"
        assert np.array_equal(rgb[...].reshape(-1), rgb_want), "frames differ"
        ts = f["camera/timestamp"]
        assert ts.dtype == np.float64 and np.array_equal(ts[...], np.array(want["timestamps"]))
        act = f["action"]
        assert act.dtype == np.float32
        assert [text(n) for n in act.attrs["names"]] == want["action_names"], act.attrs["names"]
        assert np.array_equal(act[...], np.array(want["actions"], dtype=np.float32))
        odo = f["odometry/pose"]
        assert odo.dtype == np.float32
        assert np.array_equal(odo[...], np.array(want["odometry"], dtype=np.float32))
        gt = f["groundtruth/pose"]
        assert [text(c) for c in gt.attrs["columns"]] == want["groundtruth_columns"]
        assert np.array_equal(gt[...], np.array(want["groundtruth"], dtype=np.float32))
    print("flight ok:", path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
