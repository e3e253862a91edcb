#include "radiosity/gltf_writer.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/fnv1a.h"

namespace radbake::radiosity {
namespace {

namespace tg = tinygltf;

constexpr int k_array_buffer = 34962;          // glTF bufferView.target for vertex attributes
constexpr int k_element_array_buffer = 34963;  // ... and for indices

/// What COLOR_0 and _RADIANCE hold, written into asset.extras and docs/bake-format.md.
constexpr const char* k_color_meaning =
    "front-side radiance L = B / pi of each shading vertex, linear Rec.709 RGB in W sr^-1 m^-2, "
    "clamped to [0, 1] (exposure 1, no tone mapping; glTF requires float colours in [0, 1])";
constexpr const char* k_radiance_meaning =
    "the same front-side radiance, W sr^-1 m^-2, not clamped";

tg::Value rgb_value(const Rgb& c) {
    return tg::Value(tg::Value::Array{tg::Value(double(c[0])), tg::Value(double(c[1])),
                                      tg::Value(double(c[2]))});
}

/// Unit normal per shading vertex: the area-weighted mean of the normals of the patches that
/// use it (they differ by at most the crease angle), else the first such patch's normal.
std::vector<Vec3> shading_normals(const Bake& bake) {
    const VertexRadiance& v = bake.vertices;
    std::vector<Vec3> sum(v.positions.size(), Vec3::Zero());
    std::vector<Vec3> first(v.positions.size(), Vec3::Zero());
    for (std::size_t p = 0; p < v.corners.size(); ++p) {
        const mesh::Patch& patch = bake.patches.patches[p];
        for (const std::uint32_t s : v.corners[p]) {
            sum[s] += patch.area * patch.normal;
            if (first[s].isZero()) first[s] = patch.normal;
        }
    }
    for (std::size_t s = 0; s < sum.size(); ++s) {
        const float length = sum[s].norm();
        sum[s] = length > 1e-6f * sum[s].cwiseAbs().maxCoeff() && length > 0 ? sum[s] / length
                                                                             : first[s];
    }
    return sum;
}

/// Appends the bytes of `values` to the buffer and makes a bufferView and an accessor of them.
/// Returns the accessor index.
class BufferBuilder {
public:
    explicit BufferBuilder(tg::Model& model) : m_model(model) { m_model.buffers.emplace_back(); }

    int add_vec3(const std::vector<Vec3>& values, bool with_bounds) {
        std::vector<float> flat;
        flat.reserve(3 * values.size());
        for (const Vec3& v : values) flat.insert(flat.end(), {v.x(), v.y(), v.z()});
        const int accessor = add(flat.data(), flat.size() * sizeof(float), k_array_buffer,
                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, values.size());
        if (with_bounds) {
            tg::Accessor& a = m_model.accessors[static_cast<std::size_t>(accessor)];
            Vec3 lo = Vec3::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
            for (const Vec3& v : values) {
                lo = lo.cwiseMin(v);
                hi = hi.cwiseMax(v);
            }
            a.minValues = {lo.x(), lo.y(), lo.z()};
            a.maxValues = {hi.x(), hi.y(), hi.z()};
        }
        return accessor;
    }

    int add_vec2(const std::vector<Vec2>& values) {
        std::vector<float> flat;
        flat.reserve(2 * values.size());
        for (const Vec2& v : values) flat.insert(flat.end(), {v.x(), v.y()});
        return add(flat.data(), flat.size() * sizeof(float), k_array_buffer,
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, values.size());
    }

    /// A bufferView of raw bytes (an embedded image), padded to 4 bytes; returns the view.
    int add_bytes(const std::string& bytes) {
        std::vector<unsigned char>& buffer = m_model.buffers[0].data;
        tg::BufferView view;
        view.buffer = 0;
        view.byteOffset = buffer.size();
        view.byteLength = bytes.size();
        buffer.insert(buffer.end(), bytes.begin(), bytes.end());
        buffer.resize((buffer.size() + 3) / 4 * 4, 0);
        m_model.bufferViews.push_back(view);
        return static_cast<int>(m_model.bufferViews.size() - 1);
    }

