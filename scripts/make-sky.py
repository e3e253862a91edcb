#!/usr/bin/env python3
"""Write the small equirectangular sky that radbake's sky-lit scenes use (docs/sky.md).

A clear sky: deep blue at the zenith, whiter towards the horizon, a soft bright glow around a
low sun (Gaussian in the angle from the sun, so the bake's gathering rays see it smoothly), and a
dim brown ground below the horizon. Pixel (x, y) holds the radiance seen along the direction of
its centre in Mitsuba 3's envmap convention: u = (x + 1/2) / W, v = (y + 1/2) / H, theta = pi v,
phi = 2 pi u, d = (sin phi sin theta, cos theta, -cos phi sin theta) with y up; u = 0 looks
along -z, where the Cornell box and the window room open.

Output: an uncompressed half-float RGB OpenEXR (default 256 x 128, 197 kB; half floats keep
three significant digits, plenty for a sky), written with the standard library only. Same arguments give the same bytes.

    scripts/make-sky.py data/skies/clear-sky.exr
"""

import argparse
import math
import os
import struct
import sys
import tempfile


def sky_radiance(d, sun, sun_sigma, sun_peak):
    """Linear RGB radiance arriving from unit direction d (W sr^-1 m^-2, before the scene's
    scale)."""
    x, y, z = d
    if y < 0.0:
        return (0.10, 0.085, 0.07)
    t = math.sqrt(y)  # 0 at the horizon, 1 at the zenith
    horizon = (0.95, 0.95, 0.92)
    zenith = (0.22, 0.38, 0.85)
    base = [h + (zz - h) * t for h, zz in zip(horizon, zenith)]
    cos_angle = max(-1.0, min(1.0, x * sun[0] + y * sun[1] + z * sun[2]))
    angle = math.acos(cos_angle)
    glow = sun_peak * math.exp(-0.5 * (angle / sun_sigma) ** 2)
    tint = (1.0, 0.86, 0.62)
    return tuple(b + glow * c for b, c in zip(base, tint))


def direction(u, v):
    theta, phi = math.pi * v, 2.0 * math.pi * u
    return (math.sin(phi) * math.sin(theta), math.cos(theta), -math.cos(phi) * math.sin(theta))


def exr_bytes(width, height, pixels):
    """Scanline OpenEXR 2.0, NO_COMPRESSION, HALF channels B, G, R (alphabetical, as the
    format requires); pixels[y][x] = (r, g, b), row 0 at the top."""

    def attribute(name, kind, value):
        return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value

    channels = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", 1, 0, 1, 1) for c in "BGR")
    box = struct.pack("<iiii", 0, 0, width - 1, height - 1)
    header = b"".join([
        struct.pack("<ii", 20000630, 2),
        attribute("channels", "chlist", channels + b"\0"),
        attribute("compression", "compression", b"\0"),
        attribute("dataWindow", "box2i", box),
        attribute("displayWindow", "box2i", box),
        attribute("lineOrder", "lineOrder", b"\0"),
        attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0)),
        attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0)),
        attribute("screenWindowWidth", "float", struct.pack("<f", 1.0)),
        b"\0",
    ])
    line_bytes = 3 * 2 * width
    first = len(header) + 8 * height
    offsets = b"".join(struct.pack("<Q", first + y * (8 + line_bytes)) for y in range(height))
    lines = []
    for y in range(height):
        row = pixels[y]
        data = b"".join(struct.pack("<%de" % width, *[p[c] for p in row]) for c in (2, 1, 0))
        lines.append(struct.pack("<ii", y, len(data)) + data)
    return header + offsets + b"".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("output", help="the .exr file to write")
    parser.add_argument("--width", type=int, default=256)
    parser.add_argument("--height", type=int, default=128)
    parser.add_argument("--sun-elevation", type=float, default=30.0, help="degrees")
    parser.add_argument("--sun-azimuth", type=float, default=20.0,
                        help="degrees from -z towards +x (u = azimuth / 360)")
    parser.add_argument("--sun-sigma", type=float, default=12.0, help="glow width, degrees")
    parser.add_argument("--sun-peak", type=float, default=6.0, help="glow radiance at the sun")
    a = parser.parse_args()
    if a.width < 2 or a.height < 2:
        sys.exit("make-sky.py: --width and --height must be at least 2")
    sun = direction(a.sun_azimuth / 360.0, (90.0 - a.sun_elevation) / 180.0)
    sigma = math.radians(a.sun_sigma)
    pixels = [[sky_radiance(direction((x + 0.5) / a.width, (y + 0.5) / a.height), sun, sigma,
                            a.sun_peak) for x in range(a.width)] for y in range(a.height)]
    data = exr_bytes(a.width, a.height, pixels)
    folder = os.path.dirname(os.path.abspath(a.output))
    with tempfile.NamedTemporaryFile(dir=folder, delete=False) as f:
        f.write(data)
    os.chmod(f.name, 0o644)
    os.replace(f.name, a.output)


if __name__ == "__main__":
    main()
