#pragma once
// glTF 2.0 models (.gltf with its buffers, or .glb) read into object-space polygons per glTF
// mesh, the node instances that place them, radbake materials mapped from glTF's PBR ones and
// the first perspective camera. tinygltf stays in gltf_reader.cpp. The mapping and its limits are
// stated in docs/scene-format.md ("glTF models").
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mesh/model_reader.h"
#include "mesh/scene.h"

namespace radbake::mesh {

/// One glTF mesh, all its primitives, in the mesh's own frame.
struct GltfMesh {
    /// Triangles as three-corner faces, primitives in file order. face_slot indexes
    /// material_names: slot k < GltfModel::materials.size() is glTF material k, the last slot
    /// (named "") holds the faces of primitives without a material.
    PolygonModel polygons;
    /// TEXCOORD_0 and TEXCOORD_1 per vertex of `polygons`; empty unless every primitive of the
    /// mesh has that set. (The Scene has no UVs yet: they are read, checked and kept here.)
    std::vector<Vec2> texcoord0;
    std::vector<Vec2> texcoord1;
};

/// A node that draws a mesh.
struct GltfInstance {
    std::uint32_t mesh = 0;  ///< index into GltfModel::meshes
    /// Product of the node transforms from the scene root.
    Eigen::Affine3d model_from_mesh = Eigen::Affine3d::Identity();
    std::string name;  ///< the node's name, or "nodes[i]" when it has none
};

struct GltfCamera {
    Point3 position = Point3::Zero();
    Point3 look_at = Point3(0, 0, -1);   ///< position + the node's -Z axis
    Vec3 up = Vec3(0, 1, 0);             ///< the node's +Y axis
    float fov_y_degrees = 40.0f;         ///< glTF's yfov, converted from radians
    std::optional<double> aspect_ratio;  ///< width / height, when the file gives it
    std::string source;                  ///< "room.gltf: nodes[2]", for messages
};

struct GltfModel {
    std::filesystem::path path;
    /// glTF materials in file order, mapped to radbake's (docs/scene-format.md); the name is the
    /// glTF name, or "materials[i]" when it has none.
    std::vector<Material> materials;
    std::vector<GltfMesh> meshes;  ///< every glTF mesh, in file order
    /// Nodes of the scene that draw a mesh, in depth-first order (children after their parent,
    /// in the order the file lists them).
    std::vector<GltfInstance> instances;
    /// The first node of that traversal that holds a perspective camera, in the model's frame.
    std::optional<GltfCamera> camera;
    /// One line each, naming the file: what the mapping dropped (material features, textures,
    /// lights, skins, orthographic cameras).
    std::vector<std::string> warnings;
};

/// Reads a .gltf (external or embedded buffers) or .glb file. The scene drawn is the file's
/// `scene`, else scenes[0], else every node that is no other node's child.
/// Throws InputError with one line naming the file and the glTF path of the fault
/// ("room.glb: meshes[2].primitives[0].indices: index 99 out of range (12 vertices)") for a file
/// tinygltf cannot parse, a missing buffer, an accessor out of its buffer or of the wrong type,
/// an index out of range, a non-finite position, a non-triangle primitive, a node hierarchy that
/// is not a forest, values outside glTF's ranges, or a required extension radbake lacks.
GltfModel read_gltf(const std::filesystem::path& path);

}  // namespace radbake::mesh
