#!/usr/bin/env python3
"""The absolute trajectory error of a TUM-format estimate against TUM-format ground truth, after
the best 2-D rigid motion (or with `similarity`, the best similarity; Umeyama 1991) on x, y: what
`lslam-eval` reports as the map error, computed here independently of it (numpy only). Prints
"rms max".

    ape2d.py ESTIMATE.tum GROUNDTRUTH.tum [rigid|similarity]
"""
import sys

import numpy as np


def load(path):
    a = np.loadtxt(path, comments="#", ndmin=2)
    return a[:, 0], a[:, 1:3]


t_e, e = load(sys.argv[1])
t_g, g = load(sys.argv[2])
assert np.allclose(t_e, t_g), "the two files do not have the same timestamps"
me, mg = e.mean(0), g.mean(0)
E, G = e - me, g - mg
U, S, Vt = np.linalg.svd(G.T @ E / len(e))
D = np.diag([1, np.sign(np.linalg.det(U @ Vt))])
R = U @ D @ Vt
kind = sys.argv[3] if len(sys.argv) > 3 else "rigid"
assert kind in ("rigid", "similarity"), kind
s = np.trace(np.diag(S) @ D) / (E ** 2).sum(1).mean() if kind == "similarity" else 1.0
r = np.linalg.norm(g - (s * (R @ e.T).T + (mg - s * R @ me)), axis=1)
print(f"{np.sqrt((r ** 2).mean()):.9f} {r.max():.9f}")
