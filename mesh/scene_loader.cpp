#include "mesh/scene_loader.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "mesh/json_reader.h"
#include "mesh/line_reader.h"
#include "mesh/model_loader.h"
#include "mesh/model_reader.h"

namespace radbake::mesh {
namespace {

using Affine = Eigen::Affine3d;

constexpr float k_model_fov_y_degrees = 40.0f;
constexpr int k_default_image_size = 256;

std::string json_rgb_text(const Rgb& c) {
    std::ostringstream s;
    s << "[" << c[0] << ", " << c[1] << ", " << c[2] << "]";
    return s.str();
}

// Checks a material against the ranges of DESIGN.md; `fail` gets the offending key and message.
template <class Fail>
void validate_material(const Material& m, const Fail& fail) {
    if (m.type == MaterialType::diffuse) {
        if ((m.reflectance < 0.0f).any() || (m.reflectance >= 1.0f).any()) {
            fail("reflectance",
                 "diffuse reflectance " + json_rgb_text(m.reflectance) + " is outside [0, 1)");
        }
    } else if (m.type == MaterialType::mirror) {
        if ((m.reflectance < 0.0f).any() || (m.reflectance > 1.0f).any()) {
            fail("reflectance",
                 "mirror reflectance " + json_rgb_text(m.reflectance) + " is outside [0, 1]");
        }
    }
    if ((m.emission < 0.0f).any()) {
        fail("emission", "emission " + json_rgb_text(m.emission) + " is negative");
    }
    if (m.type == MaterialType::dielectric && !(m.ior > 0.0f)) {
        fail("ior", "ior must be positive");
    }
}

// "reflectance" / "emission": an RGB triple, or {"texture": file, "filter", "wrap", "scale"}
// (docs/textures.md); a map leaves `value` for settle_texture_maps to fill.
void parse_colour_or_map(const JsonChecker& in, const Json& j, const std::string& key,
                         const std::filesystem::path& folder, TextureCache& textures, Rgb& value,
                         TextureMap& map) {
    if (!j.is_object()) {
        value = in.rgb(j, key);
        return;
    }
    in.check_keys(j, key, {"texture", "filter", "wrap", "scale"});
    if (!j.contains("texture")) in.fail(key, "missing \"texture\" (the image file)");
    const std::string file = in.string(j["texture"], in.child(key, "texture"));
    if (file.empty()) in.fail(in.child(key, "texture"), "empty file name");
    map.file = folder / file;
    try {
        map.texture = textures.get(map.file);
    } catch (const InputError& e) {
        in.fail(in.child(key, "texture"), e.what());
    }
    if (j.contains("filter")) {
        const std::string name = in.string(j["filter"], in.child(key, "filter"));
        const auto filter = parse_texture_filter(name);
        if (!filter) {
            in.fail(in.child(key, "filter"),
                    "unknown filter " + in_quotes(name) +
                        " (expected nearest, bilinear, trilinear or anisotropic)");
        }
        map.filter = *filter;
    }
    if (j.contains("wrap")) {
        const std::string name = in.string(j["wrap"], in.child(key, "wrap"));
        const auto wrap = parse_texture_wrap(name);
        if (!wrap)
            in.fail(in.child(key, "wrap"),
                    "unknown wrap " + in_quotes(name) + " (expected repeat or clamp)");
        map.wrap = *wrap;
    }
    if (j.contains("scale")) {
        const Json& s = j["scale"];
        map.scale = s.is_number()
                        ? Rgb::Constant(static_cast<float>(in.number(s, in.child(key, "scale"))))
                        : in.rgb(s, in.child(key, "scale"));
    }
}

Material parse_material(const JsonChecker& in, const std::string& name, const Json& j,
                        const std::string& key, const std::filesystem::path& folder,
                        TextureCache& textures) {
    in.expect_object(j, key);
    if (!j.contains("type")) in.fail(key, "missing \"type\" (diffuse, mirror or dielectric)");
    const std::string type = in.string(j["type"], in.child(key, "type"));
    Material m;
    m.name = name;
    if (type == "diffuse") {
        in.check_keys(j, key, {"type", "reflectance", "emission"});
        m.type = MaterialType::diffuse;
        if (!j.contains("reflectance")) in.fail(key, "missing \"reflectance\"");
        parse_colour_or_map(in, j["reflectance"], in.child(key, "reflectance"), folder, textures,
                            m.reflectance, m.reflectance_map);
        if (j.contains("emission")) {
            parse_colour_or_map(in, j["emission"], in.child(key, "emission"), folder, textures,
                                m.emission, m.emission_map);
        }
        const std::string problem = settle_texture_maps(m);
        if (!problem.empty()) {
            const std::size_t colon = problem.find(": ");
            in.fail(in.child(key, problem.substr(0, colon)), problem.substr(colon + 2));
        }
    } else if (type == "mirror") {
        in.check_keys(j, key, {"type", "reflectance"});
        m.type = MaterialType::mirror;
        m.reflectance = j.contains("reflectance")
                            ? in.rgb(j["reflectance"], in.child(key, "reflectance"))
                            : Rgb::Ones();
    } else if (type == "dielectric") {
        in.check_keys(j, key, {"type", "ior"});
        m.type = MaterialType::dielectric;
        m.reflectance = Rgb::Ones();
        m.ior = j.contains("ior") ? static_cast<float>(in.number(j["ior"], in.child(key, "ior")))
                                  : 1.5f;
    } else {
        in.fail(in.child(key, "type"), "unknown material type " + in_quotes(type) +
                                           " (expected diffuse, mirror or dielectric)");
    }
    validate_material(m, [&](const std::string& field, const std::string& message) {
        in.fail(in.child(key, field), message);
    });
    return m;
}

CameraType parse_camera_type(const JsonChecker& in, const Json& j) {
    if (!j.contains("type")) return CameraType::pinhole;
    const std::string type = in.string(j["type"], "camera.type");
    if (type == "pinhole") return CameraType::pinhole;
    if (type == "thin-lens") return CameraType::thin_lens;
    if (type == "orthographic") return CameraType::orthographic;
    in.fail("camera.type", "unknown camera type " + in_quotes(type) +
                               " (expected pinhole, thin-lens or orthographic)");
}

// "sky": {"radiance": [r, g, b]} or {"texture": "sky.exr", "rotate_y": degrees}, both with an
// optional "scale" (docs/sky.md). The map is read here, relative to the scene file.
Sky parse_sky(const JsonChecker& in, const Json& j, const std::filesystem::path& scene_dir) {
    const std::string key = "sky";
    in.expect_object(j, key);
    in.check_keys(j, key, {"radiance", "texture", "rotate_y", "scale"});
    Sky sky;
    if (j.contains("radiance") == j.contains("texture")) {
        in.fail(key, "give exactly one of \"radiance\" or \"texture\"");
    }
    if (j.contains("scale")) {
        sky.scale = static_cast<float>(in.number(j["scale"], "sky.scale"));
        if (!(sky.scale >= 0.0f)) in.fail("sky.scale", "must be zero or more");
    }
    if (j.contains("radiance")) {
        if (j.contains("rotate_y")) in.fail("sky.rotate_y", "only a \"texture\" sky turns");
        sky.kind = Sky::Kind::constant;
        sky.radiance = in.rgb(j["radiance"], "sky.radiance");
        if ((sky.radiance < 0.0f).any()) {
            in.fail("sky.radiance", "radiance " + json_rgb_text(sky.radiance) + " is negative");
        }
        return sky;
    }
    sky.kind = Sky::Kind::map;
    if (j.contains("rotate_y")) {
        sky.rotate_y_degrees = static_cast<float>(in.number(j["rotate_y"], "sky.rotate_y"));
    }
    const std::string file = in.string(j["texture"], "sky.texture");
    sky.file = scene_dir / file;
    if (sky.file.extension() != ".exr") {
        in.fail("sky.texture", in_quotes(file) + " is not an OpenEXR file (.exr)");
    }
    try {
        sky.map = read_exr(sky.file);
    } catch (const InputError& e) {
        in.fail("sky.texture", e.what());
    }
    for (int y = 0; y < sky.map.height; ++y) {
        for (int x = 0; x < sky.map.width; ++x) {
            const Rgb& p = sky.map.at(x, y);
            if (!p.isFinite().all() || (p < 0.0f).any()) {
                in.fail("sky.texture", sky.file.string() + ": pixel (" + std::to_string(x) + ", " +
                                           std::to_string(y) + ") is " + json_rgb_text(p) +
                                           ", not a finite radiance >= 0");
            }
        }
    }
    return sky;
}

// A number of the camera record that must be positive (or, with zero_allowed, not negative),
// and at most k_max_coordinate: ray origins move by the aperture radius or half the view
// height, and the focus distance places a point, so each is bounded as a coordinate is.
float camera_length(const JsonChecker& in, const Json& j, const char* name, bool zero_allowed) {
    const std::string key = std::string("camera.") + name;
    const double value = in.number(j[name], key);
    if (zero_allowed ? !(value >= 0.0) : !(value > 0.0)) {
        in.fail(key, zero_allowed ? "must be zero or more" : "must be positive");
    }
    if (value > k_max_coordinate) {
        in.fail(key, "is beyond 1e15, the largest length radbake accepts");
    }
    return static_cast<float>(value);
}

Camera parse_camera(const JsonChecker& in, const Json& j) {
    const std::string key = "camera";
    in.expect_object(j, key);
    Camera c;
    c.type = parse_camera_type(in, j);
    std::vector<const char*> required = {"position", "look_at"};
    switch (c.type) {
        case CameraType::pinhole:
            in.check_keys(j, key,
                          {"type", "position", "look_at", "up", "fov_y", "width", "height"});
            required.push_back("fov_y");
            break;
        case CameraType::thin_lens:
            in.check_keys(j, key,
                          {"type", "position", "look_at", "up", "fov_y", "aperture_radius",
                           "focus_distance", "width", "height"});
            required.insert(required.end(), {"fov_y", "aperture_radius", "focus_distance"});
            break;
        case CameraType::orthographic:
            in.check_keys(j, key,
                          {"type", "position", "look_at", "up", "view_height", "width", "height"});
            required.push_back("view_height");
            break;
    }
    for (const char* name : required) {
        if (!j.contains(name)) in.fail(key, std::string("missing \"") + name + "\"");
    }
    c.position = in.point(j["position"], "camera.position").cast<float>();
    c.look_at = in.point(j["look_at"], "camera.look_at").cast<float>();
    if (j.contains("up")) c.up = in.point(j["up"], "camera.up").cast<float>();
    if (j.contains("fov_y")) {
        c.fov_y_degrees = static_cast<float>(in.number(j["fov_y"], "camera.fov_y"));
        if (!(c.fov_y_degrees > 0.0f && c.fov_y_degrees < 180.0f)) {
            in.fail("camera.fov_y", "must be between 0 and 180 degrees");
        }
    }
    if (c.type == CameraType::thin_lens) {
        c.aperture_radius = camera_length(in, j, "aperture_radius", true);
        c.focus_distance = camera_length(in, j, "focus_distance", false);
    }
    if (c.type == CameraType::orthographic)
        c.view_height = camera_length(in, j, "view_height", false);
    c.width =
        j.contains("width") ? in.positive_int(j["width"], "camera.width") : k_default_image_size;
    c.height =
        j.contains("height") ? in.positive_int(j["height"], "camera.height") : k_default_image_size;
    const Vec3 forward = c.look_at - c.position;
    if (forward.norm() == 0.0f) in.fail("camera.look_at", "equals camera.position");
    if (forward.normalized().cross(c.up).norm() < 1e-6f) {
        in.fail("camera.up", "is zero or parallel to the view direction");
    }
    return c;
}

// Parses a "transform" object into parent_from_object = T * R * S: scale, then rotate, then
// translate, whatever the order of the keys.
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
            rotation =
                Eigen::AngleAxisd(degrees * 3.14159265358979323846 / 180.0, axis.normalized());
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
        : m_path(path), m_in(path.string()), m_models(scene), m_scene(scene) {}

