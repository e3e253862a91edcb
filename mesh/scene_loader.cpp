#include "mesh/scene_loader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include "mesh/errors.h"
#include "mesh/line_reader.h"
#include "mesh/model_reader.h"
#include "mesh/obj_reader.h"

namespace radbake::mesh {
namespace {

// ordered_json keeps the file's key order, so materials get indices in the order they are written.
using Json = nlohmann::ordered_json;
using Affine = Eigen::Affine3d;

constexpr float k_default_grey = 0.8f;
constexpr float k_model_fov_y_degrees = 40.0f;
constexpr int k_default_image_size = 256;

std::string join(std::initializer_list<std::string_view> words) {
    std::string out;
    for (std::string_view w : words) {
        if (!out.empty()) out += ", ";
        out += w;
    }
    return out;
}

// Reads and checks JSON values; every error names the scene file and the key path of the value
// ("objects[2].transform.scale").
class JsonChecker {
public:
    explicit JsonChecker(std::string file) : m_file(std::move(file)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& message) const {
        throw InputError(m_file + ": " + (key.empty() ? "" : key + ": ") + message);
    }

    void expect_object(const Json& j, const std::string& key) const {
        if (!j.is_object()) fail(key, "expected an object, got " + type_of(j));
    }

    void check_keys(const Json& j, const std::string& key,
                    std::initializer_list<std::string_view> allowed) const {
        expect_object(j, key);
        for (const auto& item : j.items()) {
            if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
                fail(child(key, item.key()), "unknown key (expected one of: " + join(allowed) + ")");
            }
        }
    }

    double number(const Json& j, const std::string& key) const {
        if (!j.is_number()) fail(key, "expected a number, got " + type_of(j));
        const double v = j.get<double>();
        if (!std::isfinite(v) || std::abs(v) > std::numeric_limits<float>::max()) {
            fail(key, "number is not finite in single precision");
        }
        return v;
    }

    int positive_int(const Json& j, const std::string& key) const {
        if (!j.is_number_integer()) fail(key, "expected a positive integer, got " + type_of(j));
        const auto v = j.get<std::int64_t>();
        if (v <= 0 || v > 1 << 20) fail(key, "must be a positive integer up to 1048576");
        return static_cast<int>(v);
    }

    Eigen::Vector3d vec3(const Json& j, const std::string& key) const {
        if (!j.is_array() || j.size() != 3) {
            fail(key, "expected an array of 3 numbers, got " + describe(j));
        }
        Eigen::Vector3d v;
        for (int a = 0; a < 3; ++a) v[a] = number(j[a], key + "[" + std::to_string(a) + "]");
        return v;
    }

    /// An RGB value: one number (grey) or [r, g, b].
    Rgb rgb(const Json& j, const std::string& key) const {
        if (j.is_number()) return Rgb::Constant(static_cast<float>(number(j, key)));
        if (!j.is_array() || j.size() != 3) {
            fail(key, "expected a number or an array of 3 numbers, got " + describe(j));
        }
        return vec3(j, key).cast<float>().array();
    }

    std::string string(const Json& j, const std::string& key) const {
        if (!j.is_string()) fail(key, "expected a string, got " + type_of(j));
        return j.get<std::string>();
    }

    static std::string child(const std::string& key, std::string_view name) {
        return key.empty() ? std::string(name) : key + "." + std::string(name);
    }
    static std::string index(const std::string& key, std::size_t i) {
        return key + "[" + std::to_string(i) + "]";
    }

    const std::string& file() const { return m_file; }

private:
    static std::string type_of(const Json& j) { return j.is_null() ? "null" : j.type_name(); }
    static std::string describe(const Json& j) {
        if (j.is_array()) return "an array of " + std::to_string(j.size());
        return type_of(j);
    }
    std::string m_file;
};

std::string format_rgb(const Rgb& c) {
    std::ostringstream s;
    s << "[" << c[0] << ", " << c[1] << ", " << c[2] << "]";
    return s.str();
}

// Checks a material against the ranges of DESIGN.md; `fail` gets the offending key and message.
template <class Fail>
void validate_material(const Material& m, const Fail& fail) {
    if (m.type == MaterialType::diffuse) {
        if ((m.reflectance < 0.0f).any() || (m.reflectance >= 1.0f).any()) {
            fail("reflectance", "diffuse reflectance " + format_rgb(m.reflectance) +
                                    " is outside [0, 1)");
        }
    } else if (m.type == MaterialType::mirror) {
        if ((m.reflectance < 0.0f).any() || (m.reflectance > 1.0f).any()) {
            fail("reflectance", "mirror reflectance " + format_rgb(m.reflectance) +
                                    " is outside [0, 1]");
        }
    }
    if ((m.emission < 0.0f).any()) {
        fail("emission", "emission " + format_rgb(m.emission) + " is negative");
    }
    if (m.type == MaterialType::dielectric && !(m.ior > 0.0f)) {
        fail("ior", "ior must be positive");
    }
}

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
    std::set<std::string> m_taken;
    std::optional<std::uint32_t> m_default;
};

