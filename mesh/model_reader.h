#pragma once
// Model files (OBJ, PLY, OFF; glTF has its own reader, mesh/gltf_reader.h) read into one
// object-space polygon record, before materials are resolved, faces triangulated and transforms
// applied (that is load_scene's job).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mesh/math.h"

namespace radbake::mesh {

/// Polygons as the file gives them: vertex indices are 0-based and checked to be in range, every
/// face has at least three corners, coordinates are finite.
struct PolygonModel {
    std::filesystem::path path;
    std::vector<Point3> positions;
    std::vector<std::vector<std::uint32_t>> faces;
    std::vector<int> face_line;  ///< source line of each face (0 where the format has none)
    /// Texture coordinates (OBJ `vt` u v, v = 0 at the image's bottom row) and, per face, one
    /// index into them per corner, or an empty list for a face without them.
    std::vector<Vec2> texcoords;
    std::vector<std::vector<std::uint32_t>> face_texcoords;
    /// Material slot per face, index into material_names; slot names come from OBJ `usemtl`, the
    /// empty name means "no material given" (the default grey).
    std::vector<std::uint32_t> face_slot;
    std::vector<std::string> material_names;
    std::vector<int> material_line;  ///< line of the first `usemtl` of each slot
    /// MTL files named by `mtllib`, resolved relative to the model's folder, in file order.
    std::vector<std::filesystem::path> material_libraries;
    std::vector<int> material_library_line;
};

/// Reads a model by extension (.obj, .ply, .off, case-insensitive).
/// Throws InputError naming the file (and line where the format has lines) on bad input.
PolygonModel read_model(const std::filesystem::path& path);

/// Extension of `path` in lower case, with its dot (".obj").
std::string lower_extension(const std::filesystem::path& path);

/// True for ".gltf" and ".glb", read by read_gltf (mesh/gltf_reader.h) rather than read_model.
bool is_gltf_extension(const std::string& lower_ext);
/// True for every model file radbake reads: .obj, .ply, .off, .gltf, .glb.
bool is_model_extension(const std::string& lower_ext);
/// The model extensions for messages: ".obj, .ply, .off, .gltf or .glb".
inline constexpr const char* k_model_extensions = ".obj, .ply, .off, .gltf or .glb";

}  // namespace radbake::mesh