    void load() {
        const Json root = read_json_file(m_path);
        m_in.check_keys(root, "", {"camera", "materials", "objects", "sky"});
        if (root.contains("materials")) {
            const Json& materials = root["materials"];
            m_in.expect_object(materials, "materials");
            for (const auto& item : materials.items()) {
                m_models.add_named_material(
                    parse_material(m_in, item.key(), item.value(), "materials." + item.key(),
                                   m_path.parent_path(), m_models.textures()));
            }
        }
        if (!root.contains("objects")) m_in.fail("", "missing \"objects\"");
        parse_objects(root["objects"], "objects", Affine::Identity());
        if (root.contains("camera")) {
            m_scene.camera = parse_camera(m_in, root["camera"]);
            m_has_camera = true;
        }
        if (root.contains("sky")) m_scene.sky = parse_sky(m_in, root["sky"], m_path.parent_path());
    }

    bool has_camera() const { return m_has_camera; }
    /// The first camera of the glTF models the objects load, in world space.
    std::optional<GltfCamera> model_camera() const { return m_models.first_model_camera(); }

private:
    void parse_objects(const Json& list, const std::string& key, const Affine& parent) {
        if (!list.is_array()) m_in.fail(key, "expected an array of objects");
        for (std::size_t i = 0; i < list.size(); ++i) {
            parse_object(list[i], m_in.index(key, i), parent);
        }
    }