    int add_indices(const std::vector<std::uint32_t>& indices) {
        return add(indices.data(), indices.size() * sizeof(std::uint32_t), k_element_array_buffer,
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, indices.size());
    }

private:
    int add(const void* data, std::size_t bytes, int target, int component_type, int type,
            std::size_t count) {
        std::vector<unsigned char>& buffer = m_model.buffers[0].data;
        tg::BufferView view;
        view.buffer = 0;
        view.byteOffset = buffer.size();  // every piece is a multiple of 4 bytes long
        view.byteLength = bytes;
        view.target = target;
        const auto* begin = static_cast<const unsigned char*>(data);
        buffer.insert(buffer.end(), begin, begin + bytes);
        m_model.bufferViews.push_back(view);

        tg::Accessor accessor;
        accessor.bufferView = static_cast<int>(m_model.bufferViews.size() - 1);
        accessor.componentType = component_type;
        accessor.type = type;
        accessor.count = count;
        m_model.accessors.push_back(accessor);
        return static_cast<int>(m_model.accessors.size() - 1);
    }

    tg::Model& m_model;
};

/// The unlit material of radbake material `m`, with the reflectance and emitted radiance of
/// its first patch `patch` in extras.
tg::Material unlit_material(const Bake& bake, std::uint32_t m, const mesh::Patch& patch) {
    tg::Material material;
    material.name =
        m < bake.material_names.size() ? bake.material_names[m] : "material " + std::to_string(m);
    // Unlit: viewers show baseColorFactor * COLOR_0; the factor 1 shows the baked radiance.
    material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;  // the unlit extension's fallback
    material.pbrMetallicRoughness.roughnessFactor = 1.0;
    material.extensions["KHR_materials_unlit"] = tg::Value(tg::Value::Object());
    material.extras =
        tg::Value(tg::Value::Object{{"reflectance", rgb_value(patch.reflectance)},
                                    {"emitted_radiance", rgb_value(patch.emittance * k_inv_pi)}});
    return material;
}

/// One primitive per material (and lightmap page), in material order: the shading vertices its
/// patches use (split per lightmap chart), in order of first use, renumbered from 0.
tg::Mesh baked_mesh(const Bake& bake, const Lightmap* lightmap, tg::Model& model,
                    BufferBuilder& buffers) {
    const VertexRadiance& v = bake.vertices;
    const std::vector<Vec3> normals = shading_normals(bake);
    std::uint32_t material_count = 0;
    for (const mesh::Patch& p : bake.patches.patches)
        material_count = std::max(material_count, p.material + 1);
    const std::uint32_t pages = lightmap ? static_cast<std::uint32_t>(lightmap->atlas.pages) : 1;
    const auto chart_of = [&](std::size_t p) {
        return lightmap ? lightmap->atlas.patch_chart[p] : 0u;
    };
    const auto page_of = [&](std::size_t p) {
        return lightmap ? lightmap->atlas.charts[chart_of(p)].page : 0u;
    };

    tg::Mesh out;
    out.name = "bake";
    for (std::uint32_t m = 0; m < material_count; ++m) {
        for (std::uint32_t page = 0; page < pages; ++page) {
            // (shading vertex, chart) -> local index; without a lightmap the chart is 0.
            std::map<std::uint64_t, std::uint32_t> local;
            std::vector<std::uint32_t> indices, used;
            std::vector<Vec2> uv;
            const mesh::Patch* first = nullptr;
            for (std::size_t p = 0; p < v.corners.size(); ++p) {
                if (bake.patches.patches[p].material != m || page_of(p) != page) continue;
                if (!first) first = &bake.patches.patches[p];
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t s = v.corners[p][k];
                    const std::uint64_t key = std::uint64_t(s) << 32 | chart_of(p);
                    const auto [it, added] =
                        local.emplace(key, static_cast<std::uint32_t>(used.size()));
                    if (added) {
                        used.push_back(s);
                        if (lightmap)
                            uv.push_back(
                                lightmap->atlas.normalised(lightmap->atlas.corner_texels[p][k]));
                    }
                    indices.push_back(it->second);
                }
            }
            if (!first) continue;
            std::vector<Vec3> positions, vertex_normals, colours, radiance;
            for (const std::uint32_t s : used) {
                positions.push_back(v.positions[s]);
                vertex_normals.push_back(normals[s]);
                const Rgb& l = v.radiance_front[s];
                radiance.push_back(l.matrix());
                colours.push_back(l.cwiseMax(0.0f).cwiseMin(1.0f).matrix());
            }
            tg::Primitive primitive;
            primitive.mode = TINYGLTF_MODE_TRIANGLES;
            primitive.attributes["POSITION"] = buffers.add_vec3(positions, true);
            primitive.attributes["NORMAL"] = buffers.add_vec3(vertex_normals, false);
            if (lightmap) {
                // glTF numbers texture coordinates from 0 without gaps; the bake has no material
                // UVs, so TEXCOORD_0 is the same accessor as TEXCOORD_1.
                const int lightmap_uv = buffers.add_vec2(uv);
                primitive.attributes["TEXCOORD_0"] = lightmap_uv;
                primitive.attributes["TEXCOORD_1"] = lightmap_uv;
            }
            primitive.attributes["COLOR_0"] = buffers.add_vec3(colours, false);
            primitive.attributes["_RADIANCE"] = buffers.add_vec3(radiance, false);
            primitive.indices = buffers.add_indices(indices);
            primitive.material = static_cast<int>(model.materials.size());
            tg::Material material = unlit_material(bake, m, *first);
            if (lightmap) {
                material.name += " (lightmap " + std::to_string(page) + ")";
                material.pbrMetallicRoughness.baseColorTexture.index = static_cast<int>(page);
                material.pbrMetallicRoughness.baseColorTexture.texCoord = 1;
            }
            model.materials.push_back(material);
            out.primitives.push_back(primitive);
        }
    }
    return out;
}

/// One texture per lightmap page: the PNG lightmap-N.png beside `file`, embedded.
void add_lightmap_textures(const Lightmap& lightmap, const std::filesystem::path& file,
                           tg::Model& model, BufferBuilder& buffers) {
    tg::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    sampler.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model.samplers.push_back(sampler);
    for (int page = 0; page < lightmap.atlas.pages; ++page) {
        const std::filesystem::path png =
            file.parent_path() / ("lightmap-" + std::to_string(page) + ".png");
        std::ifstream in(png, std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        if (!in || bytes.str().empty())
            throw InputError(png.string() + ": cannot read the lightmap preview to embed");
        tg::Image image;
        image.name = png.filename().string();
        image.mimeType = "image/png";
        image.bufferView = buffers.add_bytes(bytes.str());
        model.images.push_back(image);
        tg::Texture texture;
        texture.name = image.name;
        texture.sampler = 0;
        texture.source = page;
        model.textures.push_back(texture);
    }
}

/// The node of radbake's camera as a glTF camera, which looks down its node's -Z axis with +Y up
/// (glTF 2.0, section 3.10.1): the node's axes are right, true up and -forward.
tg::Node camera_node(const mesh::Camera& c, int camera, const std::filesystem::path& file) {
    const Eigen::Vector3d position = c.position.cast<double>();
    const Eigen::Vector3d to_target = c.look_at.cast<double>() - position;
    const Eigen::Vector3d side = to_target.cross(c.up.cast<double>());
    // Parallel within about 1e-6 radians, or a zero vector: no frame to write.
    if (!(side.norm() > 1e-6 * to_target.norm() * c.up.cast<double>().norm()) ||
        !side.allFinite()) {
        throw InputError(file.string() + ": the camera's look_at and up do not give a frame");
    }
    const Eigen::Vector3d forward = to_target.normalized();
    const Eigen::Vector3d right = side.normalized();
    Eigen::Matrix3d axes;
    axes.col(0) = right;
    axes.col(1) = right.cross(forward);
    axes.col(2) = -forward;
    const Eigen::Quaterniond q = Eigen::Quaterniond(axes).normalized();
    tg::Node node;
    node.name = "camera";
    node.camera = camera;
    node.translation = {position.x(), position.y(), position.z()};
    node.rotation = {q.x(), q.y(), q.z(), q.w()};
    return node;
}

/// Clip planes, which glTF requires and radbake's pinhole lacks: zfar beyond everything baked
/// (twice the camera's distance to the bounding box's centre plus its diagonal), znear 1e-3 of
/// that. (An infinite projection, no zfar, cannot be written: tinygltf 2.7 writes zfar 0,
/// which the validator rejects.)
tg::Camera perspective_camera(const mesh::Camera& c, const std::vector<Point3>& points) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const Point3& p : points) {
        lo = lo.cwiseMin(p.cast<double>());
        hi = hi.cwiseMax(p.cast<double>());
    }
    const Eigen::Vector3d centre =
        points.empty() ? Eigen::Vector3d(0, 0, 0) : Eigen::Vector3d(0.5 * (lo + hi));
    const double diagonal = points.empty() ? 1.0 : (hi - lo).norm();
    const double reach = 2.0 * ((c.position.cast<double>() - centre).norm() + diagonal);

