#!/usr/bin/env python3
"""Relative-pose errors of a workspace's verified pairs against Strecha
ground truth: for every pair with a stored relative pose, the rotation
error and the translation-direction error (degrees), worst first.

  tools/pair_pose_errors.py WORKSPACE GT_DIR [--top N]

WORKSPACE is a `vantage features/match` workspace (its database.db);
GT_DIR holds Strecha's NAME.camera files (K, distortion, R, C, size).
Needs numpy (python3-numpy, pulled in by python3-matplotlib)."""
import argparse
import os
import sqlite3
import sys

import numpy as np

PAIR_ID_FACTOR = 2147483647  # as COLMAP: pair_id = id1 * F + id2


def world_to_camera(gt_dir, name):
    """Strecha's .camera: K (3x3), distortion (3), R camera-to-world, C."""
    values = [float(v) for v in open(os.path.join(gt_dir, name + ".camera")).read().split()]
    rotation = np.array(values[12:21]).reshape(3, 3).T
    centre = np.array(values[21:24])
    return rotation, centre


def angle_deg(cosine):
    return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workspace")
    parser.add_argument("gt_dir")
    parser.add_argument("--top", type=int, default=8, help="worst pairs listed")
    args = parser.parse_args()
    db = os.path.join(args.workspace, "database.db")
    if not os.path.isfile(db):
        sys.exit(f"pair_pose_errors: {db}: no workspace database")
    con = sqlite3.connect(db)
    names = dict(con.execute("SELECT image_id, name FROM images"))
    rows = []
    for pair_id, inliers, R, t, has_pose in con.execute(
            "SELECT pair_id, rows, R, t, has_relative_pose FROM two_view_geometries"):
        if not has_pose:
            continue
        i, j = names[pair_id // PAIR_ID_FACTOR], names[pair_id % PAIR_ID_FACTOR]
        R = np.frombuffer(R, dtype=np.float64).reshape(3, 3)
        t = np.frombuffer(t, dtype=np.float64)
        Ri, Ci = world_to_camera(args.gt_dir, i)
        Rj, Cj = world_to_camera(args.gt_dir, j)
        R_true = Rj @ Ri.T
        t_true = Rj @ (Ci - Cj)
        rotation = angle_deg((np.trace(R.T @ R_true) - 1) / 2)
        direction = angle_deg(t @ t_true / np.linalg.norm(t) / np.linalg.norm(t_true))
        rows.append((rotation, direction, inliers, i, j))
    if not rows:
        sys.exit("pair_pose_errors: no pair with a relative pose")
    rows.sort(reverse=True)
    print(f"{'pair':<22} {'inliers':>7} {'rotation':>9} {'direction':>9}  (degrees)")
    for rotation, direction, inliers, i, j in rows[:args.top]:
        print(f"{i + ' - ' + j:<22} {inliers:>7} {rotation:>9.3f} {direction:>9.3f}")
    r = np.array([row[0] for row in rows])
    d = np.array([row[1] for row in rows])
    print(f"{len(rows)} pairs with a pose: rotation median {np.median(r):.3f} max {r.max():.3f}; "
          f"direction median {np.median(d):.3f} max {d.max():.3f}; "
          f"{int((r > 0.5).sum())} above 0.5 deg, {int((d > 2).sum())} above 2 deg")


if __name__ == "__main__":
    main()
