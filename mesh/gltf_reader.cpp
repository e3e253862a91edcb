#include "mesh/gltf_reader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "mesh/errors.h"
#include "mesh/gltf_material.h"
#include "mesh/line_reader.h"

namespace radbake::mesh {
namespace {

namespace tg = tinygltf;

std::string at(const std::string& array, std::size_t i) {
    return array + "[" + std::to_string(i) + "]";
}

std::string component_name(int type) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
            return "BYTE";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return "UNSIGNED_BYTE";
        case TINYGLTF_COMPONENT_TYPE_SHORT:
            return "SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_INT:
            return "INT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            return "UNSIGNED_INT";
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return "FLOAT";
        default:
            return "component type " + std::to_string(type);
    }
}

std::string type_name(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return "SCALAR";
        case TINYGLTF_TYPE_VEC2:
            return "VEC2";
        case TINYGLTF_TYPE_VEC3:
            return "VEC3";
        case TINYGLTF_TYPE_VEC4:
            return "VEC4";
        case TINYGLTF_TYPE_MAT2:
            return "MAT2";
        case TINYGLTF_TYPE_MAT3:
            return "MAT3";
        case TINYGLTF_TYPE_MAT4:
            return "MAT4";
        default:
            return "type " + std::to_string(type);
    }
}

std::string mode_name(int mode) {
    switch (mode) {
        case TINYGLTF_MODE_POINTS:
            return "POINTS";
        case TINYGLTF_MODE_LINE:
            return "LINES";
        case TINYGLTF_MODE_LINE_LOOP:
            return "LINE_LOOP";
        case TINYGLTF_MODE_LINE_STRIP:
            return "LINE_STRIP";
        case TINYGLTF_MODE_TRIANGLE_STRIP:
            return "TRIANGLE_STRIP";
        case TINYGLTF_MODE_TRIANGLE_FAN:
            return "TRIANGLE_FAN";
        default:
            return "unknown";
    }
}

// Bytes per component, 0 for a component type glTF does not define.
std::size_t component_size(int type) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_INT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;
    }
}

template <class T>
T load(const unsigned char* p) {
    T v;
    std::memcpy(&v, p, sizeof v);  // glTF is little-endian, as every machine radbake runs on
    return v;
}

// tinygltf writes several lines; an InputError is one.
std::string one_line(std::string text) {
    std::string out;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
            line.pop_back();
        if (!line.empty()) out += (out.empty() ? "" : "; ") + line;
    }
    return out;
}

// Images are decoded by radbake's texture reader, not by tinygltf: keep the bytes of a data: URI
// image, which tinygltf has decoded into a buffer of its own. An image in a bufferView is read
// from the view after the view is checked against its buffer (tinygltf hands the loader the
// view's declared length unchecked); an external file is read again by name.
bool keep_image_bytes(tg::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
    // (tinygltf calls this before it records a data: URI, so the test is on the bufferView.)
    if (image->bufferView < 0 && bytes != nullptr && size > 0) {
        image->image.assign(bytes, bytes + size);
    }
    image->as_is = true;
    return true;
}

// An accessor checked to lie inside its buffer.
struct AccessorView {
    const unsigned char* bytes = nullptr;
    std::size_t stride = 0;
    std::size_t count = 0;
    int component_type = 0;
    bool normalized = false;

    const unsigned char* element(std::size_t i) const { return bytes + i * stride; }
};

// Reads a tinygltf::Model into a GltfModel, checking every index and range it follows.
class GltfParser {
public:
    GltfParser(const std::filesystem::path& path, const tg::Model& model)
        : m_path(path), m_file(path.string()), m_model(model) {}

    GltfModel parse() {
        GltfModel out;
        out.path = m_path;
        check_required_extensions();
        for (std::size_t i = 0; i < m_model.materials.size(); ++i) {
            m_dropped.emplace_back();
            out.materials.push_back(map_material(i, m_dropped.back()));
        }
        for (std::size_t i = 0; i < m_model.meshes.size(); ++i) out.meshes.push_back(read_mesh(i));
        traverse(out);
        warn_dropped_materials(out);
        if (m_morph_targets) warn("morph targets are ignored (meshes are drawn unmorphed)");
        if (!m_model.lights.empty()) {
            warn(std::to_string(m_model.lights.size()) +
                 " KHR_lights_punctual light(s) ignored (radbake's lights are emissive surfaces)");
        }
        if (!m_model.animations.empty()) warn("animations are ignored (nodes are drawn at rest)");
        out.warnings.insert(out.warnings.end(), m_warnings.begin(), m_warnings.end());
        return out;
    }

private:
    [[noreturn]] void fail(const std::string& where, const std::string& message) const {
        throw InputError(m_file + ": " + where + ": " + message);
    }

    void warn(const std::string& message) { m_warnings.push_back(m_file + ": " + message); }

