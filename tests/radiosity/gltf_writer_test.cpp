// write_gltf (radiosity/gltf_writer.cpp): baked.glb read back with tinygltf gives the bake's
// triangles, positions and clamped radiance; materials are unlit with the reflectance in extras;
// the camera maps to glTF's convention (checked by transforming points with the node's rotation,
// through radbake's own glTF reader, and by the renderer's primary rays of the camera loaded back
// as a scene); the Khronos validator finds no error when installed.
#include "radiosity/gltf_writer.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/gltf_reader.h"
#include "mesh/scene_loader.h"
#include "scratch.h"
#include "whitted/camera.h"  // the renderer's camera, to compare primary rays

namespace radbake::radiosity {
namespace {

namespace fs = std::filesystem;
namespace tg = tinygltf;
constexpr double k_pi_d = 3.14159265358979323846;

const mesh::Scene& cornell_box() {
    static const mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    return scene;
}

/// A small bake of the Cornell box (a fraction of a second) with the scene's camera.
const Bake& small_bake() {
    static const Bake bake = [] {
        BakeOptions options;
        options.patches.target_count = 400;
        options.form_factors.rays_per_patch = 64;
        Bake b = run_bake(cornell_box(), options);
        b.camera = cornell_box().camera;
        return b;
    }();
    return bake;
}

tg::Model read_glb(const fs::path& file) {
    tg::Model model;
    tg::TinyGLTF loader;
    std::string error, warning;
    const bool ok = loader.LoadBinaryFromFile(&model, &error, &warning, file.string());
    EXPECT_TRUE(ok) << error;
    EXPECT_EQ(error, "");
    return model;
}

/// The float VEC3 elements of accessor `index` (tightly packed, as write_gltf writes them).
std::vector<Vec3> vec3s(const tg::Model& model, int index) {
    const tg::Accessor& a = model.accessors.at(static_cast<std::size_t>(index));
    EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
    EXPECT_EQ(a.type, TINYGLTF_TYPE_VEC3);
    const tg::BufferView& view = model.bufferViews.at(static_cast<std::size_t>(a.bufferView));
    const unsigned char* data =
        model.buffers.at(static_cast<std::size_t>(view.buffer)).data.data() + view.byteOffset +
        a.byteOffset;
    std::vector<float> flat(3 * a.count);
    std::memcpy(flat.data(), data, flat.size() * sizeof(float));
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < a.count; ++i)
        out.emplace_back(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
    return out;
}

std::vector<std::uint32_t> indices(const tg::Model& model, int index) {
    const tg::Accessor& a = model.accessors.at(static_cast<std::size_t>(index));
    EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    const tg::BufferView& view = model.bufferViews.at(static_cast<std::size_t>(a.bufferView));
    std::vector<std::uint32_t> out(a.count);
    std::memcpy(out.data(), model.buffers.at(0).data.data() + view.byteOffset + a.byteOffset,
                a.count * sizeof(std::uint32_t));
    return out;
}

/// A triangle as three (position, colour) corners, for comparing meshes in any order.
using Corner = std::array<float, 6>;
using Triangle = std::array<Corner, 3>;

Triangle triangle(const Vec3 (&p)[3], const Vec3 (&c)[3]) {
    Triangle t;
    for (int k = 0; k < 3; ++k) t[k] = {p[k].x(), p[k].y(), p[k].z(), c[k].x(), c[k].y(), c[k].z()};
    return t;
}

TEST(GltfWriter, ReadsBackAsTheBakesTrianglesWithClampedRadiance) {
    const Bake& bake = small_bake();
    const fs::path file = radbake_test::scratch_file("baked.glb");
    write_gltf(bake, file);
    const tg::Model model = read_glb(file);

    // Expected: every patch with its shading vertices' positions and front radiance in [0, 1].
    const VertexRadiance& v = bake.vertices;
    std::vector<Triangle> expected;
    bool some_clamped = false;
    for (const auto& corners : v.corners) {
        Vec3 p[3], c[3];
        for (int k = 0; k < 3; ++k) {
            p[k] = v.positions[corners[k]];
            const Rgb& l = v.radiance_front[corners[k]];
            some_clamped |= (l > 1.0f).any();
            c[k] = l.min(1.0f).max(0.0f).matrix();
        }
        expected.push_back(triangle(p, c));
    }
    ASSERT_TRUE(some_clamped) << "the lamp's radiance exceeds 1: the test must see clamping";

    std::vector<Triangle> read;
    ASSERT_EQ(model.meshes.size(), 1u);
    for (const tg::Primitive& prim : model.meshes[0].primitives) {
        EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
        const std::vector<Vec3> positions = vec3s(model, prim.attributes.at("POSITION"));
        const std::vector<Vec3> colours = vec3s(model, prim.attributes.at("COLOR_0"));
        const std::vector<Vec3> radiance = vec3s(model, prim.attributes.at("_RADIANCE"));
        const std::vector<Vec3> normals = vec3s(model, prim.attributes.at("NORMAL"));
        const std::vector<std::uint32_t> index = indices(model, prim.indices);
        ASSERT_EQ(index.size() % 3, 0u);
        for (std::size_t i = 0; i < colours.size(); ++i) {
            EXPECT_NEAR(normals[i].norm(), 1.0f, 1e-5f);
            for (int ch = 0; ch < 3; ++ch) {
                EXPECT_EQ(colours[i][ch], std::clamp(radiance[i][ch], 0.0f, 1.0f));
            }
        }
        for (std::size_t t = 0; t < index.size(); t += 3) {
            Vec3 p[3], c[3];
            for (int k = 0; k < 3; ++k) {
                p[k] = positions.at(index[t + k]);
                c[k] = colours.at(index[t + k]);
            }
            // Counter-clockwise seen from the front: the geometric normal agrees with NORMAL.
            const Vec3 n = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
            EXPECT_GT(n.dot(normals[index[t]]), std::cos(30.0f * k_pi / 180.0f) - 1e-4f);
            read.push_back(triangle(p, c));
        }
    }
    EXPECT_EQ(read.size(), bake.patches.patches.size());
    std::sort(expected.begin(), expected.end());
    std::sort(read.begin(), read.end());
    EXPECT_TRUE(read == expected);  // bit-exact: floats are written as they are
}

TEST(GltfWriter, MaterialsAreUnlitWithTheirReflectanceAndUnitsInExtras) {
    const Bake& bake = small_bake();
    const fs::path file = radbake_test::scratch_file("baked.glb");
    write_gltf(bake, file);
    const tg::Model model = read_glb(file);

    EXPECT_EQ(model.extensionsUsed, std::vector<std::string>{"KHR_materials_unlit"});
    EXPECT_TRUE(model.asset.extras.Has("length_unit"));
    EXPECT_TRUE(model.asset.extras.Has("COLOR_0"));
    // Each diffuse material with patches gets one primitive and one material, in order.
    std::vector<std::uint32_t> used;
    for (const mesh::Patch& p : bake.patches.patches) used.push_back(p.material);
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    ASSERT_EQ(model.materials.size(), used.size());
    ASSERT_EQ(model.meshes[0].primitives.size(), used.size());
    for (std::size_t k = 0; k < used.size(); ++k) {
        const tg::Material& m = model.materials[k];
        EXPECT_EQ(m.name, bake.material_names[used[k]]);
        EXPECT_EQ(m.pbrMetallicRoughness.baseColorFactor, (std::vector<double>{1, 1, 1, 1}));
        EXPECT_EQ(m.extensions.count("KHR_materials_unlit"), 1u);
        const mesh::Patch& patch =
            *std::find_if(bake.patches.patches.begin(), bake.patches.patches.end(),
                          [&](const mesh::Patch& p) { return p.material == used[k]; });
        const tg::Value& rho = m.extras.Get("reflectance");
        ASSERT_TRUE(rho.IsArray());
        for (int c = 0; c < 3; ++c) {
            EXPECT_FLOAT_EQ(static_cast<float>(rho.Get(c).GetNumberAsDouble()),
                            patch.reflectance[c]);
        }
        EXPECT_EQ(model.meshes[0].primitives[k].material, static_cast<int>(k));
    }
}

/// Writes `bake` with `camera` and checks the glTF camera node against radbake's convention.
void check_camera(const mesh::Camera& camera) {
    Bake bake = small_bake();
    bake.camera = camera;
    const fs::path file = radbake_test::scratch_file("camera.glb");
    write_gltf(bake, file);
    const tg::Model model = read_glb(file);
    ASSERT_EQ(model.cameras.size(), 1u);
    const tg::Camera& c = model.cameras[0];
    EXPECT_EQ(c.type, "perspective");
    EXPECT_NEAR(c.perspective.yfov, camera.fov_y_degrees * k_pi_d / 180.0, 1e-6);
    EXPECT_NEAR(c.perspective.aspectRatio, double(camera.width) / camera.height, 1e-12);
    // Every baked point lies between the clip planes.
    EXPECT_GT(c.perspective.znear, 0.0);
    for (const Point3& p : bake.vertices.positions) {
        const double distance = (p - camera.position).cast<double>().norm();
        EXPECT_LT(distance, c.perspective.zfar);
    }

    const auto node = std::find_if(model.nodes.begin(), model.nodes.end(),
                                   [](const tg::Node& n) { return n.camera == 0; });
    ASSERT_NE(node, model.nodes.end());
    ASSERT_EQ(node->rotation.size(), 4u);
    const Eigen::Quaterniond q(node->rotation[3], node->rotation[0], node->rotation[1],
                               node->rotation[2]);
    const Eigen::Vector3d t(node->translation[0], node->translation[1], node->translation[2]);
    // The camera looks down its -Z axis with +Y up: look_at lies on world_from_camera(0, 0, -d),
    // and the camera's +Y is in the plane of forward and the given up, on up's side.
    const Eigen::Vector3d position = camera.position.cast<double>();
    const Eigen::Vector3d to_target = camera.look_at.cast<double>() - position;
    EXPECT_LT((t - position).norm(), 1e-6 * (1 + position.norm()));
    const Eigen::Vector3d on_axis = t + q * Eigen::Vector3d(0, 0, -to_target.norm());
    EXPECT_LT((on_axis - camera.look_at.cast<double>()).norm(), 1e-5 * to_target.norm());
    const Eigen::Vector3d y = q * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d up = camera.up.cast<double>().normalized();
    const Eigen::Vector3d forward = to_target.normalized();
    EXPECT_NEAR(y.dot(forward), 0.0, 1e-6);
    EXPECT_NEAR(y.dot(forward.cross(up)), 0.0, 1e-6);
    EXPECT_GT(y.dot(up), 0.0);
    EXPECT_NEAR((q * Eigen::Vector3d::UnitX()).dot(forward.cross(up).normalized()), 1.0, 1e-6);

    // radbake's own reader maps it back to the same camera.
    const mesh::GltfModel back = mesh::read_gltf(file);
    ASSERT_TRUE(back.camera.has_value());
    EXPECT_LT((back.camera->position - camera.position).norm(),
              1e-5f * (1 + camera.position.norm()));
    const Vec3 direction = (back.camera->look_at - back.camera->position).normalized();
    EXPECT_GT(direction.dot(forward.cast<float>()), 1 - 1e-6f);
    EXPECT_NEAR(back.camera->up.dot(forward.cast<float>()), 0.0f, 1e-5f);
    EXPECT_NEAR(back.camera->up.dot(forward.cross(up).cast<float>()), 0.0f, 1e-5f);
    EXPECT_NEAR(back.camera->fov_y_degrees, camera.fov_y_degrees, 1e-4f);
    ASSERT_TRUE(back.camera->aspect_ratio.has_value());
    EXPECT_NEAR(*back.camera->aspect_ratio, double(camera.width) / camera.height, 1e-12);
}

TEST(GltfWriter, TheCornellCameraRoundTrips) { check_camera(cornell_box().camera); }

// Loading baked.glb as a scene gives a camera whose primary rays are those of the scene's
// camera at every corner and the centre of the film: the two render the same view.
TEST(GltfWriter, BakedGlbLoadedAsASceneShootsTheSameRays) {
    Bake bake = small_bake();
    bake.camera->position = Point3(100, 350, -600);
    bake.camera->up = Vec3(0.2f, 1, 0.1f);
    bake.camera->width = 96;
    bake.camera->height = 54;
    const fs::path file = radbake_test::scratch_file("baked.glb");
    write_gltf(bake, file);
    mesh::LoadOptions load;
    load.height = bake.camera->height;
    const mesh::Scene back = mesh::load_scene(file, load);
    ASSERT_EQ(back.camera.width, bake.camera->width);
    ASSERT_EQ(back.camera.height, bake.camera->height);
    const whitted::Camera original(*bake.camera), loaded(back.camera);
    const float w = float(bake.camera->width), h = float(bake.camera->height);
    // A hundredth of a pixel's angle. (The reader rebuilds look_at as position + a unit vector
    // in float, which at |position| ~ 700 costs about 2e-5 radians of direction.)
    const float tolerance =
        0.01f * 2 * std::tan(0.5f * bake.camera->fov_y_degrees * k_pi / 180) / h;
    for (const auto& [px, py] : std::vector<std::pair<float, float>>{
             {0, 0}, {w, 0}, {0, h}, {w, h}, {w / 2, h / 2}, {0.5f, h - 0.5f}}) {
        const radiosity::Ray a = original.generate_ray(px, py), b = loaded.generate_ray(px, py);
        EXPECT_LT((a.origin - b.origin).norm(), 1e-3f) << px << ", " << py;
        EXPECT_LT((a.direction.normalized() - b.direction.normalized()).norm(), tolerance)
            << px << ", " << py;
    }
}

TEST(GltfWriter, AnObliqueCameraWithATiltedUpRoundTrips) {
    mesh::Camera c;
    c.position = Point3(-300, 420, 90);
    c.look_at = Point3(250, 100, 500);
    c.up = Vec3(0.3f, 1, -0.2f);  // not perpendicular to the view direction
    c.fov_y_degrees = 63;
    c.width = 320;
    c.height = 180;
    check_camera(c);
}

TEST(GltfWriter, ADegenerateCameraNoPatchesOrAMissingFolderThrowAndWriteNothing) {
    Bake bake = small_bake();
    bake.camera = mesh::Camera{};
    bake.camera->look_at = bake.camera->position;
    const fs::path file = radbake_test::scratch_file("degenerate.glb");
    fs::remove(file);
    EXPECT_THROW(write_gltf(bake, file), InputError);
    EXPECT_FALSE(fs::exists(file));
    EXPECT_THROW(write_gltf(small_bake(), radbake_test::scratch_dir() / "nowhere" / "b.glb"),
                 InputError);
    bake.camera->look_at = Point3(0, 5, 0);  // along up
    EXPECT_THROW(write_gltf(bake, file), InputError);
    Bake empty;
    EXPECT_THROW(write_gltf(empty, file), InputError);
    EXPECT_FALSE(fs::exists(file));
}

TEST(GltfWriter, TheSameBakeGivesTheSameBytes) {
    const fs::path a = radbake_test::scratch_file("a.glb"), b = radbake_test::scratch_file("b.glb");
    write_gltf(small_bake(), a);
    write_gltf(small_bake(), b);
    auto bytes = [](const fs::path& f) {
        std::ifstream in(f, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    EXPECT_EQ(bytes(a), bytes(b));
    EXPECT_GT(bytes(a).size(), 0u);
}

/// The folder scripts/install-gltf-validator.sh installs into: RADBAKE_GLTF_VALIDATOR, else
/// ~/.cache/radbake/gltf-validator.
fs::path validator_dir() {
    if (const char* d = std::getenv("RADBAKE_GLTF_VALIDATOR"); d && *d) return d;
    const char* home = std::getenv("HOME");
    return fs::path(home ? home : "") / ".cache/radbake/gltf-validator";
}

std::string run(const std::string& command, int& exit_code) {
    std::FILE* pipe = popen(command.c_str(), "r");
    std::string out;
    if (!pipe) return out;
    char buffer[4096];
    while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
    const int status = pclose(pipe);
    exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return out;
}

TEST(GltfWriter, BakedGlbOfWriteBakePassesTheKhronosValidator) {
    int code = -1;
    run("command -v node >/dev/null 2>&1", code);
    if (code != 0) GTEST_SKIP() << "node is not installed (apt-get install nodejs)";
    const fs::path dir = validator_dir();
    if (!fs::exists(dir / "node_modules/gltf-validator/package.json")) {
        GTEST_SKIP() << "no gltf-validator under " << dir
                     << " (scripts/install-gltf-validator.sh; RADBAKE_GLTF_VALIDATOR=DIR)";
    }
    const fs::path out = radbake_test::scratch_dir() / "bake";
    fs::create_directories(out);
    write_bake(small_bake(), out);
    ASSERT_TRUE(fs::exists(out / "baked.glb"));
    const std::string script = RADBAKE_DATA_DIR "/../scripts/validate-gltf.js";
    const std::string report = run(
        "node '" + script + "' '" + (out / "baked.glb").string() + "' '" + dir.string() + "' 2>&1",
        code);
    std::printf("%s", report.c_str());
    ASSERT_NE(code, 2) << report;
    const nlohmann::json j = nlohmann::json::parse(report);
    EXPECT_EQ(j.at("errors").get<int>(), 0) << report;
    EXPECT_EQ(j.at("warnings").get<int>(), 0) << report;
    EXPECT_EQ(code, 0);
}

/// The small bake written with a 128-texel lightmap into scratch folder `name`.
fs::path lightmapped_bake(const std::string& name) {
    const fs::path out = radbake_test::scratch_dir() / name;
    fs::create_directories(out);
    write_bake(small_bake(), out);
    LightmapOptions options;
    options.atlas.page_size = 128;
    write_lightmap(make_lightmap(small_bake(), options), small_bake(), out);
    return out;
}

TEST(GltfWriter, LightmappedGlbHasTexcoord1AndTheLightmapOnTexcoord1) {
    const tg::Model model = read_glb(lightmapped_bake("lightmapped") / "baked.glb");
    ASSERT_EQ(model.images.size(), 1u);
    EXPECT_EQ(model.images[0].mimeType, "image/png");
    EXPECT_EQ(model.images[0].width, 128);  // tinygltf decodes the embedded PNG
    ASSERT_EQ(model.textures.size(), 1u);
    std::size_t corners = 0;
    for (const tg::Primitive& prim : model.meshes.at(0).primitives) {
        ASSERT_TRUE(prim.attributes.count("TEXCOORD_1"));
        // The Cornell box has no material UVs: TEXCOORD_0 (which glTF needs before
        // TEXCOORD_1) is the lightmap's too.
        ASSERT_TRUE(prim.attributes.count("TEXCOORD_0"));
        EXPECT_EQ(prim.attributes.at("TEXCOORD_0"), prim.attributes.at("TEXCOORD_1"));
        const tg::Accessor& a = model.accessors.at(prim.attributes.at("TEXCOORD_1"));
        EXPECT_EQ(a.type, TINYGLTF_TYPE_VEC2);
        const tg::BufferView& view = model.bufferViews.at(a.bufferView);
        std::vector<float> uv(2 * a.count);
        std::memcpy(uv.data(), model.buffers[0].data.data() + view.byteOffset, 4 * uv.size());
        for (const float u : uv) EXPECT_TRUE(u > 0 && u < 1);
        corners += indices(model, prim.indices).size();
        const tg::Material& m = model.materials.at(prim.material);
        EXPECT_EQ(m.pbrMetallicRoughness.baseColorTexture.index, 0);
        EXPECT_EQ(m.pbrMetallicRoughness.baseColorTexture.texCoord, 1);
        EXPECT_TRUE(m.extensions.count("KHR_materials_unlit"));
    }
    EXPECT_EQ(corners, 3 * small_bake().patches.patches.size());
    const tg::Value& lightmap = model.asset.extras.Get("lightmap");
    ASSERT_TRUE(lightmap.IsObject());
    EXPECT_EQ(lightmap.Get("exr").Get(0).Get<std::string>(), "lightmap-0.exr");
}

// radbake reads its own baked.glb with the true materials (from their extras), not the unlit
// ones a viewer shows: the same reflectances and emission as the scene baked.
TEST(GltfWriter, BakedGlbLoadsBackWithTheScenesMaterials) {
    const mesh::Scene back = mesh::load_scene(lightmapped_bake("materials") / "baked.glb");
    EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
    ASSERT_FALSE(back.meshes.empty());
    std::size_t checked = 0;
    for (const mesh::TriangleMesh& m : back.meshes) {
        for (const std::uint32_t f : m.face_material) {
            const mesh::Material& got = back.materials.at(f);
            const auto it =
                std::find_if(cornell_box().materials.begin(), cornell_box().materials.end(),
                             [&](const mesh::Material& o) { return o.name == got.name; });
            ASSERT_NE(it, cornell_box().materials.end()) << got.name;
            EXPECT_EQ(got.type, mesh::MaterialType::diffuse);
            EXPECT_LE((got.reflectance - it->reflectance).abs().maxCoeff(), 1e-6f) << got.name;
            EXPECT_LE((got.emission - it->emission).abs().maxCoeff(), 1e-5f) << got.name;
            ++checked;
        }
    }
    EXPECT_EQ(checked, small_bake().patches.patches.size());
}

TEST(GltfWriter, LightmappedGlbPassesTheKhronosValidator) {
    int code = -1;
    run("command -v node >/dev/null 2>&1", code);
    if (code != 0) GTEST_SKIP() << "node is not installed (apt-get install nodejs)";
    const fs::path dir = validator_dir();
    if (!fs::exists(dir / "node_modules/gltf-validator/package.json")) {
        GTEST_SKIP() << "no gltf-validator under " << dir
                     << " (scripts/install-gltf-validator.sh; RADBAKE_GLTF_VALIDATOR=DIR)";
    }
    const fs::path out = lightmapped_bake("validated");
    const std::string script = RADBAKE_DATA_DIR "/../scripts/validate-gltf.js";
    const std::string report = run(
        "node '" + script + "' '" + (out / "baked.glb").string() + "' '" + dir.string() + "' 2>&1",
        code);
    std::printf("%s", report.c_str());
    ASSERT_NE(code, 2) << report;
    const nlohmann::json j = nlohmann::json::parse(report);
    EXPECT_EQ(j.at("errors").get<int>(), 0) << report;
    EXPECT_EQ(code, 0);
}

}  // namespace
}  // namespace radbake::radiosity
