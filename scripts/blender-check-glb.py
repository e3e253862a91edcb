"""Imports a baked.glb into Blender headless and checks what a technical artist would see.

Run (Blender 3.4, the Debian package `blender`, not in the default set-up):
    blender -b --factory-startup --python-exit-code 1 --python scripts/blender-check-glb.py \
        -- DIR/baked.glb
It reads the file's own JSON chunk for what to expect, imports the file with Blender's glTF
importer, and checks: the mesh objects hold as many triangles as the file's primitives; every
mesh has the colour attribute of COLOR_0 ("Col"), whose mean over the face corners matches the
file's linear COLOR_0 (within 0.01); the materials are the file's; and a camera exists with the
file's vertical field of view, position and view direction (glTF +Y up becomes Blender +Z up:
(x, y, z) -> (x, -z, y)). A lightmapped file (`radbake bake --lightmap`, TEXCOORD_1) is also
checked for two UV sets per mesh, the second's mean (u, 1 - v) matching the file's TEXCOORD_1,
and for each embedded lightmap image: present in Blender at the PNG's size and used by an Image
Texture node that reads the second UV set. Prints one line per check and exits 1 when one fails.
"""
import json
import math
import struct
import sys

import bpy
import numpy

# Blender 3.4's glTF importer smooths normals with numpy.bool, an alias numpy 1.24 removed (Debian
# 12 has 1.24.2): without it the import of any file with NORMAL fails with AttributeError.
if "bool" not in numpy.__dict__:
    numpy.bool = bool

path = sys.argv[sys.argv.index("--") + 1]
failures = []


