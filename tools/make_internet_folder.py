#!/usr/bin/python3
"""Turns a folder of one camera's photos of one place into what an internet
collection of that place looks like, to measure the mapper on it (issue 19:
a landmark photographed by many people). Every output photo is one input
photo, chosen at random and changed as photos found online differ:

  - its own camera: cropped to 45-100% of each side (a zoom, or a crop in an
    editor), the crop placed anywhere in the frame (so the principal point
    is off centre, up to half the cropped-away margin), one in five cut to
    another aspect (4:3, 1:1, 16:9), then resized to 480-1280 px on its
    longest side (so the focal length in pixels differs per photo, and no
    two photos share a size);
  - one in six turned a quarter (portrait, no EXIF orientation to undo it);
  - its own light and processing: gamma 0.6-1.6, contrast and brightness,
    saturation 0-1.4 (one in ten grey), JPEG quality 55-95;
  - no EXIF, and a random name, so neither the names nor the metadata say
    which photos were taken near each other.

Seeded: the same input and seed give the same folder. Each output line
names the input photo, the output photo, its size, JPEG quality and the
factor its focal length in pixels was scaled by (the truth for the focal
check and the refined intrinsics).

    tools/make_internet_folder.py INPUT_DIR OUTPUT_DIR [--count N] [--seed S]
"""
import argparse
import os
import sys

import numpy as np
from PIL import Image, ImageEnhance


def changed(img, rng):
    w, h = img.size
    share = rng.uniform(0.45, 1.0)
    cw, ch = share * w, share * h
    if rng.random() < 0.2:  # another aspect ratio
        aspect = rng.choice([4 / 3, 1.0, 16 / 9])
        if cw / ch > aspect:
            cw = ch * aspect
        else:
            ch = cw / aspect
    # Crop anywhere within half of the margin the crop leaves on each side.
    x0 = (w - cw) / 2 + rng.uniform(-0.5, 0.5) * (w - cw) / 2
    y0 = (h - ch) / 2 + rng.uniform(-0.5, 0.5) * (h - ch) / 2
    img = img.crop((round(x0), round(y0), round(x0 + cw), round(y0 + ch)))
    longest = int(rng.integers(480, 1281))
    scale = longest / max(img.size)
    img = img.resize((max(1, round(img.size[0] * scale)),
                      max(1, round(img.size[1] * scale))), Image.LANCZOS)
    if rng.random() < 1 / 6:
        img = img.transpose(Image.ROTATE_90 if rng.random() < 0.5 else
                            Image.ROTATE_270)
    pixels = np.asarray(img).astype(np.float64) / 255.0
    pixels = pixels ** rng.uniform(0.6, 1.6)
    pixels = (pixels - 0.5) * rng.uniform(0.75, 1.3) + 0.5 + rng.uniform(-0.1, 0.1)
    img = Image.fromarray((np.clip(pixels, 0, 1) * 255).round().astype(np.uint8))
    saturation = 0.0 if rng.random() < 0.1 else rng.uniform(0.5, 1.4)
    img = ImageEnhance.Color(img).enhance(saturation)
    return img, int(rng.integers(55, 96)), scale


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("input")
    parser.add_argument("output")
    parser.add_argument("--count", type=int, default=150)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    names = sorted(n for n in os.listdir(args.input)
                   if n.lower().endswith((".jpg", ".jpeg", ".png")))
    if not names:
        sys.exit(f"make_internet_folder: {args.input}: no images")
    rng = np.random.default_rng(args.seed)
    picks = rng.choice(len(names), size=min(args.count, len(names)), replace=False)
    os.makedirs(args.output, exist_ok=True)
    used = set()
    for i in sorted(picks):
        img, quality, scale = changed(Image.open(os.path.join(args.input, names[i])).convert("RGB"), rng)
        name = "%08x.jpg" % rng.integers(0, 2**32)
        while name in used:
            name = "%08x.jpg" % rng.integers(0, 2**32)
        used.add(name)
        tmp = os.path.join(args.output, name + ".tmp")
        img.save(tmp, "JPEG", quality=quality)
        os.replace(tmp, os.path.join(args.output, name))
        # The resize factor: the photo's focal length in pixels is the
        # input camera's times this (a crop keeps it), the truth to hold
        # the focal check and the refined intrinsics to.
        print(f"{names[i]} -> {name} {img.size[0]}x{img.size[1]} q{quality} "
              f"focal x{scale:.5f}")


if __name__ == "__main__":
    main()
