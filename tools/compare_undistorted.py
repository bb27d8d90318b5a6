#!/usr/bin/env python3
"""Compares an undistorted workspace of `vantage undistort` with COLMAP's.

Usage: compare_undistorted.py ORIGINAL_MODEL OURS COLMAP [--images]
                              [--info-images] [--no-reproj]

ORIGINAL_MODEL is the distorted text model both were made from, OURS the
workspace `vantage undistort` wrote (OURS/sparse/0 and OURS/images), and
COLMAP the workspace of `colmap image_undistorter` with its sparse model
converted to text in COLMAP/txt. Independent of Vantage's code (numpy and
Pillow only), it prints one line per check:

  cameras   the PINHOLE parameters of both, largest relative difference
  points2D  largest distance between the two programs' undistorted features
  reproj    mean reprojection error over every observation: the original
            model (its own camera model), ours and COLMAP's (PINHOLE)
  images    per-channel grey-level differences of the undistorted images on
            the valid area, the pixels both drew (pixels black in either,
            which have no source, are left out): mean, largest, and the
            shares of values that differ at all and by more than 1

and exits with 1 if a check fails: cameras differ by more than 1e-9
(relative), features by more than 1e-6 px, the mean errors by more than
0.01 px (not checked with --no-reproj, for a model whose points do not fit
its cameras), or any valid pixel value by more than 1 grey level (printed
only with --info-images: JPEG photos, whose pixels the two programs'
decoders already set about a grey level apart).
"""
import math
import os
import sys

import numpy as np
from PIL import Image


def read_cameras(path):
    cameras = {}
    for line in open(path):
        if line.startswith('#') or not line.strip():
            continue
        f = line.split()
        cameras[int(f[0])] = (f[1], int(f[2]), int(f[3]),
                              [float(v) for v in f[4:]])
    return cameras


def read_images(path):
    images = {}
    lines = [l for l in open(path) if not l.startswith('#')]
    for head, pts in zip(lines[0::2], lines[1::2]):
        f = head.split()
        q = [float(v) for v in f[1:5]]
        t = np.array([float(v) for v in f[5:8]])
        xs = pts.split()
        obs = [(float(xs[i]), float(xs[i + 1]), int(xs[i + 2]))
               for i in range(0, len(xs), 3)]
        images[int(f[0])] = (q, t, int(f[8]), f[9], obs)
    return images


def read_points(path):
    points = {}
    for line in open(path):
        if line.startswith('#') or not line.strip():
            continue
        f = line.split()
        points[int(f[0])] = np.array([float(v) for v in f[1:4]])
    return points


def rotation(q):
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def project(camera, p):
    model, _, _, k = camera
    u, v = p[0] / p[2], p[1] / p[2]
    if model == 'PINHOLE':
        return k[0] * u + k[2], k[1] * v + k[3]
    r2 = u * u + v * v
    if model == 'SIMPLE_RADIAL':
        d = 1 + k[3] * r2
    elif model == 'RADIAL':
        d = 1 + k[3] * r2 + k[4] * r2 * r2
    else:
        raise ValueError('unsupported camera model ' + model)
    return k[0] * d * u + k[1], k[0] * d * v + k[2]


def mean_error(model_dir):
    cameras = read_cameras(os.path.join(model_dir, 'cameras.txt'))
    images = read_images(os.path.join(model_dir, 'images.txt'))
    points = read_points(os.path.join(model_dir, 'points3D.txt'))
    total, n = 0.0, 0
    for q, t, cam, _, obs in images.values():
        r = rotation(q)
        for x, y, pid in obs:
            if pid < 0:
                continue
            pc = r @ points[pid] + t
            if pc[2] <= 0:
                continue
            px, py = project(cameras[cam], pc)
            total += math.hypot(px - x, py - y)
            n += 1
    return total / max(n, 1), n


