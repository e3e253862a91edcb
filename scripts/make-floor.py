#!/usr/bin/env python3
"""Write a multi-room office floor (or the two-room scene of issue 10) as a radbake scene.

The floor is a grid of rooms joined by doorways. Walls are thick closed boxes standing on ONE
floor quad and under ONE ceiling quad, so every wall's foot and head is a contact line that a
patch of the floor or ceiling passes under. Each room has a desk (a top on four legs); some rooms
have a ceiling lamp (an emissive quad 1 cm below the ceiling, facing down). Lengths are metres.

Output: FOLDER/scene.json and one OBJ per part (floor, ceiling, walls, desks, lamps), in the
format of docs/scene-format.md. Front faces point up (floor), down (ceiling) and out of the boxes.

--tessellate N cuts every face into an N x N grid of quads, two triangles each, as CAD exports
do; --target-triangles T instead picks one edge length for the whole scene so that the total is
about T triangles (at least T), so large faces get many cells and small ones few.

--two-rooms writes issue 10's scene instead: two rooms under one ceiling split by a thin wall
standing on the shared floor and back wall, a lamp in one room only, open at the front like the
Cornell box, the camera in front seeing both rooms.

Standard library only. Same arguments give the same bytes.
"""

import argparse
import json
import math
import os
import sys
import tempfile


UMASK = os.umask(0)
os.umask(UMASK)


class Part:
    """Quads of one OBJ file: each quad is four corners, counter-clockwise seen from the front."""

    def __init__(self, name, comment):
        self.name = name
        self.comment = comment
        self.quads = []

    def quad(self, a, b, c, d):
        self.quads.append((a, b, c, d))

    def box(self, lo, hi, skip=()):
        """A closed box from corner lo to corner hi, faces pointing out. skip names faces to
        leave out ('-x', '+x', '-y', '+y', '-z', '+z')."""
        x0, y0, z0 = lo
        x1, y1, z1 = hi
        if not (x0 < x1 and y0 < y1 and z0 < z1):
            raise ValueError(f"empty box {lo} {hi}")
        faces = {
            "-x": ((x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)),
            "+x": ((x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)),
            "-y": ((x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)),
            "+y": ((x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)),
            "-z": ((x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)),
            "+z": ((x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)),
        }
        for key in ("-x", "+x", "-y", "+y", "-z", "+z"):
            if key not in skip:
                self.quad(*faces[key])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def length(v):
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def lerp(a, b, t):
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t)


def cells(quad, edge):
    """Grid cells (nu, nv) of a quad for a target edge length (None: one cell)."""
    if edge is None:
        return 1, 1
    a, b, _, d = quad
    return max(1, math.ceil(length(sub(b, a)) / edge - 1e-9)), max(
        1, math.ceil(length(sub(d, a)) / edge - 1e-9)
    )


def fmt(x):
    text = f"{x:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def write_obj(folder, part, grid):
    """Write a part as OBJ. grid(quad) -> (nu, nv); a 1 x 1 grid writes the quad itself, a finer
    grid writes two triangles per cell with shared vertices inside each quad."""
    lines = [f"# {part.comment}", "# written by scripts/make-floor.py; lengths in metres", f"o {part.name}"]
    faces = []
    count = 0
    triangles = 0
    for quad in part.quads:
        nu, nv = grid(quad)
        a, b, c, d = quad
        if nu == 1 and nv == 1:
            for p in quad:
                lines.append("v " + " ".join(fmt(x) for x in p))
            faces.append(f"f {count + 1} {count + 2} {count + 3} {count + 4}")
            count += 4
            triangles += 2
            continue
        base = count + 1
        for j in range(nv + 1):
            left = lerp(a, d, j / nv)
            right = lerp(b, c, j / nv)
            for i in range(nu + 1):
                lines.append("v " + " ".join(fmt(x) for x in lerp(left, right, i / nu)))
        count += (nu + 1) * (nv + 1)
        for j in range(nv):
            for i in range(nu):
                v00 = base + j * (nu + 1) + i
                v10 = v00 + 1
                v01 = v00 + nu + 1
                v11 = v01 + 1
                faces.append(f"f {v00} {v10} {v11}")
                faces.append(f"f {v00} {v11} {v01}")
                triangles += 2
    lines.extend(faces)
    write_atomic(os.path.join(folder, part.name + ".obj"), "\n".join(lines) + "\n")
    return triangles