    template <class T>
    const T& element(const std::vector<T>& array, int index, const std::string& array_name,
                     const std::string& where) const {
        if (index < 0 || static_cast<std::size_t>(index) >= array.size()) {
            const std::string plural = array_name + (array_name.back() == 'h' ? "es" : "s");
            fail(where, array_name + " " + std::to_string(index) + " does not exist (" +
                            std::to_string(array.size()) + " " + plural + ")");
        }
        return array[static_cast<std::size_t>(index)];
    }

    void check_required_extensions() const {
        for (const std::string& name : m_model.extensionsRequired) {
            // Material and texture extensions only change shading, which the mapping drops
            // with a warning; anything else (compression, quantisation, instancing) changes
            // the geometry radbake would read.
            const bool shading_only = name.rfind("KHR_materials_", 0) == 0 ||
                                      name.rfind("KHR_texture_", 0) == 0 ||
                                      name == "KHR_lights_punctual";
            if (!shading_only) fail("extensionsRequired", in_quotes(name) + " is not supported");
        }
    }

    // The bytes of bufferViews[index], checked to lie inside its buffer.
    std::span<const unsigned char> view_bytes(int index, const std::string& where) const {
        const tg::BufferView& bv = element(m_model.bufferViews, index, "bufferView", where);
        const std::string bv_name = at("bufferViews", static_cast<std::size_t>(index));
        const tg::Buffer& buffer = element(m_model.buffers, bv.buffer, "buffer", bv_name);
        const std::size_t size = buffer.data.size();
        if (bv.byteOffset > size || bv.byteLength > size - bv.byteOffset) {
            fail(bv_name, "bytes " + std::to_string(bv.byteOffset) + " to " +
                              std::to_string(bv.byteOffset + bv.byteLength) +
                              " lie outside buffers[" + std::to_string(bv.buffer) + "] (" +
                              std::to_string(size) + " bytes)");
        }
        return {buffer.data.data() + bv.byteOffset, bv.byteLength};
    }

    // `where` is the glTF path of the reference ("meshes[0].primitives[1].indices").
    AccessorView accessor(int index, const std::string& where, int expected_type,
                          std::initializer_list<int> component_types) const {
        const tg::Accessor& a = element(m_model.accessors, index, "accessor", where);
        const std::string name = at("accessors", static_cast<std::size_t>(index));
        if (a.type != expected_type) {
            fail(where, name + " has type " + type_name(a.type) + ", expected " +
                            type_name(expected_type));
        }
        if (std::find(component_types.begin(), component_types.end(), a.componentType) ==
            component_types.end()) {
            std::string allowed;
            for (int t : component_types)
                allowed += (allowed.empty() ? "" : " or ") + component_name(t);
            fail(where, name + " has componentType " + component_name(a.componentType) +
                            ", expected " + allowed);
        }
        if (a.sparse.isSparse) fail(where, name + " is sparse (not supported)");
        if (a.count == 0) fail(where, name + " has count 0");
        AccessorView view;
        view.count = a.count;
        view.component_type = a.componentType;
        view.normalized = a.normalized;
        const std::size_t element_size =
            component_size(a.componentType) *
            static_cast<std::size_t>(tg::GetNumComponentsInType(static_cast<uint32_t>(a.type)));
        // glTF allows an accessor without bufferView (all zeros, or sparse values only): no use
        // for geometry, and its count would be bounded by nothing in the file.
        if (a.bufferView < 0) fail(where, name + " has no bufferView (not supported)");
        const std::string bv_where = where + " (" + name + ")";
        const std::span<const unsigned char> bytes = view_bytes(a.bufferView, bv_where);
        const tg::BufferView& bv = m_model.bufferViews[static_cast<std::size_t>(a.bufferView)];
        const std::string bv_name = at("bufferViews", static_cast<std::size_t>(a.bufferView));
        view.stride = bv.byteStride != 0 ? bv.byteStride : element_size;
        if (view.stride < element_size) {
            fail(bv_name, "byteStride " + std::to_string(bv.byteStride) +
                              " is smaller than an element of " + name + " (" +
                              std::to_string(element_size) + " bytes)");
        }
        // Last element's end: byteOffset + (count - 1) * stride + element_size <= byteLength,
        // tested by division so that no product can overflow.
        const bool fits =
            a.byteOffset <= bv.byteLength && element_size <= bv.byteLength - a.byteOffset &&
            a.count - 1 <= (bv.byteLength - a.byteOffset - element_size) / view.stride;
        if (!fits) {
            fail(where, name + " (" + std::to_string(a.count) + " elements from byte " +
                            std::to_string(a.byteOffset) + ") runs past the end of " + bv_name +
                            " (" + std::to_string(bv.byteLength) + " bytes)");
        }
        view.bytes = bytes.data() + a.byteOffset;
        return view;
    }

