"""The latentslam Python module (python/module.cc) against the real apps: a tiny synthetic flight
made by lslam-synth, mapped by lslam-run and by latentslam.Slam frame by frame, must give the same
map.json byte for byte; flights written from numpy are read back by h5py and mapped by lslam-run;
the Encoder's means are the map's view-cell descriptors; errors are Python exceptions carrying
lslam-run's messages. Run from ctest (tests/CMakeLists.txt: PYTHONPATH, LSLAM_APP_DIR)."""
import json
import os
import subprocess
import threading

import h5py
import numpy as np
import pytest

import latentslam as ls

APPS = os.environ["LSLAM_APP_DIR"]
ls.set_log_level("warn")


def app(name, *args):
    """Runs lslam-NAME; returns (exit code, stderr)."""
    p = subprocess.run([f"{APPS}/lslam-{name}", "--log-level", "warn", *args], capture_output=True, text=True)
    return p.returncode, p.stderr


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    path = tmp_path_factory.mktemp("flight") / "tiny.h5"
    code, err = app("synth", "--preset", "tiny", "--set", "frames=150", "--out", str(path))
    assert code == 0, err
    return path


def map_frames(slam, f):
    """Steps `slam` through flight dict `f` the way lslam-run reads a flight; returns the results."""
    gt = f["groundtruth"]
    return [slam.step(f["images"][i], odometry=f["odometry"][i], action=f["actions"][i],
                      timestamp=f["timestamps"][i], groundtruth=None if gt is None else gt[i])
            for i in range(len(f["images"]))]


@pytest.mark.parametrize("kind", ["latent", "template"])
def test_slam_writes_the_map_lslam_run_writes(flight, tmp_path, kind):
    code, err = app("run", "--flight", str(flight), "--view-cells", kind, "--out", str(tmp_path / "run"))
    assert code == 0, err
    f = ls.read_flight(str(flight))
    slam = ls.Slam(view_cells=kind, action_names=f["action_names"], out=str(tmp_path / "py"))
    results = map_frames(slam, f)
    summary = slam.finish()
    assert (tmp_path / "py/map.json").read_bytes() == (tmp_path / "run/map.json").read_bytes()
    by_run = json.loads((tmp_path / "run/summary.json").read_text())
    for k in ("frames", "view_cells", "experiences", "links", "loop_closures"):
        assert summary[k] == by_run[k], k
    # The per-frame results agree with the map they built.
    m = slam.map()
    assert len(results) == slam.frames == len(f["images"])
    assert max(r["view_cell"] for r in results) + 1 == m["view_cell_descriptors"].shape[0]
    assert max(r["experience"] for r in results) + 1 == m["experience_poses"].shape[0]
    assert sum(r["loop_closure"] for r in results) == summary["loop_closures"] == int(m["link_is_closure"].sum())
    saved = json.loads((tmp_path / "py/map.json").read_text())
    assert [e["view_cell"] for e in saved["experiences"]] == m["experience_view_cells"].tolist()
    with pytest.raises(ls.ConfigError, match="finished"):
        slam.step(f["images"][0], odometry=f["odometry"][0])


def test_the_encoders_means_are_the_view_cells_descriptors(flight):
    f = ls.read_flight(str(flight))
    slam = ls.Slam(action_names=f["action_names"])
    created = [r["frame"] for r in map_frames(slam, f) if r["new_view_cell"]]
    enc = ls.Encoder()
    assert enc.action_names == f["action_names"]
    means, stds = enc.encode(f["images"], f["actions"])
    assert means.shape == stds.shape == (len(f["images"]), enc.latent_size)
    assert (stds > 0).all()
    # A cell stores its frame's mean as a unit vector (float32: each element within a few ulps).
    unit = means[created] / np.linalg.norm(means[created], axis=1, keepdims=True)
    np.testing.assert_allclose(unit, slam.map()["view_cell_descriptors"], rtol=0, atol=1e-6)
    # Without commands the filter sees zeros: another sequence of states.
    assert not np.allclose(enc.encode(f["images"])[0][1:], means[1:])


def test_a_saved_map_is_continued(flight, tmp_path):
    f = ls.read_flight(str(flight))
    first = ls.Slam(action_names=f["action_names"])
    map_frames(first, f)
    first.save_map(str(tmp_path / "map.json"))
    cells = first.map()["view_cell_descriptors"].shape[0]
    again = ls.Slam(action_names=f["action_names"], load_map=str(tmp_path / "map.json"))
    assert again.map()["view_cell_descriptors"].shape[0] == cells
    r = again.step(f["images"][0], odometry=f["odometry"][0])
    assert 0 <= r["view_cell"] < cells and not r["new_view_cell"], "the first frame is recognised in the loaded map"


