#!/usr/bin/env python3
"""Write the textured Cornell box of docs/textures.md into data/cornell-textured/.

The box of data/cornell-box with two textured walls: the floor carries a checkerboard (checker.png,
64 x 64 texels, 8-texel squares, repeated 4 x 4 times over the floor) and the back wall a
wood-like grain (wood.png, 128 x 128, stretched once over the wall). Both are 8-bit sRGB PNGs whose
texels decode to linear reflectances below 0.9, so the scene file's scale keeps them below 1.
floor.obj and back.obj repeat the published geometry with `vt` coordinates (v = 0 at the image's
bottom row); the other parts are read from ../cornell-box.

Standard library only (zlib for the PNG stream). Same arguments give the same bytes.
"""

import argparse
import math
import os
import struct
import zlib


def srgb_byte(linear):
    linear = min(max(linear, 0.0), 1.0)
    encoded = 12.92 * linear if linear <= 0.0031308 else 1.055 * linear ** (1 / 2.4) - 0.055
    return int(round(encoded * 255))


def write_png(path, width, height, rows):
    """rows: height lists of width (r, g, b) linear triples, top row first."""
    raw = b"".join(b"\x00" + bytes(srgb_byte(c) for px in row for c in px) for row in rows)

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9))
    png += chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def checker(size=64, square=8):
    light, dark = (0.80, 0.78, 0.74), (0.12, 0.13, 0.16)
    return [[light if (x // square + y // square) % 2 == 0 else dark for x in range(size)]
            for y in range(size)]


def wood(size=128):
    rows = []
    for y in range(size):
        row = []
        for x in range(size):
            # Rings around a point below the image, wobbled by two sines: a plank's grain.
            dx, dy = x - size * 0.3, y + size * 1.5
            r = math.hypot(dx, dy) + 3.0 * math.sin(x * 0.21) + 1.5 * math.sin(y * 0.13 + x * 0.05)
            ring = 0.5 + 0.5 * math.sin(r * 0.55)
            ring = ring ** 3
            base = (0.55, 0.33, 0.16)
            row.append(tuple(c * (0.55 + 0.45 * (1 - ring)) for c in base))
        rows.append(row)
    return rows


FLOOR = [(552.8, 0, 0), (0, 0, 0), (0, 0, 559.2), (549.6, 0, 559.2)]
BACK = [(549.6, 0, 559.2), (0, 0, 559.2), (0, 548.8, 559.2), (556, 548.8, 559.2)]


def write_obj(path, name, corners, uvs):
    lines = [f"# Cornell box {name} with texture coordinates (scripts/make-cornell-textured.py).",
             f"o {name}"]
    lines += [f"v {x:g} {y:g} {z:g}" for x, y, z in corners]
    lines += [f"vt {u:g} {v:g}" for u, v in uvs]
    lines.append("f 1/1 2/2 3/3 4/4")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", nargs="?", default="data/cornell-textured")
    args = parser.parse_args()
    os.makedirs(args.folder, exist_ok=True)
    write_png(os.path.join(args.folder, "checker.png"), 64, 64, checker())
    write_png(os.path.join(args.folder, "wood.png"), 128, 128, wood())
    # Floor: u along -x (the first edge), v along +z, 4 repeats each way.
    write_obj(os.path.join(args.folder, "floor.obj"), "floor", FLOOR,
              [(0, 0), (4, 0), (4, 4), (0, 4)])
    # Back wall seen from the camera: u from left (x = 549.6) to right (x = 0), v up.
    write_obj(os.path.join(args.folder, "back.obj"), "back", BACK, [(0, 0), (1, 0), (1, 1), (0, 1)])


if __name__ == "__main__":
    main()