std::string canonical_key(const std::filesystem::path& p) {
    std::error_code ec;
    const auto c = std::filesystem::weakly_canonical(p, ec);
    return ec ? p.lexically_normal().string() : c.string();
}

// Builds the scene: materials, then meshes and spheres in world space.
class SceneBuilder {
public:
    explicit SceneBuilder(Scene& scene) : m_scene(scene), m_materials(scene.materials) {}

    MaterialTable& materials() { return m_materials; }

    /// Adds one model as a TriangleMesh named `name`; `material` overrides its MTL materials.
    void add_model(const PolygonModel& model, const std::string& name, const Affine& world,
                   std::optional<std::uint32_t> material) {
        std::vector<std::uint32_t> slot_material(model.material_names.size(), 0);
        for (std::size_t s = 0; s < model.material_names.size(); ++s) {
            slot_material[s] = material ? *material : resolve_slot(model, s);
        }

        TriangleMesh mesh;
        mesh.name = name;
        // Fan triangulation (v0, vk, vk+1) keeps the polygon's winding. A face with a repeated
        // corner, or whose triangles all have zero area, is degenerate and dropped as a whole;
        // a zero-area fan triangle of an otherwise valid polygon covers nothing and is left out.
        std::size_t degenerate = 0;
        std::vector<std::array<std::uint32_t, 3>> triangles;
        std::vector<std::uint32_t> triangle_material;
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
                triangle_material.push_back(slot_material[model.face_slot[f]]);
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
            const Eigen::Vector3d p = world * model.positions[v].cast<double>();
            const Point3 q = p.cast<float>();
            if (!q.allFinite()) {
                throw InputError(model.path.string() + ": vertex " + std::to_string(v + 1) +
                                 " is not finite after the object's transform");
            }
            mesh.positions.push_back(q);
        }
        // A mirroring transform (negative determinant) reverses the winding; swapping two
        // corners turns it back, so front faces stay front.
        const bool flip = world.linear().determinant() < 0.0;
        for (const auto& tri : triangles) {
            std::array<std::uint32_t, 3> t{remap[tri[0]], remap[tri[1]], remap[tri[2]]};
            if (flip) std::swap(t[1], t[2]);
            mesh.triangles.push_back(t);
        }
        mesh.face_material = std::move(triangle_material);
        if (mesh.triangles.empty()) {
            m_scene.warnings.push_back(model.path.string() + ": no faces to render");
        }
        m_scene.meshes.push_back(std::move(mesh));
    }

    void add_sphere(Sphere s) { m_scene.spheres.push_back(std::move(s)); }

private:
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
                it = m_mtl_cache.emplace(key, read_mtl(library)).first;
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

    Scene& m_scene;
    MaterialTable m_materials;
    std::map<std::string, std::vector<MtlMaterial>> m_mtl_cache;
};

std::string read_text(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        throw InputError(path.string() + ": cannot open: no such file");
    }
    if (std::filesystem::is_directory(path, ec)) {
        throw InputError(path.string() + ": cannot open: is a directory");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open: permission denied or unreadable");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return std::move(buffer).str();
}

