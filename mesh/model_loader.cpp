#include "mesh/model_loader.h"

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "mesh/errors.h"
#include "mesh/line_reader.h"
#include "mesh/obj_reader.h"

namespace radbake::mesh {
namespace {

constexpr float k_default_grey = 0.8f;

// All materials of the scene: the scene file's own, then MTL materials as faces use them (shared
// when the same MTL file is used twice, renamed where a name is already taken), then the default
// grey if a model without MTL needs it.
class MaterialTable {
public:
    explicit MaterialTable(std::vector<Material>& materials) : m_materials(materials) {}

    std::uint32_t add_named(Material m) {
        const std::string name = m.name;
        const std::uint32_t index = push(std::move(m));
        m_by_name[name] = index;
        return index;
    }

    std::optional<std::uint32_t> find_named(const std::string& name) const {
        const auto it = m_by_name.find(name);
        if (it == m_by_name.end()) return std::nullopt;
        return it->second;
    }

    std::string named_list() const {
        std::string out;
        for (const auto& [name, index] : m_by_name) out += (out.empty() ? "" : ", ") + name;
        return out.empty() ? "none defined" : out;
    }

    std::uint32_t default_grey() {
        if (!m_default) {
            Material m;
            m.name = unique_name("default", "model default");
            m.type = MaterialType::diffuse;
            m.reflectance = Rgb::Constant(k_default_grey);
            m_default = push(std::move(m));
        }
        return *m_default;
    }

    /// Index of MTL material `name` from `library` (already parsed, `library_key` its canonical
    /// path), or nullopt when the library does not define it.
    std::optional<std::uint32_t> from_mtl(const std::string& library_key,
                                          const std::filesystem::path& library,
                                          const std::vector<MtlMaterial>& parsed,
                                          const std::string& name) {
        const auto key = std::make_pair(library_key, name);
        if (const auto it = m_by_mtl.find(key); it != m_by_mtl.end()) return it->second;
        for (const MtlMaterial& candidate : parsed) {
            if (candidate.material.name != name) continue;
            Material m = candidate.material;
            m.name = unique_name(name, library.filename().string());
            const std::uint32_t index = push(std::move(m));
            m_by_mtl[key] = index;
            return index;
        }
        return std::nullopt;
    }

    /// Index of glTF material `index` of the file whose canonical path is `file_key`, added on
    /// first use (so a file used twice shares its materials).
    std::uint32_t from_gltf(const std::string& file_key, const std::filesystem::path& file,
                            std::size_t index, const Material& material) {
        const auto key = std::make_pair(file_key, index);
        if (const auto it = m_by_gltf.find(key); it != m_by_gltf.end()) return it->second;
        Material m = material;
        m.name = unique_name(material.name, file.filename().string());
        const std::uint32_t scene_index = push(std::move(m));
        m_by_gltf[key] = scene_index;
        return scene_index;
    }

private:
    std::uint32_t push(Material m) {
        m_taken.insert(m.name);
        m_materials.push_back(std::move(m));
        return static_cast<std::uint32_t>(m_materials.size() - 1);
    }

    // `base` if free, else "base (suffix)", else "base (suffix) #k".
    std::string unique_name(const std::string& base, const std::string& suffix) const {
        if (!m_taken.count(base)) return base;
        const std::string with_suffix = base + " (" + suffix + ")";
        if (!m_taken.count(with_suffix)) return with_suffix;
        for (int k = 2;; ++k) {
            const std::string numbered = with_suffix + " #" + std::to_string(k);
            if (!m_taken.count(numbered)) return numbered;
        }
    }

    std::vector<Material>& m_materials;
    std::map<std::string, std::uint32_t> m_by_name;
    std::map<std::pair<std::string, std::string>, std::uint32_t> m_by_mtl;
    std::map<std::pair<std::string, std::size_t>, std::uint32_t> m_by_gltf;
    std::set<std::string> m_taken;
    std::optional<std::uint32_t> m_default;
};

std::string canonical_key(const std::filesystem::path& p) {
    std::error_code ec;
    const auto c = std::filesystem::weakly_canonical(p, ec);
    return ec ? p.lexically_normal().string() : c.string();
}

}  // namespace

struct ModelLoader::Impl {
    explicit Impl(Scene& scene) : m_scene(scene), m_materials(scene.materials) {}

