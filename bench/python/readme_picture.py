#!/usr/bin/env python3
"""The README's Python picture: a part built with raycast.csg (a 4x4 numpy
transform included), rendered by Scene.render and written as PNG here.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/readme_picture.py docs/images/python_csg.png
"""
import struct
import sys
import zlib

import numpy as np

from raycast import csg


def write_png(path, rgb):
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[r].tobytes() for r in range(h))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main():
    tilt = np.eye(4)
    a = np.radians(30)
    tilt[:3, :3] = [[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]]
    tilt[:3, 3] = [0, 0, 1]
    holes = [csg.translate([x, y, -1], csg.cylinder(h=4, r=0.6)) for x in (-3, 3) for y in (-3, 3)]
    plate = csg.difference(csg.cube([8, 8, 1.5], center=True), *holes)
    part = csg.union(csg.color("steelblue", plate),
                     csg.color("orange", csg.multmatrix(tilt, csg.difference(
                         csg.sphere(r=2), csg.cube([5, 5, 1.2], center=True)))))
    img = part.scene().render(width=400, height=300, eye=[14, -16, 12], center=[0, 0, 0.5], fov=35)
    write_png(sys.argv[1] if len(sys.argv) > 1 else "python_csg.png", img)


if __name__ == "__main__":
    main()