def test_flights_written_from_numpy_are_real_flights(flight, tmp_path):
    f = ls.read_flight(str(flight))
    n = 40
    out = tmp_path / "written.h5"
    ls.write_flight(str(out), f["images"][:n], f["timestamps"][:n], f["odometry"][:n], f["actions"][:n],
                    f["action_names"], f["groundtruth"][:n], f["groundtruth_columns"])
    g = ls.read_flight(str(out))
    for k in ("images", "timestamps", "odometry", "actions", "groundtruth"):
        np.testing.assert_array_equal(g[k], f[k][:n], err_msg=k)
    assert g["action_names"] == f["action_names"] and g["has_commands"]
    with h5py.File(out, "r") as h:  # an independent reader
        np.testing.assert_array_equal(h["camera/rgb"][...], f["images"][:n])
        np.testing.assert_array_equal(h["odometry/pose"][...], f["odometry"][:n])
    code, err = app("run", "--flight", str(out), "--out", str(tmp_path / "run"))
    assert code == 0, err
    # Without commands or ground truth: the one "none" column of zeros, as lslam-import writes.
    ls.write_flight(str(tmp_path / "video.h5"), f["images"][:n], f["timestamps"][:n], f["odometry"][:n])
    v = ls.read_flight(str(tmp_path / "video.h5"))
    assert v["action_names"] == ["none"] and not v["has_commands"] and v["groundtruth"] is None
    assert (v["actions"] == 0).all()


def test_bad_input_raises_the_apps_messages(flight, tmp_path):
    code, err = app("run", "--flight", str(flight), "--model", str(flight), "--out", str(tmp_path / "run"))
    assert code == 3
    with pytest.raises(ls.DataError) as e:
        ls.Slam(model=str(flight))
    assert err.strip() == "lslam-run: error: " + str(e.value)
    assert str(flight) in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(ls.ConfigError, match="view_cells.kind"):
        ls.Slam(set=["view_cells.kind=bogus"])
    with pytest.raises(ls.DataError, match="missing.h5"):
        ls.read_flight(str(tmp_path / "missing.h5"))
    f = ls.read_flight(str(flight))
    slam = ls.Slam(action_names=f["action_names"])
    with pytest.raises(ls.ConfigError, match=r"image: shape \(48, 64\), expected \(n, n, 3\)"):
        slam.step(f["images"][0][:, :, 0], odometry=f["odometry"][0])
    with pytest.raises(ls.ConfigError, match="odometry: shape"):
        slam.step(f["images"][0], odometry=[0, 0, 0])
    with pytest.raises(ls.ConfigError, match="action: 2 values, the model takes 4"):
        slam.step(f["images"][0], odometry=f["odometry"][0], action=[0, 0])
    assert slam.frames == 0, "a refused frame is not mapped"
    with pytest.raises(ls.ConfigError, match="out folder"):
        slam.finish()
    with pytest.raises(ls.ConfigError, match="odometry: shape"):
        ls.write_flight(str(tmp_path / "bad.h5"), f["images"][:3], f["timestamps"][:3], f["odometry"][:2])
    assert not (tmp_path / "bad.h5").exists()


def test_sessions_in_threads_map_as_one_does(flight):
    """The GIL is released during a step: two sessions in two threads, each the same map."""
    f = ls.read_flight(str(flight))
    alone = ls.Slam(action_names=f["action_names"])
    map_frames(alone, f)
    want = alone.map()
    maps = [None, None]

    def run(k):
        s = ls.Slam(action_names=f["action_names"])
        map_frames(s, f)
        maps[k] = s.map()

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for m in maps:
        for k in want:
            np.testing.assert_array_equal(m[k], want[k], err_msg=k)


def test_images_that_are_not_contiguous_map_as_their_copies(flight):
    f = ls.read_flight(str(flight))
    flipped = f["images"][:, :, ::-1]  # a strided view: the module copies it, numpy cannot lend it
    a, b = ls.Slam(view_cells="template"), ls.Slam(view_cells="template")
    for i in range(20):
        ra = a.step(flipped[i], odometry=f["odometry"][i])
        rb = b.step(np.ascontiguousarray(flipped[i]), odometry=f["odometry"][i])
        del ra["ms"], rb["ms"]
        assert ra == rb