    std::vector<Point3> read_positions(int index, const std::string& where) const {
        const AccessorView v =
            accessor(index, where, TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
        std::vector<Point3> positions(v.count, Point3::Zero());
        for (std::size_t i = 0; i < v.count; ++i) {
            const unsigned char* p = v.element(i);
            const Point3 q(load<float>(p), load<float>(p + 4), load<float>(p + 8));
            if (!q.allFinite()) fail(where, "vertex " + std::to_string(i) + " is not finite");
            positions[i] = q;
        }
        return positions;
    }

    std::vector<std::uint32_t> read_indices(int index, const std::string& where,
                                            std::size_t vertex_count) const {
        const AccessorView v =
            accessor(index, where, TINYGLTF_TYPE_SCALAR,
                     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
        if (v.count % 3 != 0) {
            fail(where,
                 "count " + std::to_string(v.count) + " is not a multiple of 3 (mode TRIANGLES)");
        }
        std::vector<std::uint32_t> indices(v.count, 0);
        for (std::size_t i = 0; i < v.count; ++i) {
            const unsigned char* p = v.element(i);
            switch (v.component_type) {
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                    indices[i] = *p;
                    break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
                    indices[i] = load<std::uint16_t>(p);
                    break;
                default:
                    indices[i] = load<std::uint32_t>(p);
            }
        }
        for (const std::uint32_t i : indices) {
            if (i >= vertex_count) {
                fail(where, "index " + std::to_string(i) + " out of range (" +
                                std::to_string(vertex_count) + " vertices)");
            }
        }
        return indices;
    }

    std::vector<Vec2> read_texcoords(int index, const std::string& where,
                                     std::size_t vertex_count) const {
        const AccessorView v =
            accessor(index, where, TINYGLTF_TYPE_VEC2,
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
        if (v.count != vertex_count) {
            fail(where, "count " + std::to_string(v.count) + " differs from POSITION's (" +
                            std::to_string(vertex_count) + ")");
        }
        if (v.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT && !v.normalized) {
            fail(where, "integer texture coordinates must be normalized");
        }
        std::vector<Vec2> uv(v.count, Vec2::Zero());
        for (std::size_t i = 0; i < v.count; ++i) {
            const unsigned char* p = v.element(i);
            for (int c = 0; c < 2; ++c) {
                switch (v.component_type) {
                    case TINYGLTF_COMPONENT_TYPE_FLOAT:
                        uv[i][c] = load<float>(p + 4 * c);
                        break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                        uv[i][c] = p[c] / 255.0f;
                        break;
                    default:
                        uv[i][c] = load<std::uint16_t>(p + 2 * c) / 65535.0f;
                }
            }
            if (!uv[i].allFinite()) {
                fail(where, "texture coordinate " + std::to_string(i) + " is not finite");
            }
        }
        return uv;
    }

    // The primitives of meshes[mesh_index] as one polygon model, faces in primitive order.
    GltfMesh read_mesh(std::size_t mesh_index) {
        const tg::Mesh& mesh = m_model.meshes[mesh_index];
        const std::string mesh_where = at("meshes", mesh_index);
        GltfMesh out;
        PolygonModel& poly = out.polygons;
        poly.path = m_path;
        for (const tg::Material& m : m_model.materials) poly.material_names.push_back(m.name);
        poly.material_names.push_back("");
        poly.material_line.assign(poly.material_names.size(), 0);
        const auto default_slot = static_cast<std::uint32_t>(m_model.materials.size());
        bool all_uv0 = true, all_uv1 = true;
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            const tg::Primitive& prim = mesh.primitives[p];
            const std::string where = at(mesh_where + ".primitives", p);
            if (prim.mode != TINYGLTF_MODE_TRIANGLES) {
                fail(where + ".mode", "primitive mode " + std::to_string(prim.mode) + " (" +
                                          mode_name(prim.mode) +
                                          ") is not supported: radbake reads triangles (mode 4)");
            }
            const auto position = prim.attributes.find("POSITION");
            if (position == prim.attributes.end()) fail(where + ".attributes", "no POSITION");
            const std::vector<Point3> positions =
                read_positions(position->second, where + ".attributes.POSITION");
            const std::size_t base = poly.positions.size();
            if (positions.size() > std::numeric_limits<std::uint32_t>::max() - base) {
                fail(where + ".attributes.POSITION", "too many vertices");
            }
            std::vector<std::uint32_t> indices;
            if (prim.indices >= 0) {
                indices = read_indices(prim.indices, where + ".indices", positions.size());
            } else {
                if (positions.size() % 3 != 0) {
                    fail(where + ".attributes.POSITION",
                         "count " + std::to_string(positions.size()) +
                             " is not a multiple of 3 (triangles without indices)");
                }
                for (std::size_t i = 0; i < positions.size(); ++i)
                    indices.push_back(static_cast<std::uint32_t>(i));
            }
            std::uint32_t slot = default_slot;
            if (prim.material >= 0) {
                element(m_model.materials, prim.material, "material", where + ".material");
                slot = static_cast<std::uint32_t>(prim.material);
            }
            read_primitive_uvs(prim, where, positions.size(), base, out, all_uv0, all_uv1);
            if (!prim.targets.empty()) m_morph_targets = true;
            poly.positions.insert(poly.positions.end(), positions.begin(), positions.end());
            for (std::size_t t = 0; t < indices.size(); t += 3) {
                poly.faces.push_back({static_cast<std::uint32_t>(base + indices[t]),
                                      static_cast<std::uint32_t>(base + indices[t + 1]),
                                      static_cast<std::uint32_t>(base + indices[t + 2])});
                poly.face_slot.push_back(slot);
                poly.face_line.push_back(0);
            }
        }
        if (!all_uv0) out.texcoord0.clear();
        if (!all_uv1) out.texcoord1.clear();
        return out;
    }

    void read_primitive_uvs(const tg::Primitive& prim, const std::string& where, std::size_t count,
                            std::size_t base, GltfMesh& out, bool& all_uv0, bool& all_uv1) const {
        for (int set = 0; set < 2; ++set) {
            std::vector<Vec2>& target = set == 0 ? out.texcoord0 : out.texcoord1;
            bool& all = set == 0 ? all_uv0 : all_uv1;
            const std::string key = "TEXCOORD_" + std::to_string(set);
            const auto it = prim.attributes.find(key);
            if (it == prim.attributes.end()) {
                all = false;
                continue;
            }
            const std::vector<Vec2> uv =
                read_texcoords(it->second, where + ".attributes." + key, count);
            target.resize(base, Vec2::Zero());
            target.insert(target.end(), uv.begin(), uv.end());
        }
    }

    // A factor array of `n` numbers in [0, 1] (glTF's schema; tinygltf fills in the defaults).
    Eigen::VectorXd factors(const std::vector<double>& values, std::size_t n,
                            const std::string& where) const {
        if (values.size() != n) fail(where, "expected " + std::to_string(n) + " numbers");
        Eigen::VectorXd out(static_cast<Eigen::Index>(n));
        for (std::size_t i = 0; i < n; ++i) {
            if (!(values[i] >= 0.0 && values[i] <= 1.0)) {
                fail(where, "value " + number_text(values[i]) + " is outside [0, 1]");
            }
            out[static_cast<Eigen::Index>(i)] = values[i];
        }
        return out;
    }

    double unit_factor(double value, const std::string& where) const {
        if (!(value >= 0.0 && value <= 1.0)) {
            fail(where, "value " + number_text(value) + " is outside [0, 1]");
        }
        return value;
    }

    // Number `key` of extension object `ext` (at `where`), or nullopt when absent.
    std::optional<double> extension_number(const tg::Value& ext, const std::string& key,
                                           const std::string& where) const {
        if (!ext.IsObject()) fail(where, "expected an object");
        if (!ext.Has(key)) return std::nullopt;
        const tg::Value& v = ext.Get(key);
        if (!v.IsNumber() || !std::isfinite(v.GetNumberAsDouble())) {
            fail(where + "." + key, "expected a finite number");
        }
        return v.GetNumberAsDouble();
    }

    GltfMaterialFactors read_factors(const tg::Material& g, const std::string& where) const {
        GltfMaterialFactors f;
        const std::string pbr = where + ".pbrMetallicRoughness";
        f.base_color =
            factors(g.pbrMetallicRoughness.baseColorFactor, 4, pbr + ".baseColorFactor").head<3>();
        f.emissive = factors(g.emissiveFactor, 3, where + ".emissiveFactor");
        f.metallic = unit_factor(g.pbrMetallicRoughness.metallicFactor, pbr + ".metallicFactor");
        f.roughness = unit_factor(g.pbrMetallicRoughness.roughnessFactor, pbr + ".roughnessFactor");
        const std::string ext = where + ".extensions.";
        if (const auto it = g.extensions.find("KHR_materials_emissive_strength");
            it != g.extensions.end()) {
            const std::string w = ext + it->first;
            if (auto s = extension_number(it->second, "emissiveStrength", w)) {
                if (*s < 0.0) fail(w + ".emissiveStrength", "must not be negative");
                f.emissive_strength = *s;
            }
        }
        if (const auto it = g.extensions.find("KHR_materials_transmission");
            it != g.extensions.end()) {
            const std::string w = ext + it->first;
            if (auto t = extension_number(it->second, "transmissionFactor", w)) {
                f.transmission = unit_factor(*t, w + ".transmissionFactor");
            }
        }
        if (const auto it = g.extensions.find("KHR_materials_ior"); it != g.extensions.end()) {
            const std::string w = ext + it->first;
            f.ior = extension_number(it->second, "ior", w);
            if (f.ior && !(*f.ior >= 1.0)) {
                fail(w + ".ior", "ior " + number_text(*f.ior) + " is below 1 (not supported)");
            }
        }
        return f;
    }

    // Maps glTF material `index` to radbake's (docs/scene-format.md); `dropped` receives the
    // names of what the mapping could not keep.
    Material map_material(std::size_t index, std::vector<std::string>& dropped) const {
        const tg::Material& g = m_model.materials[index];
        const std::string where = at("materials", index);
        if (std::optional<Material> own = radbake_material(g, where)) return *own;
        const GltfMaterialFactors f = read_factors(g, where);
        if (!(f.emissive * f.emissive_strength).allFinite()) {
            fail(where, "emission is not finite");
        }
        Material m = material_from_gltf(f, dropped);
        m.name = g.name.empty() ? where : g.name;
        add_dropped_features(g, dropped);
        read_textures(g, where, m, dropped);
        return m;
    }

    // baseColorTexture and emissiveTexture of a diffuse material, when the texture reads
    // TEXCOORD_0; the image is a file next to the model (an external uri) or embedded (a
    // bufferView of a .glb, or a data: URI). The factor (the clamped base colour, the emission)
    // becomes the map's scale, and the sampler's wrapS and minFilter pick wrap mode and filter
    // (docs/textures.md).
    void read_textures(const tg::Material& g, const std::string& where, Material& m,
                       std::vector<std::string>& dropped) const {
        struct Slot {
            const char* name;
            const tg::TextureInfo& info;
            TextureMap& map;
            Rgb scale;
        };
        const Slot slots[] = {{"baseColorTexture", g.pbrMetallicRoughness.baseColorTexture,
                               m.reflectance_map, m.reflectance},
                              {"emissiveTexture", g.emissiveTexture, m.emission_map, m.emission}};
        for (const Slot& slot : slots) {
            if (slot.info.index < 0) continue;
            const std::string key = where + "." + slot.name;
            const tg::Texture& texture =
                element(m_model.textures, slot.info.index, "texture", key + ".index");
            const tg::Image* image =
                texture.source >= 0 &&
                        static_cast<std::size_t>(texture.source) < m_model.images.size()
                    ? &m_model.images[static_cast<std::size_t>(texture.source)]
                    : nullptr;
            const bool external =
                image != nullptr && !image->uri.empty() && image->uri.rfind("data:", 0) != 0;
            if (m.type != MaterialType::diffuse || slot.info.texCoord != 0 || image == nullptr) {
                dropped.push_back(std::string(slot.name) + (m.type != MaterialType::diffuse ? ""
                                                            : slot.info.texCoord != 0
                                                                ? " (not TEXCOORD_0)"
                                                                : " (no image)"));
                continue;
            }
            const std::string image_key = "images[" + std::to_string(texture.source) + "]";
            // An image in a bufferView: the view checked against its buffer (its own message).
            const std::span<const unsigned char> embedded =
                external || image->bufferView < 0
                    ? std::span<const unsigned char>(image->image)
                    : view_bytes(image->bufferView, key + " (" + image_key + ")");
            try {
                if (external) {
                    slot.map.file = m_path.parent_path() / image->uri;
                    slot.map.texture = m_textures.get(slot.map.file);
                } else {
                    slot.map.file = m_path.string() + ": " + image_key;
                    slot.map.texture = m_textures.get_encoded(slot.map.file.string(), embedded);
                }
            } catch (const InputError& e) {
                fail(key, e.what());
            }
            slot.map.scale = slot.scale;
            if (texture.sampler >= 0 &&
                static_cast<std::size_t>(texture.sampler) < m_model.samplers.size()) {
                const tg::Sampler& sampler = m_model.samplers[texture.sampler];
                if (sampler.wrapS == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE)
                    slot.map.wrap = TextureWrap::clamp;
                if (sampler.minFilter == TINYGLTF_TEXTURE_FILTER_NEAREST)
                    slot.map.filter = TextureFilter::nearest;
                if (sampler.minFilter == TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR)
                    slot.map.filter = TextureFilter::trilinear;
            }
        }
        const std::string problem = settle_texture_maps(m);
        if (!problem.empty()) fail(where, problem);
    }

    // radbake's own baked.glb (asset.extras.format "radbake baked.glb") shows its materials
    // unlit, with the baked light as base colour; their true reflectance and emitted radiance
    // are in the material's extras (radiosity/gltf_writer.cpp), which are read instead.
    std::optional<Material> radbake_material(const tg::Material& g,
                                             const std::string& where) const {
        const tg::Value& asset = m_model.asset.extras;
        if (!asset.IsObject() || !asset.Has("format") || !asset.Get("format").IsString() ||
            asset.Get("format").Get<std::string>() != "radbake baked.glb")
            return std::nullopt;
        if (!g.extras.IsObject() || !g.extras.Has("reflectance")) return std::nullopt;
        const auto rgb = [&](const char* key) {
            Rgb out = Rgb::Zero();
            if (!g.extras.Has(key)) return out;
            const tg::Value& v = g.extras.Get(key);
            const std::string w = where + ".extras." + key;
            if (!v.IsArray() || v.ArrayLen() != 3) fail(w, "expected 3 numbers");
            for (int c = 0; c < 3; ++c) {
                const tg::Value& x = v.Get(c);
                if (!x.IsNumber() || !std::isfinite(x.GetNumberAsDouble()) ||
                    x.GetNumberAsDouble() < 0)
                    fail(w, "expected 3 finite numbers, not negative");
                out[c] = static_cast<float>(x.GetNumberAsDouble());
            }
            return out;
        };
        Material m;
        m.type = MaterialType::diffuse;
        m.reflectance = rgb("reflectance");
        if ((m.reflectance >= 1.0f).any())
            fail(where + ".extras.reflectance", "diffuse reflectance must be below 1");
        m.emission = rgb("emitted_radiance");
        // The writer names a material of a lightmap page "<name> (lightmap N)".
        m.name = g.name.substr(0, g.name.rfind(" (lightmap "));
        if (m.name.empty()) m.name = where;
        return m;
    }

    static void add_dropped_features(const tg::Material& g, std::vector<std::string>& dropped) {
        const auto& pbr = g.pbrMetallicRoughness;
        if (pbr.metallicRoughnessTexture.index >= 0) dropped.push_back("metallicRoughnessTexture");
        if (g.normalTexture.index >= 0) dropped.push_back("normalTexture");
        if (g.occlusionTexture.index >= 0) dropped.push_back("occlusionTexture");
        if (!g.alphaMode.empty() && g.alphaMode != "OPAQUE")
            dropped.push_back("alphaMode " + g.alphaMode);
        for (const auto& [name, value] : g.extensions) {
            if (name == "KHR_materials_emissive_strength" || name == "KHR_materials_ior") continue;
            if (name == "KHR_materials_transmission") {
                if (value.IsObject() && value.Has("transmissionTexture"))
                    dropped.push_back("transmissionTexture");
                continue;
            }
            dropped.push_back(name);
        }
    }

    void warn_dropped_materials(const GltfModel& out) {
        std::vector<bool> used(m_model.materials.size(), false);
        for (const GltfInstance& instance : out.instances) {
            for (const std::uint32_t slot : out.meshes[instance.mesh].polygons.face_slot) {
                if (slot < used.size()) used[slot] = true;
            }
        }
        for (std::size_t i = 0; i < used.size(); ++i) {
            if (!used[i] || m_dropped[i].empty()) continue;
            std::string list;
            for (const std::string& d : m_dropped[i]) list += (list.empty() ? "" : ", ") + d;
            const Material& m = out.materials[i];
            const char* type = m.type == MaterialType::diffuse  ? "diffuse"
                               : m.type == MaterialType::mirror ? "mirror"
                                                                : "dielectric";
            warn(at("materials", i) + " " + in_quotes(m.name) + ": read as " + type + "; dropped " +
                 list);
        }
    }

    // parent_from_node of nodes[index]: its matrix, else T * R * S (glTF 2.0, 3.5.3).
    Eigen::Affine3d node_transform(std::size_t index) const {
        const tg::Node& n = m_model.nodes[index];
        const std::string where = at("nodes", index);
        const auto finite = [&](const std::vector<double>& v, std::size_t size,
                                const std::string& key) {
            if (v.size() != size)
                fail(where + "." + key, "expected " + std::to_string(size) + " numbers");
            for (double x : v) {
                if (!std::isfinite(x)) fail(where + "." + key, "is not finite");
            }
        };
        Eigen::Affine3d t = Eigen::Affine3d::Identity();
        if (!n.matrix.empty()) {  // tinygltf reads no TRS beside a matrix: the matrix wins
            finite(n.matrix, 16, "matrix");
            const Eigen::Matrix4d m =
                Eigen::Map<const Eigen::Matrix4d>(n.matrix.data());  // column-major
            if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
                fail(where + ".matrix", "is not affine (its last row is not 0 0 0 1)");
            }
            t.matrix() = m;
            return t;
        }
        if (!n.translation.empty()) {
            finite(n.translation, 3, "translation");
            t.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
        }
        if (!n.rotation.empty()) {
            finite(n.rotation, 4, "rotation");
            // glTF's quaternion is (x, y, z, w); Eigen's constructor takes w first.
            Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
            if (q.norm() < 1e-12) fail(where + ".rotation", "quaternion is zero");
            t.rotate(q.normalized());
        }
        if (!n.scale.empty()) {
            finite(n.scale, 3, "scale");
            t.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
        }
        return t;
    }

    std::vector<int> root_nodes(bool& from_scene) const {
        from_scene = !m_model.scenes.empty();
        if (from_scene) {
            const int s = m_model.defaultScene >= 0 ? m_model.defaultScene : 0;
            const tg::Scene& scene = element(m_model.scenes, s, "scene", "scene");
            return scene.nodes;
        }
        std::vector<bool> is_child(m_model.nodes.size(), false);
        for (const tg::Node& n : m_model.nodes) {
            for (int c : n.children) {
                if (c >= 0 && static_cast<std::size_t>(c) < is_child.size()) is_child[c] = true;
            }
        }
        std::vector<int> roots;
        for (std::size_t i = 0; i < is_child.size(); ++i) {
            if (!is_child[i]) roots.push_back(static_cast<int>(i));
        }
        return roots;
    }

    // Depth-first over the scene's nodes with an explicit stack (a deep hierarchy cannot
    // overflow the call stack); glTF nodes form a forest, so reaching a node twice is an error.
    void traverse(GltfModel& out) {
        bool from_scene = false;
        const std::vector<int> roots = root_nodes(from_scene);
        const std::string scene_where =
            from_scene ? at("scenes", static_cast<std::size_t>(std::max(m_model.defaultScene, 0))) +
                             ".nodes"
                       : "nodes";
        struct Pending {
            int node;
            Eigen::Affine3d model_from_parent;
            std::string where;
        };
        std::vector<Pending> stack;
        for (std::size_t i = roots.size(); i-- > 0;) {
            stack.push_back({roots[i], Eigen::Affine3d::Identity(), at(scene_where, i)});
        }
        std::vector<bool> visited(m_model.nodes.size(), false);
        while (!stack.empty()) {
            const Pending p = std::move(stack.back());
            stack.pop_back();
            element(m_model.nodes, p.node, "node", p.where);
            const auto index = static_cast<std::size_t>(p.node);
            if (visited[index]) {
                fail(p.where, "node " + std::to_string(p.node) +
                                  " is reached twice (nodes must form a tree)");
            }
            visited[index] = true;
            const tg::Node& n = m_model.nodes[index];
            const Eigen::Affine3d model_from_node = p.model_from_parent * node_transform(index);
            visit_node(index, model_from_node, out);
            const std::string node_where = at("nodes", index);
            for (std::size_t c = n.children.size(); c-- > 0;) {
                stack.push_back({n.children[c], model_from_node, at(node_where + ".children", c)});
            }
        }
    }

    void visit_node(std::size_t index, const Eigen::Affine3d& model_from_node, GltfModel& out) {
        const tg::Node& n = m_model.nodes[index];
        const std::string where = at("nodes", index);
        if (n.skin >= 0 && !m_warned_skin) {
            warn("skins are ignored (skinned meshes are drawn unposed)");
            m_warned_skin = true;
        }
        if (n.mesh >= 0) {
            element(m_model.meshes, n.mesh, "mesh", where + ".mesh");
            GltfInstance instance;
            instance.mesh = static_cast<std::uint32_t>(n.mesh);
            instance.model_from_mesh = model_from_node;
            instance.name = n.name.empty() ? where : n.name;
            out.instances.push_back(std::move(instance));
        }
        if (n.camera >= 0) {
            const tg::Camera& c = element(m_model.cameras, n.camera, "camera", where + ".camera");
            if (c.type != "perspective") {
                if (!m_warned_camera) {
                    warn(at("cameras", static_cast<std::size_t>(n.camera)) + ": " + c.type +
                         " camera ignored (radbake reads perspective cameras)");
                    m_warned_camera = true;
                }
            } else if (!out.camera) {
                out.camera = camera(c, static_cast<std::size_t>(n.camera), model_from_node, where);
            }
        }
    }

    // The glTF camera looks down its node's -Z axis with +Y up (glTF 2.0, 3.10.1).
    GltfCamera camera(const tg::Camera& c, std::size_t camera_index,
                      const Eigen::Affine3d& model_from_node, const std::string& node_where) const {
        const std::string where = at("cameras", camera_index) + ".perspective";
        const double yfov = c.perspective.yfov;
        if (!(yfov > 0.0 && yfov < 3.14159265358979323846)) {
            fail(where + ".yfov", "must be between 0 and pi radians");
        }
        GltfCamera out;
        out.fov_y_degrees = static_cast<float>(yfov * 180.0 / 3.14159265358979323846);
        if (c.perspective.aspectRatio != 0.0) {
            if (!(c.perspective.aspectRatio > 0.0) || !std::isfinite(c.perspective.aspectRatio)) {
                fail(where + ".aspectRatio", "must be positive");
            }
            out.aspect_ratio = c.perspective.aspectRatio;
        }
        const Eigen::Vector3d position = model_from_node.translation();
        const Eigen::Vector3d forward = model_from_node.linear() * Eigen::Vector3d(0, 0, -1);
        const Eigen::Vector3d up = model_from_node.linear() * Eigen::Vector3d(0, 1, 0);
        if (!(forward.norm() > 0.0) || !(forward.normalized().cross(up).norm() > 1e-6)) {
            fail(node_where, "the camera's transform is degenerate");
        }
        out.position = position.cast<float>();
        out.look_at = (position + forward.normalized()).cast<float>();
        out.up = up.normalized().cast<float>();
        out.source = m_file + ": " + node_where;
        return out;
    }

    std::filesystem::path m_path;
    std::string m_file;
    const tg::Model& m_model;
    std::vector<std::vector<std::string>> m_dropped;  // per material
    mutable TextureCache m_textures;  // a cache: mapping materials stays logically const
    std::vector<std::string> m_warnings;
    bool m_morph_targets = false;
    bool m_warned_skin = false;
    bool m_warned_camera = false;
};

// The JSON text of a .gltf, or of a .glb's first chunk; empty if the file is neither.
std::string gltf_json_text(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0) return bytes;
    const std::uint32_t length =
        load<std::uint32_t>(reinterpret_cast<const unsigned char*>(bytes.data()) + 12);
    if (bytes.compare(16, 4, "JSON") != 0 || length > bytes.size() - 20) return {};
    return bytes.substr(20, length);
}

