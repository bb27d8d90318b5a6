#!/usr/bin/python3
"""Reads a georeferenced PLY as a tool that knows nothing of Vantage would:
the PLY header by hand, the vertex records with NumPy, the CRS from
crs.wkt (WKT2) beside it, else the .prj (ESRI WKT1) of the same name. Prints one JSON object: the point
count, the CRS name and units from the WKT, the first point, the median, the
bounding box and whether it lies in UTM's range (easting 100-900 km, northing
0-10,000 km). Used by the tests; usage: read_projected_ply.py FILE.ply"""
import json
import os
import re
import sys

import numpy as np

TYPES = {"char": "i1", "uchar": "u1", "short": "i2", "ushort": "u2",
         "int": "i4", "uint": "u4", "float": "f4", "double": "f8",
         "int8": "i1", "uint8": "u1", "int16": "i2", "uint16": "u2",
         "int32": "i4", "uint32": "u4", "float32": "f4", "float64": "f8"}


def read_ply(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    if header[0] != "ply":
        raise SystemExit(f"{path}: not a PLY file")
    fmt = header[1].split()[1]
    if fmt != "binary_little_endian":
        raise SystemExit(f"{path}: this reader handles binary_little_endian only")
    count, fields, comments = 0, [], []
    for line in header:
        words = line.split()
        if words[0] == "element" and words[1] == "vertex":
            count = int(words[2])
        elif words[0] == "property":
            fields.append((words[2], "<" + TYPES[words[1]]))
        elif words[0] == "comment":
            comments.append(line[len("comment "):])
    vertices = np.frombuffer(data, dtype=np.dtype(fields), count=count,
                             offset=end)
    return vertices, comments, fields


def main():
    path = sys.argv[1]
    vertices, comments, fields = read_ply(path)
    wkt = os.path.join(os.path.dirname(path), "crs.wkt")
    wkt_path = wkt if os.path.exists(wkt) else os.path.splitext(path)[0] + ".prj"
    with open(wkt_path) as f:
        wkt = f.read()
    name = re.match(r'\s*(?:PROJCS|PROJCRS)\["([^"]+)"', wkt)
    units = re.findall(r'UNIT\["([^"]+)"', wkt)
    xyz = np.stack([vertices["x"], vertices["y"], vertices["z"]], axis=1)
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    print(json.dumps({
        "points": int(len(xyz)),
        "coordinate_types": [t for n, t in fields if n in ("x", "y", "z")],
        "crs_name": name.group(1) if name else "",
        "units": "metre" if units and units[-1].lower() in ("metre", "meter")
                 else (units[-1] if units else ""),
        "comments": comments,
        "first": xyz[0].tolist(),
        "median": np.median(xyz, axis=0).tolist(),
        "min": lo.tolist(),
        "max": hi.tolist(),
        "utm_range": bool(lo[0] > 1e5 and hi[0] < 9e5 and lo[1] >= 0
                          and hi[1] < 1e7),
    }))


if __name__ == "__main__":
    main()