// "file:line:column" of the 0-based byte `offset` of `text`.
std::string text_position(const std::string& file, const std::string& text, std::size_t offset) {
    offset = std::min(offset, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < offset; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

// nlohmann's what() is "[json.exception.<kind>.<id>] <message>"; keep the message, on one line.
std::string json_message(const std::string& what) {
    std::string why = what;
    if (why.rfind("[json.exception.", 0) == 0) {
        if (const std::size_t close = why.find("] "); close != std::string::npos) {
            why = why.substr(close + 2);
        }
    }
    std::replace(why.begin(), why.end(), '\n', ' ');
    return why;
}

// JSON allows a key twice in one object and nlohmann keeps the last; a scene with a repeated key
// is almost certainly a mistake, so the parser callback rejects it, naming its key path.
class DuplicateKeyCheck {
public:
    explicit DuplicateKeyCheck(const std::string& file) : m_file(file) {}

    bool operator()(int, nlohmann::json::parse_event_t event, const Json& parsed) {
        using Event = nlohmann::json::parse_event_t;
        switch (event) {
            case Event::object_start:
            case Event::array_start:
                count_element();
                m_frames.push_back(Frame{event == Event::array_start, 0, {}, {}});
                break;
            case Event::object_end:
            case Event::array_end:
                if (!m_frames.empty()) m_frames.pop_back();
                break;
            case Event::key: {
                Frame& top = m_frames.back();
                top.key = parsed.get<std::string>();
                if (!top.keys.insert(top.key).second) {
                    throw InputError(m_file + ": " + path() + ": duplicate key");
                }
                break;
            }
            case Event::value:
                count_element();
                break;
        }
        return true;
    }

private:
    struct Frame {
        bool is_array;
        std::size_t count;
        std::string key;
        std::set<std::string> keys;
    };

    void count_element() {
        if (!m_frames.empty() && m_frames.back().is_array) ++m_frames.back().count;
    }

    std::string path() const {
        std::string out;
        for (const Frame& f : m_frames) {
            if (f.is_array) {
                out += "[" + std::to_string(f.count == 0 ? 0 : f.count - 1) + "]";
            } else {
                out += (out.empty() ? "" : ".") + f.key;
            }
        }
        return out;
    }

    std::string m_file;
    std::vector<Frame> m_frames;
};

Json parse_json(const std::string& text, const std::string& file) {
    try {
        return Json::parse(text, DuplicateKeyCheck(file));
    } catch (const Json::parse_error& e) {
        // nlohmann reports the byte index (1-based) of the last character it read.
        const std::size_t offset = e.byte == 0 ? 0 : e.byte - 1;
        std::string why = json_message(e.what());
        // The message repeats nlohmann's own position: "parse error at line L, column C: ...".
        if (why.rfind("parse error", 0) == 0) {
            if (const std::size_t colon = why.find(": "); colon != std::string::npos) {
                why = why.substr(colon + 2);
            }
        }
        throw InputError(text_position(file, text, offset) + ": " + why);
    } catch (const Json::out_of_range& e) {
        // A number too large for a double ("number overflow parsing '1e999'") carries no byte
        // offset: locate the literal it quotes.
        const std::string why = json_message(e.what());
        const std::size_t open = why.find('\''), close = why.rfind('\'');
        if (open != std::string::npos && close > open) {
            const std::size_t at = text.find(why.substr(open + 1, close - open - 1));
            if (at != std::string::npos) {
                throw InputError(text_position(file, text, at) + ": " + why);
            }
        }
        throw InputError(file + ": " + why);
    }
}

Material parse_material(const JsonChecker& in, const std::string& name, const Json& j,
                        const std::string& key) {
    in.expect_object(j, key);
    if (!j.contains("type")) in.fail(key, "missing \"type\" (diffuse, mirror or dielectric)");
    const std::string type = in.string(j["type"], in.child(key, "type"));
    Material m;
    m.name = name;
    if (type == "diffuse") {
        in.check_keys(j, key, {"type", "reflectance", "emission"});
        m.type = MaterialType::diffuse;
        if (!j.contains("reflectance")) in.fail(key, "missing \"reflectance\"");
        m.reflectance = in.rgb(j["reflectance"], in.child(key, "reflectance"));
        if (j.contains("emission")) m.emission = in.rgb(j["emission"], in.child(key, "emission"));
    } else if (type == "mirror") {
        in.check_keys(j, key, {"type", "reflectance"});
        m.type = MaterialType::mirror;
        m.reflectance =
            j.contains("reflectance") ? in.rgb(j["reflectance"], in.child(key, "reflectance"))
                                      : Rgb::Ones();
    } else if (type == "dielectric") {
        in.check_keys(j, key, {"type", "ior"});
        m.type = MaterialType::dielectric;
        m.reflectance = Rgb::Ones();
        m.ior = j.contains("ior") ? static_cast<float>(in.number(j["ior"], in.child(key, "ior")))
                                  : 1.5f;
    } else {
        in.fail(in.child(key, "type"),
                "unknown material type " + in_quotes(type) + " (expected diffuse, mirror or dielectric)");
    }
    validate_material(m, [&](const std::string& field, const std::string& message) {
        in.fail(in.child(key, field), message);
    });
    return m;
}

Camera parse_camera(const JsonChecker& in, const Json& j) {
    const std::string key = "camera";
    in.check_keys(j, key, {"position", "look_at", "up", "fov_y", "width", "height"});
    for (const char* required : {"position", "look_at", "fov_y"}) {
        if (!j.contains(required)) in.fail(key, std::string("missing \"") + required + "\"");
    }
    Camera c;
    c.position = in.vec3(j["position"], "camera.position").cast<float>();
    c.look_at = in.vec3(j["look_at"], "camera.look_at").cast<float>();
    if (j.contains("up")) c.up = in.vec3(j["up"], "camera.up").cast<float>();
    c.fov_y_degrees = static_cast<float>(in.number(j["fov_y"], "camera.fov_y"));
    c.width = j.contains("width") ? in.positive_int(j["width"], "camera.width")
                                  : k_default_image_size;
    c.height = j.contains("height") ? in.positive_int(j["height"], "camera.height")
                                    : k_default_image_size;
    if (!(c.fov_y_degrees > 0.0f && c.fov_y_degrees < 180.0f)) {
        in.fail("camera.fov_y", "must be between 0 and 180 degrees");
    }
    const Vec3 forward = c.look_at - c.position;
    if (forward.norm() == 0.0f) in.fail("camera.look_at", "equals camera.position");
    if (forward.normalized().cross(c.up).norm() < 1e-6f) {
        in.fail("camera.up", "is zero or parallel to the view direction");
    }
    return c;
}

// Parses a "transform" object: scale, then rotate, then translate (object_from_local order
// T * R * S, whatever the order of the keys).
Affine parse_transform(const JsonChecker& in, const Json& j, const std::string& key) {
    in.check_keys(j, key, {"translate", "rotate", "scale"});
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();
    if (j.contains("scale")) {
        const std::string k = in.child(key, "scale");
        const Json& s = j["scale"];
        scale = s.is_number() ? Eigen::Vector3d::Constant(in.number(s, k)) : in.vec3(s, k);
        if ((scale.array() == 0.0).any()) in.fail(k, "scale must not be zero");
    }
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
    if (j.contains("rotate")) {
        const std::string k = in.child(key, "rotate");
        const Json& r = j["rotate"];
        in.check_keys(r, k, {"axis", "degrees", "quaternion"});
        if (r.contains("quaternion")) {
            if (r.contains("axis") || r.contains("degrees")) {
                in.fail(k, "give either \"quaternion\" or \"axis\" and \"degrees\", not both");
            }
            const std::string qk = in.child(k, "quaternion");
            const Json& q = r["quaternion"];
            if (!q.is_array() || q.size() != 4) in.fail(qk, "expected [w, x, y, z]");
            double wxyz[4];
            for (int i = 0; i < 4; ++i) wxyz[i] = in.number(q[i], in.index(qk, i));
            rotation = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
            if (rotation.norm() < 1e-12) in.fail(qk, "quaternion is zero");
            rotation.normalize();
        } else {
            if (!r.contains("axis") || !r.contains("degrees")) {
                in.fail(k, "needs \"axis\" and \"degrees\", or \"quaternion\"");
            }
            const Eigen::Vector3d axis = in.vec3(r["axis"], in.child(k, "axis"));
            if (axis.norm() < 1e-12) in.fail(in.child(k, "axis"), "axis is zero");
            const double degrees = in.number(r["degrees"], in.child(k, "degrees"));
            rotation = Eigen::AngleAxisd(degrees * 3.14159265358979323846 / 180.0, axis.normalized());
        }
    }
    Eigen::Vector3d translate = Eigen::Vector3d::Zero();
    if (j.contains("translate")) translate = in.vec3(j["translate"], in.child(key, "translate"));
    Affine t = Affine::Identity();
    t.translate(translate);
    t.rotate(rotation);
    t.scale(scale);
    return t;
}

class JsonSceneLoader {
public:
    JsonSceneLoader(const std::filesystem::path& path, Scene& scene)
        : m_path(path), m_in(path.string()), m_builder(scene), m_scene(scene) {}

    void load() {
        const Json root = parse_json(read_text(m_path), m_in.file());
        m_in.check_keys(root, "", {"camera", "materials", "objects"});
        if (root.contains("materials")) {
            const Json& materials = root["materials"];
            m_in.expect_object(materials, "materials");
            for (const auto& item : materials.items()) {
                m_builder.materials().add_named(parse_material(
                    m_in, item.key(), item.value(), "materials." + item.key()));
            }
        }
        if (!root.contains("objects")) m_in.fail("", "missing \"objects\"");
        parse_objects(root["objects"], "objects", Affine::Identity());
        if (root.contains("camera")) {
            m_scene.camera = parse_camera(m_in, root["camera"]);
            m_has_camera = true;
        }
    }

    bool has_camera() const { return m_has_camera; }

private:
    void parse_objects(const Json& list, const std::string& key, const Affine& parent) {
        if (!list.is_array()) m_in.fail(key, "expected an array of objects");
        for (std::size_t i = 0; i < list.size(); ++i) {
            parse_object(list[i], m_in.index(key, i), parent);
        }
    }

    void parse_object(const Json& j, const std::string& key, const Affine& parent) {
        m_in.expect_object(j, key);
        const int kinds = int(j.contains("mesh")) + int(j.contains("sphere")) +
                          int(j.contains("group"));
        if (kinds != 1) {
            m_in.fail(key, "an object needs exactly one of \"mesh\", \"sphere\" or \"group\"");
        }
        Affine world = parent;
        if (j.contains("transform")) {
            world = parent * parse_transform(m_in, j["transform"], m_in.child(key, "transform"));
        }
        if (j.contains("group")) {
            m_in.check_keys(j, key, {"group", "transform"});
            parse_objects(j["group"], m_in.child(key, "group"), world);
        } else if (j.contains("mesh")) {
            m_in.check_keys(j, key, {"mesh", "material", "transform"});
            parse_mesh(j, key, world);
        } else {
            m_in.check_keys(j, key, {"sphere", "material", "transform"});
            parse_sphere(j, key, world);
        }
    }

    std::uint32_t material_ref(const Json& j, const std::string& key) {
        const std::string name = m_in.string(j, key);
        const auto index = m_builder.materials().find_named(name);
        if (!index) {
            m_in.fail(key, "unknown material " + in_quotes(name) + " (defined: " +
                               m_builder.materials().named_list() + ")");
        }
        return *index;
    }

    void parse_mesh(const Json& j, const std::string& key, const Affine& world) {
        const std::string mesh_key = m_in.child(key, "mesh");
        const std::string file = m_in.string(j["mesh"], mesh_key);
        if (file.empty()) m_in.fail(mesh_key, "empty file name");
        std::optional<std::uint32_t> material;
        if (j.contains("material")) material = material_ref(j["material"], m_in.child(key, "material"));
        const std::filesystem::path path = m_path.parent_path() / file;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) {
            m_in.fail(mesh_key, "cannot open " + in_quotes(file) + " (" + path.string() +
                                    "): no such file");
        }
        const std::string ext = lower_extension(path);
        if (ext != ".obj" && ext != ".ply" && ext != ".off") {
            m_in.fail(mesh_key, "unsupported model format " + in_quotes(ext) +
                                    " (expected .obj, .ply or .off)");
        }
        m_builder.add_model(read_model(path), file, world, material);
    }

    void parse_sphere(const Json& j, const std::string& key, const Affine& world) {
        const std::string sphere_key = m_in.child(key, "sphere");
        const Json& s = j["sphere"];
        m_in.check_keys(s, sphere_key, {"center", "radius"});
        if (!s.contains("center") || !s.contains("radius")) {
            m_in.fail(sphere_key, "needs \"center\" and \"radius\"");
        }
        const Eigen::Vector3d center = m_in.vec3(s["center"], m_in.child(sphere_key, "center"));
        const double radius = m_in.number(s["radius"], m_in.child(sphere_key, "radius"));
        if (!(radius > 0.0)) m_in.fail(m_in.child(sphere_key, "radius"), "must be positive");
        if (!j.contains("material")) m_in.fail(key, "a sphere needs a \"material\"");
        Sphere sphere;
        sphere.material = material_ref(j["material"], m_in.child(key, "material"));
        // A sphere stays a sphere only under a similarity: L^T L = s^2 I.
        const Eigen::Matrix3d l = world.linear();
        const Eigen::Matrix3d gram = l.transpose() * l;
        const double s2 = gram.trace() / 3.0;
        if ((gram - s2 * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-5 * s2) {
            m_in.fail(key, "a sphere cannot take a non-uniform scale");
        }
        sphere.center = (world * center).cast<float>();
        sphere.radius = static_cast<float>(radius * std::sqrt(s2));
        sphere.name = key;
        if (!sphere.center.allFinite() || !std::isfinite(sphere.radius)) {
            m_in.fail(key, "sphere is not finite after its transform");
        }
        m_builder.add_sphere(std::move(sphere));
    }

    std::filesystem::path m_path;
    JsonChecker m_in;
    SceneBuilder m_builder;
    Scene& m_scene;
    bool m_has_camera = false;
};

// Camera on the +z side of the bounding sphere looking along -z, far enough that the whole
// sphere is inside both the vertical and the horizontal field of view.
Camera framing_camera(const Scene& scene, int width, int height) {
    Eigen::AlignedBox3f box;
    for (const TriangleMesh& m : scene.meshes) {
        for (const Point3& p : m.positions) box.extend(p);
    }
    for (const Sphere& s : scene.spheres) {
        box.extend(s.center - Vec3::Constant(s.radius));
        box.extend(s.center + Vec3::Constant(s.radius));
    }
    Camera c;
    c.fov_y_degrees = k_model_fov_y_degrees;
    c.width = width;
    c.height = height;
    if (box.isEmpty()) return c;
    const Point3 center = box.center();
    const double radius = std::max(0.5 * box.diagonal().norm(), 1e-6);
    const double half_y = 0.5 * k_model_fov_y_degrees * 3.14159265358979323846 / 180.0;
    const double half_x = std::atan(std::tan(half_y) * width / height);
    const double distance = radius / std::sin(std::min(half_x, half_y));
    c.position = center + Vec3(0, 0, static_cast<float>(distance));
    c.look_at = center;
    c.up = Vec3(0, 1, 0);
    return c;
}

bool uses_emitter(const Scene& scene) {
    for (const TriangleMesh& m : scene.meshes) {
        for (std::uint32_t f : m.face_material) {
            if (scene.materials[f].is_emissive()) return true;
        }
    }
    for (const Sphere& s : scene.spheres) {
        if (scene.materials[s.material].is_emissive()) return true;
    }
    return false;
}

}  // namespace

Scene load_scene(const std::filesystem::path& path, const LoadOptions& options) {
    for (const auto& [value, name] : {std::pair{options.width, "width"}, {options.height, "height"}}) {
        if (value && *value <= 0) {
            throw InputError(std::string("option ") + name + ": must be a positive number of pixels");
        }
    }
    Scene scene;
    scene.source = path;
    const std::string ext = lower_extension(path);
    bool has_camera = false;
    if (ext == ".json") {
        JsonSceneLoader loader(path, scene);
        loader.load();
        has_camera = loader.has_camera();
    } else if (ext == ".obj" || ext == ".ply" || ext == ".off") {
        SceneBuilder builder(scene);
        builder.add_model(read_model(path), path.filename().string(), Affine::Identity(),
                          std::nullopt);
    } else {
        throw InputError(path.string() + ": unknown scene format " + in_quotes(ext) +
                         " (expected .json, .obj, .ply or .off)");
    }
    if (!has_camera) {
        scene.camera = framing_camera(scene, options.width.value_or(k_default_image_size),
                                      options.height.value_or(k_default_image_size));
    }
    if (options.width) scene.camera.width = *options.width;
    if (options.height) scene.camera.height = *options.height;
    if (!uses_emitter(scene)) {
        scene.warnings.push_back(path.string() +
                                 ": no emitter (no surface uses an emissive material); the "
                                 "render will be black");
    }
    return scene;
}

}  // namespace radbake::mesh