def write_atomic(path, text):
    folder = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-")
    try:
        os.chmod(tmp, 0o666 & ~UMASK)
        with os.fdopen(fd, "w", newline="\n") as out:
            out.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def count_triangles(parts, grid):
    return sum(2 * grid(q)[0] * grid(q)[1] for p in parts for q in p.quads)


def edge_for_target(parts, target):
    """The largest edge length whose grids give at least target triangles (bisection)."""
    lo, hi = 1e-4, 1e3
    if count_triangles(parts, lambda q: cells(q, lo)) < target:
        raise ValueError(f"--target-triangles {target} needs cells below 0.1 mm")
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        if count_triangles(parts, lambda q: cells(q, mid)) >= target:
            lo = mid
        else:
            hi = mid
    return lo


def floor_scene(args):
    """The grid of rooms. Room (i, j) spans x in [t + i (W + t), t + i (W + t) + W] and z alike;
    walls of thickness t run along x at z = j (D + t) (full length) and along z at x = i (W + t)
    between them, so the z-walls' ends touch the x-walls' sides face to face."""
    w, d, h, t = args.room_width, args.room_depth, args.height, args.wall
    door_w, door_h = args.door_width, args.door_height
    nx, ny = args.rooms_x, args.rooms_y
    size_x = nx * (w + t) + t
    size_z = ny * (d + t) + t

    floor = Part("floor", "one floor quad under every wall, facing up")
    floor.quad((0, 0, 0), (0, 0, size_z), (size_x, 0, size_z), (size_x, 0, 0))
    ceiling = Part("ceiling", "one ceiling quad over every wall, facing down")
    ceiling.quad((0, h, 0), (size_x, h, 0), (size_x, h, size_z), (0, h, size_z))

    walls = Part("walls", "thick walls, closed boxes standing on the floor, doorways with lintels")

    def wall_along(axis, at, start, end, doors):
        """Boxes of a wall along axis ('x' or 'z') at the other coordinate at..at+t from start
        to end, with door openings centred at doors (each door_w wide, door_h high)."""

        def box(a0, a1, y0, y1):
            if axis == "x":
                walls.box((a0, y0, at), (a1, y1, at + t))
            else:
                walls.box((at, y0, a0), (at + t, y1, a1))

        cursor = start
        for centre in doors:
            box(cursor, centre - door_w / 2, 0, h)
            box(centre - door_w / 2, centre + door_w / 2, door_h, h)
            cursor = centre + door_w / 2
        box(cursor, end, 0, h)

    for j in range(ny + 1):
        doors = []
        if 0 < j < ny:
            doors = [t + i * (w + t) + w / 2 for i in range(nx)]
        wall_along("x", j * (d + t), 0, size_x, doors)
    for i in range(nx + 1):
        for j in range(ny):
            z0 = t + j * (d + t)
            doors = [z0 + d / 2] if 0 < i < nx else []
            wall_along("z", i * (w + t), z0, z0 + d, doors)

    desks = Part("desks", "a desk in each room: a top on four legs, standing on the floor")
    lamps = Part("lamps", "ceiling lamps 1 cm below the ceiling, facing down")
    lit = []
    top_w, top_d, top_t, top_h, leg = 1.4, 0.7, 0.04, 0.74, 0.05
    lamp = args.lamp_size
    for j in range(ny):
        for i in range(nx):
            x0 = t + i * (w + t)
            z0 = t + j * (d + t)
            # Desk centred across the room, a third of the way in from the room's -z wall.
            cx, cz = x0 + w / 2, z0 + d / 3
            dx0, dx1 = cx - top_w / 2, cx + top_w / 2
            dz0, dz1 = cz - top_d / 2, cz + top_d / 2
            desks.box((dx0, top_h - top_t, dz0), (dx1, top_h, dz1))
            for lx, lz in ((dx0, dz0), (dx1 - leg, dz0), (dx0, dz1 - leg), (dx1 - leg, dz1 - leg)):
                desks.box((lx, 0, lz), (lx + leg, top_h - top_t, lz + leg))
            index = j * nx + i
            if is_lit(args, index):
                lit.append(index)
                y = h - 0.01
                lx0, lx1 = x0 + w / 2 - lamp / 2, x0 + w / 2 + lamp / 2
                lz0, lz1 = z0 + d / 2 - lamp / 2, z0 + d / 2 + lamp / 2
                lamps.quad((lx0, y, lz0), (lx1, y, lz0), (lx1, y, lz1), (lx0, y, lz1))

    # Camera in room (0, 0) at its corner nearest the origin, at eye height, looking across the
    # room towards the far corner of the floor, so the doorways show the neighbouring rooms.
    eye = (t + 0.3, 1.6, t + 0.3)
    target = (size_x - t - 0.5, 1.0, size_z - t - 0.5)
    if args.camera == "doorway":
        # From room (0, 0) along x through the doorways of the z-walls.
        eye = (t + 0.3, 1.5, t + d / 2)
        target = (size_x, 1.2, t + d / 2)
    camera = {
        "position": list(eye),
        "look_at": list(target),
        "up": [0, 1, 0],
        "fov_y": args.fov,
        "width": args.width,
        "height": args.height_px,
    }
    materials = {
        "floor": {"type": "diffuse", "reflectance": [0.45, 0.4, 0.35]},
        "ceiling": {"type": "diffuse", "reflectance": 0.8},
        "wall": {"type": "diffuse", "reflectance": [0.75, 0.73, 0.7]},
        "desk": {"type": "diffuse", "reflectance": [0.55, 0.4, 0.25]},
        "lamp": {"type": "diffuse", "reflectance": 0.8, "emission": args.lamp_radiance},
    }
    objects = [(floor, "floor"), (ceiling, "ceiling"), (walls, "wall"), (desks, "desk")]
    if lamps.quads:
        objects.append((lamps, "lamp"))
    info = f"{nx} x {ny} rooms, lamps in rooms {lit} (index j * rooms_x + i)"
    return camera, materials, objects, info