def check(ok, what):
    print(("ok:   " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


def read_glb(path):
    """The JSON document and the BIN chunk of a glTF binary."""
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or length != len(data):
        raise SystemExit(f"{path}: not a glTF 2.0 binary")
    offset, doc, binary = 12, None, b""
    while offset < len(data):
        chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
        chunk = data[offset + 8:offset + 8 + chunk_length]
        if chunk_type == 0x4E4F534A:
            doc = json.loads(chunk.decode("utf-8"))
        elif chunk_type == 0x004E4942:
            binary = chunk
        offset += 8 + chunk_length
    return doc, binary


def accessor_floats(doc, binary, index):
    a = doc["accessors"][index]
    view = doc["bufferViews"][a["bufferView"]]
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    n = a["count"] * {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[a["type"]]
    fmt = "<%d%s" % (n, "f" if a["componentType"] == 5126 else "I")
    return struct.unpack_from(fmt, binary, start)


def rotate(q, v):
    """v rotated by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    t = (2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0]))
    return (v[0] + w * t[0] + y * t[2] - z * t[1],
            v[1] + w * t[1] + z * t[0] - x * t[2],
            v[2] + w * t[2] + x * t[1] - y * t[0])


def to_blender(v):
    return (v[0], -v[2], v[1])


doc, binary = read_glb(path)
triangles = 0
colour_sum, corners = [0.0, 0.0, 0.0], 0
for mesh in doc["meshes"]:
    for prim in mesh["primitives"]:
        index = accessor_floats(doc, binary, prim["indices"])
        triangles += len(index) // 3
        if "COLOR_0" not in prim["attributes"]:
            continue
        colours = accessor_floats(doc, binary, prim["attributes"]["COLOR_0"])
        for i in index:
            for c in range(3):
                colour_sum[c] += colours[3 * i + c]
        corners += len(index)
check(corners == 3 * triangles, "every primitive of the file has COLOR_0")
expected_colour = [s / max(corners, 1) for s in colour_sum]

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
objects = bpy.context.scene.objects
meshes = [o for o in objects if o.type == "MESH"]
cameras = [o for o in objects if o.type == "CAMERA"]

check(len(meshes) == len(doc["meshes"]), f"{len(meshes)} mesh object(s), file has "
      f"{len(doc['meshes'])}")
blender_triangles = sum(len(o.data.polygons) for o in meshes)
all_triangles = all(len(p.vertices) == 3 for o in meshes for p in o.data.polygons)
check(blender_triangles == triangles and all_triangles,
      f"{blender_triangles} triangles in Blender, file has {triangles}")

sums, count, with_colours = [0.0, 0.0, 0.0], 0, 0
for o in meshes:
    attribute = o.data.color_attributes.get("Col")
    if attribute is None:
        continue
    with_colours += 1
    values = [0.0] * (4 * len(attribute.data))
    attribute.data.foreach_get("color", values)  # linear, whatever the storage
    for c in range(3):
        sums[c] += sum(values[c::4])
    count += len(attribute.data)
check(with_colours == len(meshes) and count == 3 * triangles,
      f"COLOR_0 imported as attribute 'Col' on {with_colours} of {len(meshes)} mesh(es), "
      f"{count} corners")
mean = [s / max(count, 1) for s in sums]
check(all(abs(m - e) <= 0.01 for m, e in zip(mean, expected_colour)),
      "mean colour over corners: Blender (%.4f, %.4f, %.4f), file (%.4f, %.4f, %.4f)"
      % (*mean, *expected_colour))

names = sorted(m.get("name", "") for m in doc.get("materials", []))
imported = sorted({s.material.name for o in meshes for s in o.material_slots if s.material})
check(imported == names, f"materials {imported}")

node = next((n for n in doc.get("nodes", []) if "camera" in n), None)
check(node is not None and len(cameras) == 1, f"{len(cameras)} camera(s) imported")
if node is not None and len(cameras) == 1:
    camera = cameras[0]
    yfov = doc["cameras"][node["camera"]]["perspective"]["yfov"]
    check(camera.data.sensor_fit == "VERTICAL" and abs(camera.data.angle_y - yfov) < 1e-5,
          "vertical field of view %.4f degrees (file %.4f)"
          % (math.degrees(camera.data.angle_y), math.degrees(yfov)))
    location = camera.matrix_world.translation
    expected = to_blender(node["translation"])
    scale = 1 + max(abs(v) for v in expected)
    check(all(abs(location[k] - expected[k]) < 1e-4 * scale for k in range(3)),
          "camera at (%.2f, %.2f, %.2f), expected (%.2f, %.2f, %.2f)" % (*location, *expected))
    world = camera.matrix_world.to_3x3().normalized()
    look = [-world[k][2] for k in range(3)]  # Blender's camera looks down its local -Z
    want = to_blender(rotate(node["rotation"], (0.0, 0.0, -1.0)))
    check(sum(a * b for a, b in zip(look, want)) > 1 - 1e-6,
          "view direction (%.4f, %.4f, %.4f), expected (%.4f, %.4f, %.4f)" % (*look, *want))

# Lightmaps: TEXCOORD_1 as the second UV set, the images and the texture nodes reading it.
uv1_sum, uv1_count = [0.0, 0.0], 0
for mesh in doc["meshes"]:
    for prim in mesh["primitives"]:
        if "TEXCOORD_1" not in prim["attributes"]:
            continue
        uv = accessor_floats(doc, binary, prim["attributes"]["TEXCOORD_1"])
        for i in accessor_floats(doc, binary, prim["indices"]):
            uv1_sum[0] += uv[2 * i]
            uv1_sum[1] += 1 - uv[2 * i + 1]  # Blender's v grows upward
            uv1_count += 1
if uv1_count:
    layers = [len(o.data.uv_layers) for o in meshes]
    check(all(n >= 2 for n in layers), f"UV sets per mesh {layers} (TEXCOORD_0 and _1)")
    got, got_count = [0.0, 0.0], 0
    for o in meshes:
        if len(o.data.uv_layers) < 2:
            continue
        data = o.data.uv_layers[1].data
        values = [0.0] * (2 * len(data))
        data.foreach_get("uv", values)
        got[0] += sum(values[0::2])
        got[1] += sum(values[1::2])
        got_count += len(data)
    want = [v / uv1_count for v in uv1_sum]
    have = [v / max(got_count, 1) for v in got]
    check(got_count == uv1_count and all(abs(a - b) < 1e-4 for a, b in zip(have, want)),
          "second UV set: mean (%.5f, %.5f) over %d corners, file (%.5f, %.5f) over %d"
          % (*have, got_count, *want, uv1_count))
    for image in doc.get("images", []):
        view = doc["bufferViews"][image["bufferView"]]
        png = binary[view.get("byteOffset", 0):view.get("byteOffset", 0) + view["byteLength"]]
        width, height = struct.unpack(">II", png[16:24])  # the IHDR chunk
        found = [i for i in bpy.data.images if i.name.startswith(image.get("name", "?"))]
        check(len(found) == 1 and tuple(found[0].size) == (width, height),
              f"image {image.get('name')}: {[tuple(i.size) for i in found]} in Blender, "
              f"PNG {width} x {height}")
        users = []
        for material in bpy.data.materials:
            if not material.node_tree or found == []:
                continue
            for node in material.node_tree.nodes:
                if node.type == "TEX_IMAGE" and node.image == found[0]:
                    link = node.inputs["Vector"].links
                    uv_node = link[0].from_node if link else None
                    users.append(getattr(uv_node, "uv_map", ""))
        second = {o.data.uv_layers[1].name for o in meshes if len(o.data.uv_layers) > 1}
        check(users and all(u in second for u in users),
              f"image {image.get('name')} read through UV maps {users} (second set {second})")

if failures:
    print(f"blender-check-glb: {len(failures)} check(s) failed for {path}")
    sys.exit(1)
print(f"blender-check-glb: {path} passes")