    tg::Camera camera;
    camera.name = "camera";
    camera.type = "perspective";
    camera.perspective.yfov = double(c.fov_y_degrees) * 3.14159265358979323846 / 180.0;
    camera.perspective.aspectRatio = double(c.width) / double(c.height);
    camera.perspective.zfar = reach > 0 ? reach : 1.0;
    camera.perspective.znear = 1e-3 * camera.perspective.zfar;
    return camera;
}

tg::Value asset_extras(const Bake& bake, const Lightmap* lightmap) {
    tg::Value::Object extras{
        {"format", tg::Value(std::string("radbake baked.glb"))},
        {"version", tg::Value(1)},
        {"length_unit",
         tg::Value(std::string("the scene's own length unit (the Cornell box: millimetres), "
                               "not glTF's metres; positions are written as the scene gives "
                               "them"))},
        {"COLOR_0", tg::Value(std::string(k_color_meaning))},
        {"_RADIANCE", tg::Value(std::string(k_radiance_meaning))},
        {"material_extras",
         tg::Value(std::string("reflectance: rho, linear Rec.709; emitted_radiance: L_e, "
                               "W sr^-1 m^-2, front side"))},
        {"scene", tg::Value(bake.scene_source.string())},
        {"scene_hash", tg::Value(hash_text(bake.scene_hash))}};
    if (lightmap) {
        tg::Value::Array exr;
        for (int page = 0; page < lightmap->atlas.pages; ++page)
            exr.emplace_back("lightmap-" + std::to_string(page) + ".exr");
        const bool radiance = lightmap->content == LightmapContent::radiance;
        extras["lightmap"] = tg::Value(tg::Value::Object{
            {"uv_set", tg::Value(std::string("TEXCOORD_1"))},
            {"content", tg::Value(std::string(lightmap_content_name(lightmap->content)))},
            {"exr", tg::Value(exr)},
            {"units",
             tg::Value(std::string(radiance ? "front-side radiance, linear Rec.709 RGB, "
                                              "W sr^-1 m^-2 (half-float EXR)"
                                            : "front-side incident irradiance, linear Rec.709 "
                                              "RGB, W m^-2 (half-float EXR)"))},
            {"base_color_texture",
             tg::Value(std::string("the EXR pages as sRGB PNG previews (exposure 0, clamped to "
                                   "[0, 1]); glTF 2.0 has no EXR images"))},
            {"texel_size", tg::Value(double(lightmap->atlas.options.texel_size))}});
    }
    return tg::Value(extras);
}

}  // namespace

