#pragma once
// baked.glb: the bake as a glTF 2.0 binary for engines and DCC tools (Blender, three.js), with the
// baked lighting as vertex colours shown unlit. tinygltf stays in gltf_writer.cpp. What each
// attribute and extra means: docs/bake-format.md ("baked.glb").
#include <filesystem>

#include "radiosity/bake.h"
#include "radiosity/lightmap.h"

namespace radbake::radiosity {

/// Writes `file` atomically: one mesh of the bake's patches, one primitive per material, with
/// per shading vertex POSITION (scene units), NORMAL (unit, area-weighted mean of its patches'
/// normals), COLOR_0 (front radiance, linear Rec.709 W sr^-1 m^-2, clamped to [0, 1]) and
/// _RADIANCE (the same, unclamped); materials unlit (KHR_materials_unlit, base colour 1) with the
/// reflectance and emission in their extras; bake.camera, when set, as a perspective camera.
/// With a `lightmap` (made for this bake), each primitive is one material on one lightmap page:
/// its vertices are (shading vertex, chart) pairs with TEXCOORD_1 (the lightmap UV; TEXCOORD_0,
/// which glTF requires before it, is the same accessor, the bake having no material UVs) and the
/// material's base colour texture, on texCoord 1, is the page's PNG, read from lightmap-N.png
/// beside `file` (write_lightmap writes them first); the EXR names and units go to the asset's
/// extras.
/// Throws InputError naming the file when the bake has no patches, the camera is degenerate
/// (look_at at the position, or up along the view) or the file cannot be written.
void write_gltf(const Bake& bake, const std::filesystem::path& file,
                const Lightmap* lightmap = nullptr);

}  // namespace radbake::radiosity