def is_lit(args, index):
    if args.lamps is not None:
        return index in args.lamps
    return index % args.lamp_every == 0


def two_rooms_scene(args):
    """Issue 10's scene: floor, ceiling, back, left and right walls as single quads facing in
    (Cornell-box style, open at z = 0), a thin divider box from floor to ceiling and from the
    back wall to the opening, a lamp in the left room (x < 0) only."""
    half, d, h, t = 2.0, 3.0, 2.5, 0.04
    floor = Part("floor", "the shared floor, one quad facing up")
    floor.quad((-half, 0, 0), (-half, 0, d), (half, 0, d), (half, 0, 0))
    ceiling = Part("ceiling", "the shared ceiling, one quad facing down")
    ceiling.quad((-half, h, 0), (half, h, 0), (half, h, d), (-half, h, d))
    back = Part("back", "the shared back wall, one quad facing the rooms")
    back.quad((-half, 0, d), (-half, h, d), (half, h, d), (half, 0, d))
    sides = Part("sides", "left and right walls facing in")
    sides.quad((-half, 0, 0), (-half, h, 0), (-half, h, d), (-half, 0, d))
    sides.quad((half, 0, 0), (half, 0, d), (half, h, d), (half, h, 0))
    divider = Part("divider", "thin wall standing on the floor, under the ceiling, against the back wall")
    divider.box((-t / 2, 0, 0), (t / 2, h, d))
    lamps = Part("lamps", "one lamp 1 cm below the ceiling in the left room, facing down")
    y, lx, lz, s = h - 0.01, -half / 2, d / 2, 0.5
    lamps.quad((lx - s / 2, y, lz - s / 2), (lx + s / 2, y, lz - s / 2), (lx + s / 2, y, lz + s / 2),
               (lx - s / 2, y, lz + s / 2))
    fov = 50.0
    # Near enough that the opening (4 m wide, 2.5 m high) fills most of the view.
    camera = {"position": [0, h / 2, -3.2], "look_at": [0, h / 2, d / 2], "up": [0, 1, 0],
              "fov_y": fov, "width": args.width, "height": args.height_px}
    materials = {
        "white": {"type": "diffuse", "reflectance": 0.75},
        "lamp": {"type": "diffuse", "reflectance": 0.8, "emission": args.lamp_radiance},
    }
    objects = [(floor, "white"), (ceiling, "white"), (back, "white"), (sides, "white"),
               (divider, "white"), (lamps, "lamp")]
    return camera, materials, objects, "two rooms split by a 4 cm divider, lamp in the left room"


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    p.add_argument("folder", help="output folder (created; existing files of the same names are replaced)")
    p.add_argument("--two-rooms", action="store_true", help="write issue 10's two-room scene instead")
    p.add_argument("--rooms-x", type=int, default=3, help="rooms along x (default 3)")
    p.add_argument("--rooms-y", type=int, default=2, help="rooms along z (default 2)")
    p.add_argument("--room-width", type=float, default=4.0, help="room inner size along x, m (4)")
    p.add_argument("--room-depth", type=float, default=3.5, help="room inner size along z, m (3.5)")
    p.add_argument("--height", type=float, default=2.7, help="floor to ceiling, m (2.7)")
    p.add_argument("--wall", type=float, default=0.15, help="wall thickness, m (0.15)")
    p.add_argument("--door-width", type=float, default=0.9, help="doorway width, m (0.9)")
    p.add_argument("--door-height", type=float, default=2.1, help="doorway height, m (2.1)")
    p.add_argument("--lamp-every", type=int, default=2,
                   help="a lamp in rooms whose index j*rooms_x+i is a multiple of this (default 2)")
    p.add_argument("--lamps", type=lambda s: [int(x) for x in s.split(",") if x != ""],
                   help="comma-separated room indices with a lamp (overrides --lamp-every)")
    p.add_argument("--lamp-size", type=float, default=0.6, help="lamp quad edge, m (0.6)")
    p.add_argument("--lamp-radiance", type=float, default=15.0, help="lamp emitted radiance (15)")
    p.add_argument("--camera", choices=("corner", "doorway"), default="corner",
                   help="corner: room (0,0)'s corner looking across the floor; doorway: along x")
    p.add_argument("--fov", type=float, default=70.0, help="vertical field of view, degrees (70)")
    p.add_argument("--width", type=int, default=256, help="image width (256)")
    p.add_argument("--height-px", type=int, default=192, help="image height (192)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--tessellate", type=int, metavar="N", help="cut every face into N x N cells")
    g.add_argument("--target-triangles", type=int, metavar="T",
                   help="cut faces into cells of one size so the total is at least T triangles")
    args = p.parse_args(argv)
    for name in ("rooms_x", "rooms_y", "lamp_every", "width", "height_px"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be at least 1")
    for name in ("room_width", "room_depth", "height", "wall", "door_width", "door_height",
                 "lamp_size"):
        if not getattr(args, name) > 0:
            p.error(f"--{name.replace('_', '-')} must be positive")
    if args.door_width >= min(args.room_width, args.room_depth):
        p.error("--door-width must be less than the room's width and depth")
    if args.door_height >= args.height:
        p.error("--door-height must be less than --height")
    if args.lamp_radiance < 0:
        p.error("--lamp-radiance must not be negative")
    if not 0 < args.fov < 180:
        p.error("--fov must be in (0, 180)")
    if args.tessellate is not None and args.tessellate < 1:
        p.error("--tessellate must be at least 1")
    if args.target_triangles is not None and args.target_triangles < 1:
        p.error("--target-triangles must be at least 1")
    if args.two_rooms and args.height_px == 192:
        args.height_px = 160
    return args


def main(argv):
    args = parse(argv)
    camera, materials, objects, info = (two_rooms_scene if args.two_rooms else floor_scene)(args)
    parts = [part for part, _ in objects]
    if args.tessellate is not None:
        n = args.tessellate
        grid = lambda q: (n, n)
    elif args.target_triangles is not None:
        edge = edge_for_target(parts, args.target_triangles)
        grid = lambda q: cells(q, edge)
    else:
        grid = lambda q: (1, 1)
    os.makedirs(args.folder, exist_ok=True)
    total = 0
    for part in parts:
        total += write_obj(args.folder, part, grid)
    scene = {
        "camera": camera,
        "materials": materials,
        "objects": [{"mesh": part.name + ".obj", "material": mat} for part, mat in objects],
    }
    write_atomic(os.path.join(args.folder, "scene.json"), json.dumps(scene, indent=2) + "\n")
    print(f"{os.path.join(args.folder, 'scene.json')}: {info}; {total} triangles")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