# Issue 15's requirement: undistorted images within 1 grey level of
# COLMAP's on the valid area. The warp and resize follow COLMAP's arithmetic,
# so nearly every value is equal; the one level allows for a sample position
# computed with the distortion polynomial's terms in another order, which
# can move a sum that lies within 1e-12 of a .5 to the other side.
MAX_GREY_DIFFERENCE = 1


def compare_images(ours_dir, colmap_dir, names):
    worst_max, means, differing, above_1, values = 0, [], 0, 0, 0
    for name in names:
        a = np.asarray(Image.open(os.path.join(ours_dir, name))).astype(int)
        b = np.asarray(Image.open(os.path.join(colmap_dir, name))).astype(int)
        if a.shape != b.shape:
            print('images    %s: sizes differ %s vs %s' % (name, a.shape,
                                                          b.shape))
            return False
        if a.ndim == 2:
            a, b = a[..., None], b[..., None]
        valid = (a.max(axis=2) > 0) & (b.max(axis=2) > 0)
        d = np.abs(a - b)[valid]
        means.append(d.mean())
        worst_max = max(worst_max, int(d.max()))
        differing += int((d > 0).sum())
        above_1 += int((d > 1).sum())
        values += d.size
    print('images    %d images, %d values on the valid area: mean |difference| '
          '%.4f grey levels (worst image %.4f), max %d; values differing: '
          '%.4f %%, by more than 1: %.4f %%' %
          (len(names), values, float(np.mean(means)), max(means), worst_max,
           100 * differing / values, 100 * above_1 / values))
    return worst_max <= MAX_GREY_DIFFERENCE


def main():
    original, ours, colmap = sys.argv[1:4]
    ours_model = os.path.join(ours, 'sparse', '0')
    colmap_model = os.path.join(colmap, 'txt')
    ok = True

    a = read_cameras(os.path.join(ours_model, 'cameras.txt'))
    b = read_cameras(os.path.join(colmap_model, 'cameras.txt'))
    worst = 0.0
    for cid, (model, w, h, k) in a.items():
        bm, bw, bh, bk = b[cid]
        if (model, w, h) != (bm, bw, bh):
            print('cameras   camera %d: %s %dx%d vs %s %dx%d' %
                  (cid, model, w, h, bm, bw, bh))
            ok = False
        worst = max([worst] + [abs(x - y) / max(abs(y), 1e-300)
                               for x, y in zip(k, bk)])
    print('cameras   %d PINHOLE cameras, sizes %s, largest relative '
          'parameter difference %.2e' %
          (len(a), sorted({(w, h) for _, w, h, _ in a.values()}), worst))
    ok &= worst <= 1e-9

    ia = read_images(os.path.join(ours_model, 'images.txt'))
    ib = read_images(os.path.join(colmap_model, 'images.txt'))
    by_name = {v[3]: v for v in ib.values()}
    shift = 0.0
    for q, t, cam, name, obs in ia.values():
        other = by_name[name][4]
        for (x, y, _), (x2, y2, _) in zip(obs, other):
            shift = max(shift, math.hypot(x - x2, y - y2))
    print('points2D  largest distance between the two undistorted features: '
          '%.2e px' % shift)
    ok &= shift <= 1e-6

    e0, n0 = mean_error(original)
    e1, n1 = mean_error(ours_model)
    e2, _ = mean_error(colmap_model)
    print('reproj    mean reprojection error over %d observations: original '
          '%.4f px, ours %.4f px, COLMAP %.4f px' % (n0, e0, e1, e2))
    if '--no-reproj' not in sys.argv:
        ok &= n0 == n1 and abs(e1 - e0) <= 0.01 and abs(e2 - e0) <= 0.01

    if '--images' in sys.argv:
        names = sorted(v[3] for v in ia.values())
        agree = compare_images(os.path.join(ours, 'images'),
                               os.path.join(colmap, 'images'), names)
        if '--info-images' not in sys.argv:
            ok &= agree
    print('compare_undistorted: %s' % ('agree' if ok else 'DIFFER'))
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