    // See ModelLoader::add_model.
    void add_model(const PolygonModel& model, const std::string& name,
                   const Eigen::Affine3d& world_from_object,
                   std::optional<std::uint32_t> material) {
        // Only slots that faces use are resolved: a trailing `usemtl` names nothing.
        const std::vector<bool> slot_used = used_slots(model);
        std::vector<std::uint32_t> slot_material(model.material_names.size(), 0);
        for (std::size_t s = 0; s < model.material_names.size(); ++s) {
            if (slot_used[s]) slot_material[s] = material ? *material : resolve_slot(model, s);
        }
        add_polygons(model, name, world_from_object, slot_material);
    }

    // See ModelLoader::add_gltf.
    void add_gltf(const GltfModel& model, const std::string& name,
                  const Eigen::Affine3d& world_from_object, std::optional<std::uint32_t> material) {
        m_scene.warnings.insert(m_scene.warnings.end(), model.warnings.begin(),
                                model.warnings.end());
        const std::string key = canonical_key(model.path);
        for (const GltfInstance& instance : model.instances) {
            const GltfMesh& gltf_mesh = model.meshes[instance.mesh];
            PolygonModel with_uv;
            if (!gltf_mesh.texcoord0.empty() && gltf_mesh.polygons.face_texcoords.empty()) {
                // glTF's TEXCOORD_0 puts v = 0 at the image's top row; radbake's v = 0 is the
                // bottom row (OBJ's), so v flips. Corners index positions and coordinates alike.
                with_uv = gltf_mesh.polygons;
                for (const Vec2& uv : gltf_mesh.texcoord0) {
                    with_uv.texcoords.emplace_back(uv.x(), 1.0f - uv.y());
                }
                with_uv.face_texcoords = with_uv.faces;
            }
            const PolygonModel& polygons = with_uv.faces.empty() ? gltf_mesh.polygons : with_uv;
            const std::vector<bool> slot_used = used_slots(polygons);
            std::vector<std::uint32_t> slot_material(polygons.material_names.size(), 0);
            for (std::size_t s = 0; s < slot_material.size(); ++s) {
                if (!slot_used[s]) continue;
                if (material) {
                    slot_material[s] = *material;
                } else if (s < model.materials.size()) {
                    slot_material[s] =
                        m_materials.from_gltf(key, model.path, s, model.materials[s]);
                } else {
                    slot_material[s] = m_materials.default_grey();
                }
            }
            add_polygons(polygons, name + ": " + instance.name,
                         world_from_object * instance.model_from_mesh, slot_material);
        }
        if (model.camera && !m_first_camera) {
            GltfCamera c = *model.camera;
            c.position = (world_from_object * c.position.cast<double>()).cast<float>();
            c.look_at = (world_from_object * c.look_at.cast<double>()).cast<float>();
            c.up = (world_from_object.linear() * c.up.cast<double>()).cast<float>();
            m_first_camera = c;
        }
    }

    static std::vector<bool> used_slots(const PolygonModel& model) {
        std::vector<bool> used(model.material_names.size(), false);
        for (const std::uint32_t slot : model.face_slot) used[slot] = true;
        return used;
    }

