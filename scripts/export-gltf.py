#!/usr/bin/env python3
"""Writes a radbake scene file of OBJ meshes as glTF 2.0 (.gltf + .bin), standard library only.

Usage: scripts/export-gltf.py SCENE.json OUT.gltf
Made for data/cornell-box (cornell-box.gltf is its output): every object is {"mesh": X.obj,
"material": NAME} without a transform, every material diffuse (with optional emission). One glTF
node and mesh per object, in the scene's order; the OBJ's vertices in file order and its polygons
fan-triangulated (v0, vk, vk+1) as radbake does, so that radbake loads the same triangles.
Diffuse reflectance becomes baseColorFactor (metallic 0, roughness 1); emission radiance above 1
becomes emissiveFactor scaled to a maximum of 1 times KHR_materials_emissive_strength. The camera
becomes a perspective camera on a node whose -Z axis looks at look_at with +Y up.
"""
import json
import math
import os
import struct
import sys


def read_obj(path):
    """Positions and polygons (0-based) of an OBJ file; only v and f lines matter here."""
    positions, faces = [], []
    with open(path) as f:
        for line in f:
            tokens = line.split()
            if not tokens:
                continue
            if tokens[0] == "v":
                positions.append(tuple(float(t) for t in tokens[1:4]))
            elif tokens[0] == "f":
                face = []
                for t in tokens[1:]:
                    i = int(t.split("/")[0])
                    face.append(i - 1 if i > 0 else len(positions) + i)
                faces.append(face)
    return positions, faces


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalize(a):
    n = math.sqrt(sum(x * x for x in a))
    return [x / n for x in a]


def quaternion_from_columns(x, y, z):
    """Unit quaternion (x, y, z, w) of the rotation whose matrix has columns x, y, z."""
    m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
    t = m[0][0] + m[1][1] + m[2][2]
    if t > 0:
        s = math.sqrt(t + 1) * 2
        q = [(m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, s / 4]
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1 + m[0][0] - m[1][1] - m[2][2]) * 2
        q = [s / 4, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s]
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1 + m[1][1] - m[0][0] - m[2][2]) * 2
        q = [(m[0][1] + m[1][0]) / s, s / 4, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s]
    else:
        s = math.sqrt(1 + m[2][2] - m[0][0] - m[1][1]) * 2
        q = [(m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, s / 4, (m[1][0] - m[0][1]) / s]
    return [v + 0.0 for v in q]  # no -0.0 in the file


def camera_node(camera):
    """A node placing a glTF camera (looking down -Z, +Y up) as radbake's camera record says."""
    forward = normalize(sub(camera["look_at"], camera["position"]))
    right = normalize(cross(forward, camera.get("up", [0, 1, 0])))
    up = cross(right, forward)
    return {
        "name": "camera",
        "camera": 0,
        "translation": [float(v) for v in camera["position"]],
        "rotation": quaternion_from_columns(right, up, [-v for v in forward]),
    }


def material(name, m):
    if m.get("type") != "diffuse":
        sys.exit(f"export-gltf: material {name}: only diffuse materials are exported")
    rho = m["reflectance"] if isinstance(m["reflectance"], list) else [m["reflectance"]] * 3
    out = {
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [float(v) for v in rho] + [1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": 1.0,
        },
    }
    emission = m.get("emission")
    if emission is not None:
        emission = emission if isinstance(emission, list) else [emission] * 3
        strength = max(emission)
        if strength > 1:
            out["emissiveFactor"] = [1.0 if v == strength else v / strength for v in emission]
            out["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}
        else:
            out["emissiveFactor"] = [float(v) for v in emission]
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: export-gltf.py SCENE.json OUT.gltf")
    scene_path, out_path = sys.argv[1], sys.argv[2]
    scene = json.load(open(scene_path))
    base = os.path.dirname(scene_path)
    names = list(scene["materials"].keys())
    gltf = {
        "asset": {"version": "2.0", "generator": "radbake scripts/export-gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": []}],
        "nodes": [],
        "meshes": [],
        "materials": [material(n, scene["materials"][n]) for n in names],
        "accessors": [],
        "bufferViews": [],
        "buffers": [],
    }
    if any("extensions" in m for m in gltf["materials"]):
        gltf["extensionsUsed"] = ["KHR_materials_emissive_strength"]
    blob = bytearray()

    def add_view(data, target):
        while len(blob) % 4:
            blob.append(0)
        gltf["bufferViews"].append(
            {"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(data)
        return len(gltf["bufferViews"]) - 1

    for obj in scene["objects"]:
        if set(obj) != {"mesh", "material"} or not obj["mesh"].endswith(".obj"):
            sys.exit(f"export-gltf: {obj}: only {{mesh: X.obj, material: NAME}} objects")
        positions, faces = read_obj(os.path.join(base, obj["mesh"]))
        triangles = [(f[0], f[k], f[k + 1]) for f in faces for k in range(1, len(f) - 1)]
        flat = [c for p in positions for c in p]
        pos_view = add_view(struct.pack(f"<{len(flat)}f", *flat), 34962)
        # min and max (required for POSITION) of the float32 values actually stored.
        stored = struct.unpack(f"<{len(flat)}f", struct.pack(f"<{len(flat)}f", *flat))
        gltf["accessors"].append({
            "bufferView": pos_view, "componentType": 5126, "count": len(positions),
            "type": "VEC3",
            "min": [min(stored[a::3]) for a in range(3)],
            "max": [max(stored[a::3]) for a in range(3)],
        })
        indices = [i for t in triangles for i in t]
        idx_view = add_view(struct.pack(f"<{len(indices)}H", *indices), 34963)
        gltf["accessors"].append(
            {"bufferView": idx_view, "componentType": 5123, "count": len(indices), "type": "SCALAR"})
        name = os.path.splitext(obj["mesh"])[0]
        gltf["meshes"].append({"name": name, "primitives": [{
            "attributes": {"POSITION": len(gltf["accessors"]) - 2},
            "indices": len(gltf["accessors"]) - 1,
            "material": names.index(obj["material"]),
            "mode": 4,
        }]})
        gltf["nodes"].append({"name": name, "mesh": len(gltf["meshes"]) - 1})
        gltf["scenes"][0]["nodes"].append(len(gltf["nodes"]) - 1)

    if "camera" in scene:
        c = scene["camera"]
        gltf["cameras"] = [{"type": "perspective", "perspective": {
            "yfov": math.radians(c["fov_y"]),
            "aspectRatio": c.get("width", 256) / c.get("height", 256),
            "znear": 1.0,
        }}]
        gltf["nodes"].append(camera_node(c))
        gltf["scenes"][0]["nodes"].append(len(gltf["nodes"]) - 1)

    bin_name = os.path.splitext(os.path.basename(out_path))[0] + ".bin"
    gltf["buffers"].append({"uri": bin_name, "byteLength": len(blob)})
    with open(os.path.join(os.path.dirname(out_path), bin_name), "wb") as f:
        f.write(blob)
    with open(out_path, "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
