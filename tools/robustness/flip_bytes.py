#!/usr/bin/python3
"""Measures what damaged flight files do to lslam-run: flips one random bit in a copy of a flight,
runs `lslam-run --view-cells template` on it with a time limit, and counts the outcomes:

  refused   exit 3 with an error naming the file (what the project promises)
  harmless  exit 0 and the same frames.jsonl (latencies aside) as on the intact file
  silent    exit 0 but a different frames.jsonl: wrong results, unnoticed
  crash     killed by a signal (libhdf5 segfaults, aborts)
  hang      still running at the time limit
  other     any other exit code

--as-v1-container rewrites the flight first the way flights were written before checksums
(HDF5's earliest file format, variable-length strings, no Fletcher-32 filter; same datasets, chunks
and compression), so the two containers can be compared on the same content. Debian's python3 with h5py is needed.

  tools/robustness/flip_bytes.py --app-dir build/apps --trials 300 [--as-v1-container] [--first-bytes 4096]
  tools/robustness/flip_bytes.py --app-dir build/apps --as-v1-container --sweep 2048:2400

lslam-run reads a flight without checksums in a child process first (lib/latentslam/io/flight_trial_read.h);
LSLAM_FLIGHT_PROBE_SECONDS shortens its time limit for a sweep over damage that hangs libhdf5.
"""
import argparse
import collections
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile

import h5py


def as_v1_text(v):
    """Strings as the old writer stored them: variable-length (h5py writes str that way)."""
    if isinstance(v, bytes):
        return v.decode()
    if hasattr(v, "dtype") and v.dtype.kind == "S":
        return [x.decode() for x in v]
    return v


def as_v1_container(src, dst):
    with h5py.File(src, "r") as i, h5py.File(dst, "w", libver="earliest") as o:
        for k, v in i.attrs.items():
            o.attrs[k] = as_v1_text(v)

        def copy(name, obj):
            if isinstance(obj, h5py.Group):
                g = o.require_group(name)
                for k, v in obj.attrs.items():
                    g.attrs[k] = as_v1_text(v)
                return
            kw = {}
            if obj.chunks and name == "camera/rgb":
                kw = dict(chunks=obj.chunks, maxshape=obj.maxshape)
                if obj.compression:
                    kw.update(compression=obj.compression, compression_opts=obj.compression_opts)
            d = o.create_dataset(name, data=obj[()], **kw)
            for k, v in obj.attrs.items():
                d.attrs[k] = as_v1_text(v)

        i.visititems(copy)


def run(app_dir, flight, out, timeout):
    cmd = [os.path.join(app_dir, "lslam-run"), "--log-level", "off", "--view-cells", "template",
           "--flight", flight, "--out", out]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, errors="backslashreplace", timeout=timeout)
    except subprocess.TimeoutExpired:
        return "hang", ""
    if p.returncode < 0:
        return "crash", p.stderr
    if p.returncode == 3:
        return "refused", p.stderr
    if p.returncode != 0:
        return "other", p.stderr
    rows = []
    with open(os.path.join(out, "frames.jsonl")) as f:
        for line in f:
            row = json.loads(line)
            row.pop("ms", None)  # the per-frame latencies differ from run to run
            rows.append(row)
    return "ok", rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--app-dir", required=True)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=20)
    ap.add_argument("--as-v1-container", action="store_true")
    ap.add_argument("--first-bytes", type=int, default=0,
                    help="flip only within the first N bytes (the superblock and the first object headers)")
    ap.add_argument("--sweep", metavar="A:B",
                    help="instead of random flips, complement each byte at offsets A to B-1 once")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="lslam-flip-")
    try:
        flight = os.path.join(work, "f.h5")
        subprocess.run([os.path.join(a.app_dir, "lslam-synth"), "--log-level", "warn", "--preset", "tiny", "--set",
                        "frames=40", "--seed", "12", "--out", flight], check=True)
        if a.as_v1_container:
            as_v1_container(flight, flight + ".v1")
            os.replace(flight + ".v1", flight)
        kind, baseline = run(a.app_dir, flight, os.path.join(work, "base"), a.timeout)
        assert kind == "ok", baseline
        size = os.path.getsize(flight)
        rng = random.Random(a.seed)
        counts = collections.Counter()
        if a.sweep:
            start, end = (int(x) for x in a.sweep.split(":"))
            damages = [(o, 0xFF) for o in range(start, min(end, size))]
        else:
            damages = [(rng.randrange(min(size, a.first_bytes) if a.first_bytes else size), 1 << rng.randrange(8))
                       for _ in range(a.trials)]
        for t, (offset, bit) in enumerate(damages):
            damaged = os.path.join(work, "d.h5")
            shutil.copyfile(flight, damaged)
            with open(damaged, "r+b") as f:
                f.seek(offset)
                b = f.read(1)[0]
                f.seek(offset)
                f.write(bytes([b ^ bit]))
            out = os.path.join(work, f"r{t}")
            kind, text = run(a.app_dir, damaged, out, a.timeout)
            if kind == "ok":
                kind = "harmless" if text == baseline else "silent"
            if kind in ("crash", "hang", "silent", "other"):
                print(f"  offset {offset} ^0x{bit:02x}: {kind}", file=sys.stderr, flush=True)
            counts[kind] += 1
            shutil.rmtree(out, ignore_errors=True)
        label = "v1 container (before checksums)" if a.as_v1_container else "checksummed container"
        where = f"within its first {a.first_bytes} bytes" if a.first_bytes else "anywhere"
        what = f"bytes {a.sweep} complemented one at a time" if a.sweep else f"{a.trials} one-bit flips {where}"
        print(f"{label}: {size} bytes, {what}:", ", ".join(
            f"{k} {counts[k]}" for k in ("refused", "harmless", "silent", "crash", "hang", "other")))
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