    // Triangulates `model`, face f taking material slot_material[face_slot[f]], and appends it.
    void add_polygons(const PolygonModel& model, const std::string& name,
                      const Eigen::Affine3d& world_from_object,
                      const std::vector<std::uint32_t>& slot_material) {
        TriangleMesh mesh;
        mesh.name = name;
        // Fan triangulation (v0, vk, vk+1) keeps the polygon's winding. A face with a repeated
        // corner, or whose triangles all have zero area, is degenerate and dropped as a whole;
        // a zero-area fan triangle of an otherwise valid polygon covers nothing and is left out.
        std::size_t degenerate = 0;
        std::vector<std::array<std::uint32_t, 3>> triangles;
        std::vector<std::uint32_t> triangle_material;
        std::vector<std::array<Vec2, 3>> triangle_uv;
        bool textured = false;
        for (std::size_t f = 0; f < model.faces.size(); ++f) {
            const auto& face = model.faces[f];
            std::vector<std::uint32_t> sorted = face;
            std::sort(sorted.begin(), sorted.end());
            if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
                ++degenerate;
                continue;
            }
            bool kept = false;
            for (std::size_t k = 1; k + 1 < face.size(); ++k) {
                const std::array<std::uint32_t, 3> tri{face[0], face[k], face[k + 1]};
                if (zero_area(model.positions[tri[0]], model.positions[tri[1]],
                              model.positions[tri[2]])) {
                    continue;
                }
                triangles.push_back(tri);
                const std::uint32_t material = slot_material[model.face_slot[f]];
                triangle_material.push_back(material);
                std::array<Vec2, 3> uv{Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
                const bool has_uv = f < model.face_texcoords.size() &&
                                    model.face_texcoords[f].size() == face.size();
                if (has_uv) {
                    const auto& ft = model.face_texcoords[f];
                    uv = {model.texcoords[ft[0]], model.texcoords[ft[k]],
                          model.texcoords[ft[k + 1]]};
                }
                if (m_scene.materials[material].is_textured()) {
                    textured = true;
                    if (!has_uv) {
                        const int line = f < model.face_line.size() ? model.face_line[f] : 0;
                        std::string where = model.path.string();
                        if (line > 0) {
                            where += ":";
                            where += std::to_string(line);
                        }
                        throw InputError(
                            where + ": face has no texture coordinates but its material " +
                            in_quotes(m_scene.materials[material].name) + " is textured");
                    }
                }
                triangle_uv.push_back(uv);
                kept = true;
            }
            if (!kept) ++degenerate;
        }
        if (degenerate > 0) {
            m_scene.warnings.push_back(model.path.string() + ": dropped " +
                                       std::to_string(degenerate) + " degenerate face" +
                                       (degenerate == 1 ? "" : "s"));
        }

        // Keep only the vertices the triangles use, in file order.
        std::vector<std::uint32_t> remap(model.positions.size(), k_unused);
        for (const auto& tri : triangles) {
            for (std::uint32_t v : tri) remap[v] = 0;
        }
        for (std::size_t v = 0; v < model.positions.size(); ++v) {
            if (remap[v] == k_unused) continue;
            remap[v] = static_cast<std::uint32_t>(mesh.positions.size());
            const Eigen::Vector3d p = world_from_object * model.positions[v].cast<double>();
            const Point3 q = p.cast<float>();
            if (!q.allFinite()) {
                throw InputError(model.path.string() + ": vertex " + std::to_string(v + 1) +
                                 " is not finite after the object's transform");
            }
            if (p.cwiseAbs().maxCoeff() > k_max_coordinate) {
                throw InputError(model.path.string() + ": vertex " + std::to_string(v + 1) +
                                 " is beyond +-1e15 after the object's transform, the largest "
                                 "coordinate radbake accepts");
            }
            mesh.positions.push_back(q);
        }
        // A mirroring transform (negative determinant) reverses the winding; swapping two
        // corners turns it back, so front faces stay front.
        const bool flip = world_from_object.linear().determinant() < 0.0;
        for (std::size_t i = 0; i < triangles.size(); ++i) {
            const auto& tri = triangles[i];
            std::array<std::uint32_t, 3> t{remap[tri[0]], remap[tri[1]], remap[tri[2]]};
            if (flip) {
                std::swap(t[1], t[2]);
                std::swap(triangle_uv[i][1], triangle_uv[i][2]);
            }
            mesh.triangles.push_back(t);
        }
        // Kept only when some face needs them, so untextured scenes hash as before.
        if (textured) mesh.uvs = std::move(triangle_uv);
        mesh.face_material = std::move(triangle_material);
        if (mesh.triangles.empty()) {
            m_scene.warnings.push_back(model.path.string() + ": no faces to render");
        }
        m_scene.meshes.push_back(std::move(mesh));
    }

    static constexpr std::uint32_t k_unused = std::numeric_limits<std::uint32_t>::max();

    // Zero area relative to the triangle's size: |e1 x e2| <= 1e-7 * (longest edge)^2, about
    // single-precision rounding, computed in double on the file's coordinates.
    static bool zero_area(const Point3& a, const Point3& b, const Point3& c) {
        const Eigen::Vector3d e1 = (b - a).cast<double>(), e2 = (c - a).cast<double>();
        const double longest =
            std::max({e1.squaredNorm(), e2.squaredNorm(), (e2 - e1).squaredNorm()});
        return longest == 0.0 || e1.cross(e2).norm() <= 1e-7 * longest;
    }