    void parse_object(const Json& j, const std::string& key, const Affine& parent) {
        m_in.expect_object(j, key);
        const int kinds =
            int(j.contains("mesh")) + int(j.contains("sphere")) + int(j.contains("group"));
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
        const auto index = m_models.find_named_material(name);
        if (!index) {
            m_in.fail(key, "unknown material " + in_quotes(name) +
                               " (defined: " + m_models.named_material_list() + ")");
        }
        return *index;
    }

    void parse_mesh(const Json& j, const std::string& key, const Affine& world) {
        const std::string mesh_key = m_in.child(key, "mesh");
        const std::string file = m_in.string(j["mesh"], mesh_key);
        if (file.empty()) m_in.fail(mesh_key, "empty file name");
        std::optional<std::uint32_t> material;
        if (j.contains("material"))
            material = material_ref(j["material"], m_in.child(key, "material"));
        const std::filesystem::path path = m_path.parent_path() / file;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) {
            m_in.fail(mesh_key,
                      "cannot open " + in_quotes(file) + " (" + path.string() + "): no such file");
        }
        const std::string ext = lower_extension(path);
        if (!is_model_extension(ext)) {
            m_in.fail(mesh_key, "unsupported model format " + in_quotes(ext) + " (expected " +
                                    k_model_extensions + ")");
        }
        m_models.add_model_file(path, file, world, material);
    }

