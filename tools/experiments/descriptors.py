#!/usr/bin/python3
"""How well a model's descriptors tell places apart, before any threshold or back end.

Runs the exported posterior (the archive's own `preprocess` and `step`, through Python's torch)
over every frame of each flight, then scores nearest-neighbour place recognition the way
lslam-eval scores view cells: each frame's nearest earlier frame (older than --exclude-recent-s)
by cosine distance is a match, true when the two ground-truth poses are within 1 m and 45 degrees;
recall is over the frames that have such an earlier pose. The area under the precision-recall
curve (trapezoids from recall 0, precision 1) and the highest recall at precision >= 0.98 are
printed for the descriptors as they are and transformed with statistics of the training flights
(centred; standardised per dimension; PCA-whitened), each matched frame by frame or as a
sequence (the mean distance over a diagonal of L frames, as SeqSLAM does). A last column ranks
the raw matches by a ratio test instead of their distance: the nearest earlier frame's distance
over that of the nearest earlier frame taken more than --ratio-apart-s from it (another place,
as far as a back end without ground truth can tell; Lowe's ratio test).

  tools/experiments/descriptors.py --model data/models/lab/model.pt \
      --train lab-train-{1..7}.h5 --flights tuning-flights/*.h5 [--sequence 1 5]

Use tuning flights only: looking at evaluation flights here would be choosing on them.
"""
import argparse

import h5py
import numpy as np
import torch


def descriptors(model, path):
    """Posterior means of every frame of a flight, its ground-truth poses and timestamps."""
    with h5py.File(path, "r") as f:
        rgb, actions = f["camera/rgb"][:], f["action"][:]
        pose, stamps = f["groundtruth/pose"][:], f["camera/timestamp"][:]
    state, prev, out = model.initial_state(), torch.zeros(1, actions.shape[1]), []
    with torch.no_grad():
        for k in range(len(rgb)):
            mean, _, state = model.step(model.preprocess(torch.from_numpy(rgb[k])), prev, state)
            out.append(mean[0].numpy().copy())
            prev = torch.from_numpy(actions[k])[None]
    return np.array(out), pose, stamps


def transforms(train):
    """Descriptor transforms whose statistics come from the training flights only."""
    mu, sd = train.mean(0), train.std(0) + 1e-6
    w, v = np.linalg.eigh(np.cov((train - mu).T))
    scale = 1 / np.sqrt(w + 1e-3 * w.max())
    return {"raw": lambda d: d, "centred": lambda d: d - mu, "standardised": lambda d: (d - mu) / sd,
            "whitened": lambda d: (d - mu) @ v * scale}


def score(d, pose, stamps, sequence, exclude_recent_s, ratio_apart_s=0.0, radius_m=1.0, heading_deg=45.0):
    """PR-AUC and the recall at precision >= 0.98 of nearest-earlier-frame matching, ranked by
    distance, or with ratio_apart_s > 0 by the ratio test."""
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    dist = 1 - u @ u.T
    if sequence > 1:  # mean over the diagonal of `sequence` frames ending at (i, j)
        acc = dist.copy()
        for k in range(1, sequence):
            acc[k:, k:] += dist[:-k, :-k]
        dist = acc / sequence
    xy, yaw = pose[:, :2], pose[:, 3]
    scored, positives = [], 0
    for i in range(sequence - 1, len(d)):
        old = np.where(stamps <= stamps[i] - exclude_recent_s)[0]
        old = old[old >= sequence - 1]
        if len(old) == 0:
            continue
        near = np.linalg.norm(xy[old] - xy[i], axis=1) <= radius_m
        near &= np.abs((yaw[old] - yaw[i] + np.pi) % (2 * np.pi) - np.pi) <= np.radians(heading_deg)
        positives += bool(near.any())
        j = np.argmin(dist[i, old])
        value = dist[i, old[j]]
        if ratio_apart_s > 0:
            other = old[np.abs(stamps[old] - stamps[old[j]]) > ratio_apart_s]
            value = value / max(dist[i, other].min(), 1e-9) if len(other) else 0.0
        scored.append((value, bool(near[j])))
    scored.sort(key=lambda s: s[0])
    tp = fp = 0
    auc, last_p, last_r, recall_98 = 0.0, 1.0, 0.0, 0.0
    for n, (value, ok) in enumerate(scored):
        tp, fp = tp + ok, fp + (not ok)
        if n + 1 < len(scored) and scored[n + 1][0] == value:
            continue  # ties are accepted together
        p, r = tp / (tp + fp), tp / max(positives, 1)
        auc += (r - last_r) * (p + last_p) / 2
        last_p, last_r = p, r
        if p >= 0.98:
            recall_98 = r
    return auc, recall_98


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", required=True)
    ap.add_argument("--train", nargs="+", required=True, help="training flights: the transforms' statistics")
    ap.add_argument("--flights", nargs="+", required=True, help="flights to score (tuning flights)")
    ap.add_argument("--sequence", nargs="+", type=int, default=[1, 5])
    ap.add_argument("--exclude-recent-s", type=float, default=10.0)
    ap.add_argument("--ratio-apart-s", type=float, default=5.0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    model = torch.jit.load(args.model).eval()
    train = np.concatenate([descriptors(model, p)[0] for p in args.train])
    kinds = transforms(train)
    columns = [(k, s) for k in kinds for s in args.sequence]
    print("| flight | " + " | ".join(f"{k}, sequence {s}" for k, s in columns) + " | raw, ratio test |")
    print("|---" * (len(columns) + 2) + "|")
    for path in args.flights:
        d, pose, stamps = descriptors(model, path)
        cells = [score(kinds[k](d), pose, stamps, s, args.exclude_recent_s) for k, s in columns]
        cells.append(score(d, pose, stamps, 1, args.exclude_recent_s, args.ratio_apart_s))
        print(f"| {path.split('/')[-1]} | " + " | ".join(f"{a:.3f} ({r:.2f})" for a, r in cells) + " |", flush=True)
    print("\nPR-AUC (recall at precision >= 0.98) of nearest-earlier-frame matching.")


if __name__ == "__main__":
    main()