void write_gltf(const Bake& bake, const std::filesystem::path& file, const Lightmap* lightmap) {
    tg::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "radbake";
    model.asset.extras = asset_extras(bake, lightmap);
    model.extensionsUsed = {"KHR_materials_unlit"};

    BufferBuilder buffers(model);
    model.meshes.push_back(baked_mesh(bake, lightmap, model, buffers));
    if (lightmap) add_lightmap_textures(*lightmap, file, model, buffers);
    if (model.meshes[0].primitives.empty()) {  // glTF meshes need at least one primitive
        throw InputError(file.string() + ": the bake has no patches to write");
    }
    tg::Node mesh_node;
    mesh_node.name = "bake";
    mesh_node.mesh = 0;
    model.nodes.push_back(mesh_node);

    if (bake.camera) {
        model.cameras.push_back(perspective_camera(*bake.camera, bake.vertices.positions));
        model.nodes.push_back(camera_node(*bake.camera, 0, file));
    }
    tg::Scene scene;
    scene.name = "bake";
    for (std::size_t i = 0; i < model.nodes.size(); ++i) scene.nodes.push_back(static_cast<int>(i));
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    std::ostringstream bytes;
    tg::TinyGLTF gltf;
    if (!gltf.WriteGltfSceneToStream(&model, bytes, false, true)) {
        throw InputError(file.string() + ": tinygltf cannot write the glTF");
    }
    const std::string out = std::move(bytes).str();
    write_atomically(file, [&](const std::filesystem::path& temporary) {
        std::ofstream stream(temporary, std::ios::binary);
        stream.write(out.data(), static_cast<std::streamsize>(out.size()));
        stream.close();
        if (!stream) throw InputError(file.string() + ": cannot write");
    });
}

}  // namespace radbake::radiosity