    void parse_sphere(const Json& j, const std::string& key, const Affine& world) {
        const std::string sphere_key = m_in.child(key, "sphere");
        const Json& s = j["sphere"];
        m_in.check_keys(s, sphere_key, {"center", "radius"});
        if (!s.contains("center") || !s.contains("radius")) {
            m_in.fail(sphere_key, "needs \"center\" and \"radius\"");
        }
        const Eigen::Vector3d center = m_in.point(s["center"], m_in.child(sphere_key, "center"));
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
        if (sphere.center.cast<double>().cwiseAbs().maxCoeff() + sphere.radius > k_max_coordinate) {
            m_in.fail(key,
                      "sphere reaches beyond +-1e15 after its transform, the largest "
                      "coordinate radbake accepts");
        }
        m_scene.spheres.push_back(std::move(sphere));
    }

    std::filesystem::path m_path;
    JsonChecker m_in;
    ModelLoader m_models;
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

// A glTF camera with radbake's film: the height is the default (or --height), the width follows
// the glTF aspect ratio when the file gives one. Its points obey the bound a scene file's camera
// does (k_max_coordinate); far from the origin, position + the unit view direction can round to
// the position itself in single precision, which leaves no direction to look along.
Camera camera_from_gltf(const GltfCamera& g, const LoadOptions& options) {
    const Vec3 points[] = {g.position, g.look_at};
    for (const Vec3& p : points) {
        if (!p.allFinite() || p.cast<double>().cwiseAbs().maxCoeff() > k_max_coordinate) {
            throw InputError(g.source +
                             ": the camera is beyond +-1e15 after the object's transform, the "
                             "largest coordinate radbake accepts");
        }
    }
    if ((g.look_at - g.position).norm() == 0.0f) {
        throw InputError(g.source +
                         ": the camera is too far from the origin for its view direction in "
                         "single precision");
    }
    Camera c;
    c.position = g.position;
    c.look_at = g.look_at;
    c.up = g.up;
    c.fov_y_degrees = g.fov_y_degrees;
    c.height = options.height.value_or(k_default_image_size);
    c.width = g.aspect_ratio
                  ? std::max(1, static_cast<int>(std::lround(*g.aspect_ratio * c.height)))
                  : k_default_image_size;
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
    for (const auto& [value, name] :
         {std::pair{options.width, "width"}, {options.height, "height"}}) {
        if (value && *value <= 0) {
            throw InputError(std::string("option ") + name +
                             ": must be a positive number of pixels");
        }
    }
    Scene scene;
    scene.source = path;
    const std::string ext = lower_extension(path);
    bool has_camera = false;
    std::optional<GltfCamera> model_camera;
    if (ext == ".json") {
        JsonSceneLoader loader(path, scene);
        loader.load();
        has_camera = loader.has_camera();
        model_camera = loader.model_camera();
    } else if (is_model_extension(ext)) {
        ModelLoader models(scene);
        models.add_model_file(path, path.filename().string(), Affine::Identity(), std::nullopt);
        model_camera = models.first_model_camera();
    } else {
        throw InputError(path.string() + ": unknown scene format " + in_quotes(ext) +
                         " (expected .json, " + k_model_extensions + ")");
    }
    // The scene file's camera wins; else the first glTF camera; else one that frames it all.
    if (!has_camera && model_camera) {
        scene.camera = camera_from_gltf(*model_camera, options);
        has_camera = true;
    }
    if (!has_camera) {
        scene.camera = framing_camera(scene, options.width.value_or(k_default_image_size),
                                      options.height.value_or(k_default_image_size));
    }
    if (options.width) scene.camera.width = *options.width;
    if (options.height) scene.camera.height = *options.height;
    if (!uses_emitter(scene) && !scene.sky.present()) {
        scene.warnings.push_back(path.string() +
                                 ": no emitter (no surface uses an emissive material); the "
                                 "render will be black");
    }
    return scene;
}

}  // namespace radbake::mesh
