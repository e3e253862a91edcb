"""Exports the Cornell box from its OBJs to glTF binary with Blender, as a DCC tool would.

Run headless (Blender 3.4, the Debian package `blender`, not in the default set-up):
    blender -b --factory-startup --python scripts/blender-export-cornell.py -- OUT.glb
It imports data/cornell-box/*.obj in scene.json's order with their MTL materials (Blender's own
OBJ importer: Kd -> base colour, Ke -> emission), adds the camera of scene.json, and writes
OUT.glb with Blender's glTF exporter (+Y up, so glTF coordinates are radbake's). The result is
a third-party check of mesh/gltf_reader.cpp; data/cornell-box/cornell-box.gltf is made by
scripts/export-gltf.py instead, which needs no Blender and keeps radbake's triangle order.
"""
import json
import math
import os
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
box = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "cornell-box")
scene = json.load(open(os.path.join(box, "scene.json")))

bpy.ops.wm.read_factory_settings(use_empty=True)
for obj in scene["objects"]:
    # OBJ is +Y up, -Z forward; Blender is +Z up: the importer turns it, the exporter turns back.
    bpy.ops.wm.obj_import(filepath=os.path.join(box, obj["mesh"]), forward_axis="NEGATIVE_Z",
                          up_axis="Y")

c = scene["camera"]
camera = bpy.data.cameras.new("camera")
camera.sensor_fit = "VERTICAL"
camera.angle_y = math.radians(c["fov_y"])
node = bpy.data.objects.new("camera", camera)
bpy.context.scene.collection.objects.link(node)
# radbake (x, y, z) is Blender (x, -z, y). The camera sits at (278, 273, -800) looking along +z
# with +y up: Blender's camera looks down its -Z with +Y up, so turn it 90 degrees about X
# (now looking along +Y) and 180 degrees about Z (looking along -Y, radbake's +z).
p = c["position"]
node.location = (p[0], -p[2], p[1])
node.rotation_euler = (math.pi / 2, 0.0, math.pi)
render = bpy.context.scene.render
render.resolution_x, render.resolution_y = c.get("width", 256), c.get("height", 256)

bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", export_cameras=True,
                          export_yup=True, export_apply=False)