// tinygltf refuses a primitive's `indices` accessor that does not exist, or whose bufferView
// does not, with a message naming no primitive ("primitive indices accessor out of bounds").
// This pass finds that primitive first so that the error carries its glTF path; it says nothing
// about anything else (tinygltf and GltfParser check the rest).
void check_index_accessors(const std::filesystem::path& path) {
    const nlohmann::json doc = nlohmann::json::parse(gltf_json_text(path), nullptr, false);
    if (!doc.is_object() || !doc.contains("meshes") || !doc["meshes"].is_array()) return;
    const nlohmann::json empty = nlohmann::json::array();
    const nlohmann::json& accessors =
        doc.contains("accessors") && doc["accessors"].is_array() ? doc["accessors"] : empty;
    const std::size_t views = doc.contains("bufferViews") && doc["bufferViews"].is_array()
                                  ? doc["bufferViews"].size()
                                  : 0;
    const auto fail = [&](const std::string& where, const std::string& message) {
        throw InputError(path.string() + ": " + where + ": " + message);
    };
    for (std::size_t m = 0; m < doc["meshes"].size(); ++m) {
        const nlohmann::json& mesh = doc["meshes"][m];
        if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array())
            continue;
        for (std::size_t p = 0; p < mesh["primitives"].size(); ++p) {
            const nlohmann::json& prim = mesh["primitives"][p];
            if (!prim.is_object() || !prim.contains("indices") ||
                !prim["indices"].is_number_integer())
                continue;
            const std::string where = at(at("meshes", m) + ".primitives", p) + ".indices";
            const auto index = prim["indices"].get<std::int64_t>();
            if (index < 0 || static_cast<std::size_t>(index) >= accessors.size()) {
                fail(where, "accessor " + std::to_string(index) + " does not exist (" +
                                std::to_string(accessors.size()) + " accessors)");
            }
            const nlohmann::json& a = accessors[static_cast<std::size_t>(index)];
            const std::string name = at("accessors", static_cast<std::size_t>(index));
            if (!a.is_object() || !a.contains("bufferView")) {
                fail(where, name + " has no bufferView (not supported)");
            }
            if (!a["bufferView"].is_number_integer()) {
                fail(where + " (" + name + ")", "bufferView is not an integer");
            }
            const auto view = a["bufferView"].get<std::int64_t>();
            if (view < 0 || static_cast<std::size_t>(view) >= views) {
                fail(where + " (" + name + ")", "bufferView " + std::to_string(view) +
                                                    " does not exist (" + std::to_string(views) +
                                                    " bufferViews)");
            }
        }
    }
}

}  // namespace

GltfModel read_gltf(const std::filesystem::path& path) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(file + ": cannot open file");
    check_index_accessors(path);
    tg::TinyGLTF loader;
    loader.SetImageLoader(&keep_image_bytes, nullptr);
    tg::Model model;
    std::string error, warning;
    bool ok = false;
    try {
        ok = lower_extension(path) == ".glb"
                 ? loader.LoadBinaryFromFile(&model, &error, &warning, file)
                 : loader.LoadASCIIFromFile(&model, &error, &warning, file);
    } catch (const std::exception& e) {
        throw InputError(file + ": cannot parse glTF: " + one_line(e.what()));
    }
    if (!ok) {
        const std::string why = one_line(error);
        throw InputError(file + ": " + (why.empty() ? "cannot parse glTF" : why));
    }
    GltfModel out = GltfParser(path, model).parse();
    if (const std::string w = one_line(warning); !w.empty()) {
        out.warnings.insert(out.warnings.begin(), file + ": " + w);
    }
    return out;
}

}  // namespace radbake::mesh
