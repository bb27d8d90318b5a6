#!/usr/bin/python3
"""Camera poses of two models of the same images, compared after the
similarity that best maps the first's camera centres onto the second's
(Umeyama): the largest and median rotation difference in degrees and
position difference as a share of the second's camera extent, over the
images both registered. Reads each model's sparse/images.txt (COLMAP
text). Used by tools/bench-slurm; runs alone:
    tools/compare_models.py MODEL_A MODEL_B
"""
import sys

import numpy as np


def poses(model):
    out = {}
    lines = [l for l in open(model + "/sparse/images.txt") if not l.startswith("#")]
    for line in lines[::2]:
        f = line.split()
        w, x, y, z = np.array(list(map(float, f[1:5]))) / np.linalg.norm(list(map(float, f[1:5])))
        t = np.array(list(map(float, f[5:8])))
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        out[f[9]] = (r, -r.T @ t)
    return out


def compare(model_a, model_b):
    pa, pb = poses(model_a), poses(model_b)
    common = sorted(set(pa) & set(pb))
    a = np.array([pa[k][1] for k in common])
    b = np.array([pb[k][1] for k in common])
    ma, mb = a.mean(0), b.mean(0)
    u, s, vt = np.linalg.svd((b - mb).T @ (a - ma))
    d = np.diag([1, 1, np.sign(np.linalg.det(u @ vt))])
    rot = u @ d @ vt
    scale = (s * np.diag(d)).sum() / ((a - ma) ** 2).sum()
    extent = np.ptp(b, axis=0).max()
    pos = np.linalg.norm(scale * (a - ma) @ rot.T + mb - b, axis=1) / extent
    ang = [np.degrees(np.arccos(np.clip((np.trace(pb[k][0] @ (pa[k][0] @ rot.T).T) - 1) / 2, -1, 1)))
           for k in common]
    return len(pa), len(pb), len(common), max(ang), float(np.median(ang)), pos.max(), float(np.median(pos))


if __name__ == "__main__":
    na, nb, n, rmax, rmed, pmax, pmed = compare(sys.argv[1], sys.argv[2])
    print(f"images {na} / {nb}, {n} in both; rotation max {rmax:.3g} deg, median {rmed:.3g} deg; "
          f"position max {100 * pmax:.3g}%, median {100 * pmed:.3g}% of the extent")
