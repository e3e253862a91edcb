#pragma once
// Scene loading: a scene file (.json, docs/scene-format.md) or a single model (.obj with its MTL,
// .ply, .off, .gltf, .glb) becomes a frozen world-space mesh::Scene.
#include <filesystem>
#include <optional>

#include "mesh/scene.h"

namespace radbake::mesh {

struct LoadOptions {
    /// Replace the camera's image size (pixels) from the file, or the default of a model file.
    std::optional<int> width;
    std::optional<int> height;
};

/// Loads `path` by its extension: `.json` is a scene file; `.obj`, `.ply`, `.off` load one model
/// with its MTL materials (grey diffuse 0.8 without one), `.gltf`, `.glb` one glTF model with its
/// materials mapped (docs/scene-format.md). The camera is the scene file's; else the first
/// perspective camera of a glTF model (its aspect ratio sets the width); else one on the +z side
/// looking along -z that sees the whole bounding sphere (fov_y 40 degrees).
/// Returns triangulated world-space meshes (one per mesh object; polygons fan-triangulated with
/// their winding kept), spheres, materials and camera. Degenerate faces are dropped and a scene
/// without an emitter loads with a line in Scene::warnings.
/// Throws radbake::InputError (one line naming the file and line, or the JSON key path) on any
/// bad input: missing file, syntax, unknown key or material, wrong type, non-finite number, index
/// out of range, physically invalid material values.
Scene load_scene(const std::filesystem::path& path, const LoadOptions& options = {});

}  // namespace radbake::mesh
