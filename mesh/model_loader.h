#pragma once
// Turns object-space model polygons (OBJ, PLY, OFF, glTF) into the scene's world-space triangle
// meshes: resolves MTL materials (shared per MTL file, renamed where names clash),
// fan-triangulates, drops degenerate faces with a warning, applies the object's transform and keeps
// front faces front.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "mesh/gltf_reader.h"
#include "mesh/model_reader.h"
#include "mesh/scene.h"

namespace radbake::mesh {

class ModelLoader {
public:
    /// Adds materials, meshes and warnings to `scene`, which must outlive the loader.
    explicit ModelLoader(Scene& scene);
    ~ModelLoader();
    ModelLoader(const ModelLoader&) = delete;
    ModelLoader& operator=(const ModelLoader&) = delete;

    /// Adds a scene-file material under its own name; returns its index in Scene::materials.
    std::uint32_t add_named_material(Material material);
    std::optional<std::uint32_t> find_named_material(const std::string& name) const;
    /// The named materials, sorted and comma-separated, for messages ("none defined" if none).
    std::string named_material_list() const;

    /// Appends `model` as one TriangleMesh called `name`. With `material` every face uses it
    /// (the model's MTL files are not read); otherwise faces use their MTL materials, and the
    /// default grey 0.8 where the model gives none. Texture coordinates are kept when a face's
    /// material is textured. Throws InputError for a missing MTL file, an unknown usemtl name,
    /// bad MTL values or texture files, a vertex the transform makes non-finite, or a face of a
    /// textured material without texture coordinates ("file:line: ...").
    void add_model(const PolygonModel& model, const std::string& name,
                   const Eigen::Affine3d& world_from_object, std::optional<std::uint32_t> material);

    /// Appends each mesh instance of `model` as one TriangleMesh named "<name>: <node name>",
    /// placed by world_from_object * model_from_mesh. With `material` every face uses it;
    /// otherwise faces use the model's glTF materials (added on first use, once per file,
    /// renamed where a name is taken) and the default grey where a primitive has none. Adds
    /// the model's warnings to the scene and keeps its camera if no earlier model had one.
    void add_gltf(const GltfModel& model, const std::string& name,
                  const Eigen::Affine3d& world_from_object, std::optional<std::uint32_t> material);

    /// Reads `path` by extension (read_gltf for .gltf/.glb, read_model otherwise) and adds it.
    void add_model_file(const std::filesystem::path& path, const std::string& name,
                        const Eigen::Affine3d& world_from_object,
                        std::optional<std::uint32_t> material);

    /// The camera of the first glTF model added that has one, in world space.
    std::optional<GltfCamera> first_model_camera() const;

    /// The scene's textures: every texture file (scene-file or MTL) is read once.
    TextureCache& textures();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace radbake::mesh