    std::uint32_t resolve_slot(const PolygonModel& model, std::size_t slot) {
        const std::string& name = model.material_names[slot];
        if (name.empty() || model.material_libraries.empty()) return m_materials.default_grey();
        for (std::size_t l = 0; l < model.material_libraries.size(); ++l) {
            const std::filesystem::path& library = model.material_libraries[l];
            const std::string key = canonical_key(library);
            auto it = m_mtl_cache.find(key);
            if (it == m_mtl_cache.end()) {
                std::error_code ec;
                if (!std::filesystem::is_regular_file(library, ec)) {
                    throw InputError(model.path.string() + ":" +
                                     std::to_string(model.material_library_line[l]) +
                                     ": cannot open MTL file " + in_quotes(library.string()));
                }
                it = m_mtl_cache.emplace(key, with_textures(read_mtl(library), library)).first;
            }
            if (auto index = m_materials.from_mtl(key, library, it->second, name)) return *index;
        }
        std::string libraries;
        for (const auto& l : model.material_libraries) {
            libraries += (libraries.empty() ? "" : ", ") + l.filename().string();
        }
        throw InputError(model.path.string() + ":" + std::to_string(model.material_line[slot]) +
                         ": usemtl " + in_quotes(name) + ": no such material in " + libraries);
    }

    // Reads the map_Kd / map_Ke textures of MTL materials into their maps.
    std::vector<MtlMaterial> with_textures(std::vector<MtlMaterial> parsed,
                                           const std::filesystem::path& library) {
        for (MtlMaterial& m : parsed) {
            auto attach = [&](const std::filesystem::path& file, int line, bool clamp,
                              bool has_colour, Rgb colour, TextureMap& map) {
                if (file.empty()) return;
                auto fail = [&](const std::string& message) {
                    throw InputError(library.string() + ":" + std::to_string(line) + ": " +
                                     message);
                };
                try {
                    map.texture = m_textures.get(file);
                } catch (const InputError& e) {
                    fail(e.what());
                }
                map.file = file;
                map.wrap = clamp ? TextureWrap::clamp : TextureWrap::repeat;
                map.scale = has_colour ? colour : Rgb::Ones();
            };
            Material& mat = m.material;
            attach(m.map_kd, m.map_kd_line, m.map_kd_clamp, m.has_kd, mat.reflectance,
                   mat.reflectance_map);
            attach(m.map_ke, m.map_ke_line, m.map_ke_clamp, m.has_ke, mat.emission,
                   mat.emission_map);
            const std::string problem = settle_texture_maps(mat);
            if (!problem.empty()) {
                const int line = problem.rfind("emission", 0) == 0 ? m.map_ke_line : m.map_kd_line;
                throw InputError(library.string() + ":" + std::to_string(line) + ": " + problem +
                                 " (material " + in_quotes(mat.name) + ")");
            }
        }
        return parsed;
    }

    Scene& m_scene;
    TextureCache m_textures;
    MaterialTable m_materials;
    std::map<std::string, std::vector<MtlMaterial>> m_mtl_cache;
    std::optional<GltfCamera> m_first_camera;
};

ModelLoader::ModelLoader(Scene& scene) : m_impl(std::make_unique<Impl>(scene)) {}
ModelLoader::~ModelLoader() = default;

std::uint32_t ModelLoader::add_named_material(Material material) {
    return m_impl->m_materials.add_named(std::move(material));
}

std::optional<std::uint32_t> ModelLoader::find_named_material(const std::string& name) const {
    return m_impl->m_materials.find_named(name);
}

std::string ModelLoader::named_material_list() const { return m_impl->m_materials.named_list(); }

void ModelLoader::add_model(const PolygonModel& model, const std::string& name,
                            const Eigen::Affine3d& world_from_object,
                            std::optional<std::uint32_t> material) {
    m_impl->add_model(model, name, world_from_object, material);
}

void ModelLoader::add_gltf(const GltfModel& model, const std::string& name,
                           const Eigen::Affine3d& world_from_object,
                           std::optional<std::uint32_t> material) {
    m_impl->add_gltf(model, name, world_from_object, material);
}

void ModelLoader::add_model_file(const std::filesystem::path& path, const std::string& name,
                                 const Eigen::Affine3d& world_from_object,
                                 std::optional<std::uint32_t> material) {
    if (is_gltf_extension(lower_extension(path))) {
        add_gltf(read_gltf(path), name, world_from_object, material);
    } else {
        add_model(read_model(path), name, world_from_object, material);
    }
}

std::optional<GltfCamera> ModelLoader::first_model_camera() const { return m_impl->m_first_camera; }

TextureCache& ModelLoader::textures() { return m_impl->m_textures; }

}  // namespace radbake::mesh
