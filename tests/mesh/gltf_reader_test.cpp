// read_gltf (mesh/gltf_reader.cpp) and glTF models in load_scene: node transforms against
// hand-computed points, the material mapping of docs/scene-format.md, the camera, texture
// coordinates, .glb, the Cornell box export against scene.json, and every malformed file as a
// one-line InputError naming the file and the glTF path.
#include "mesh/gltf_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/input_files.h"
#include "mesh/scene_loader.h"

namespace radbake::mesh {
namespace {

using Json = nlohmann::json;
using radbake_test::input_error;
using radbake_test::without_dir;
using radbake_test::write_file;

const std::filesystem::path k_data = RADBAKE_DATA_DIR;
constexpr double k_pi = 3.14159265358979323846;

// A glTF document and its binary buffer, built in code; written as .gltf + .bin or as .glb.
struct GltfFile {
    Json doc = {{"asset", {{"version", "2.0"}}}};
    std::string bin;

    int view(const void* data, std::size_t size) {
        while (bin.size() % 4) bin.push_back('\0');
        doc["bufferViews"].push_back(
            {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}});
        bin.append(static_cast<const char*>(data), size);
        return static_cast<int>(doc["bufferViews"].size()) - 1;
    }
    int accessor(int view, int component_type, std::size_t count, const std::string& type) {
        doc["accessors"].push_back({{"bufferView", view},
                                    {"componentType", component_type},
                                    {"count", count},
                                    {"type", type}});
        return static_cast<int>(doc["accessors"].size()) - 1;
    }
    int positions(const std::vector<float>& xyz) {
        return accessor(view(xyz.data(), xyz.size() * 4), 5126, xyz.size() / 3, "VEC3");
    }
    int indices(const std::vector<std::uint16_t>& i) {
        return accessor(view(i.data(), i.size() * 2), 5123, i.size(), "SCALAR");
    }
    /// A mesh of one primitive; material -1 for none. Returns the mesh index.
    int mesh(int positions, int indices, int material = -1) {
        Json prim = {{"attributes", {{"POSITION", positions}}}};
        if (indices >= 0) prim["indices"] = indices;
        if (material >= 0) prim["material"] = material;
        doc["meshes"].push_back({{"primitives", Json::array({prim})}});
        return static_cast<int>(doc["meshes"].size()) - 1;
    }
    int node(Json n, bool root = true) {
        doc["nodes"].push_back(std::move(n));
        const int index = static_cast<int>(doc["nodes"].size()) - 1;
        if (root) doc["scenes"][0]["nodes"].push_back(index);
        return index;
    }
    int material(Json m) {
        doc["materials"].push_back(std::move(m));
        return static_cast<int>(doc["materials"].size()) - 1;
    }

    std::filesystem::path write(const std::string& name) {
        doc["buffers"] = Json::array({{{"uri", name + ".bin"}, {"byteLength", bin.size()}}});
        write_file(name + ".bin", bin);
        return write_file(name + ".gltf", doc.dump());
    }
    std::filesystem::path write_glb(const std::string& name) {
        doc["buffers"] = Json::array({{{"byteLength", bin.size()}}});
        std::string json = doc.dump();
        while (json.size() % 4) json.push_back(' ');
        std::string body = bin;
        while (body.size() % 4) body.push_back('\0');
        std::string out;
        const auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<char*>(&v), 4); };
        out += "glTF";
        u32(2);
        u32(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + body.size()));
        u32(static_cast<std::uint32_t>(json.size()));
        out += "JSON";
        out += json;
        u32(static_cast<std::uint32_t>(body.size()));
        out += std::string("BIN\0", 4);
        out += body;
        return write_file(name + ".glb", out);
    }
};

// One triangle (0,0,0) (1,0,0) (0,1,0), front +z, drawn by a root node `node`.
GltfFile triangle_file(Json node = Json::object(), int material = -1) {
    GltfFile f;
    f.doc["scenes"] = Json::array({{{"nodes", Json::array()}}});
    // Positions first, then indices (their byte offsets are what the error tests poke at).
    const int positions = f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const int mesh = f.mesh(positions, f.indices({0, 1, 2}), material);
    node["mesh"] = mesh;
    f.node(node);
    return f;
}

std::string error_of(GltfFile f) {
    const auto path = f.write("bad");
    return without_dir(input_error([&] { read_gltf(path); }));
}

void expect_near(const Point3& a, const Point3& b) {
    EXPECT_LT((a - b).norm(), 1e-5f) << a.transpose() << " vs " << b.transpose();
}

TEST(GltfReader, ReadsATriangleWithItsIndices) {
    const GltfModel m = read_gltf(triangle_file().write("tri"));
    ASSERT_EQ(m.meshes.size(), 1u);
    ASSERT_EQ(m.instances.size(), 1u);
    EXPECT_EQ(m.meshes[0].polygons.positions.size(), 3u);
    ASSERT_EQ(m.meshes[0].polygons.faces.size(), 1u);
    EXPECT_EQ(m.meshes[0].polygons.faces[0], (std::vector<std::uint32_t>{0, 1, 2}));
    EXPECT_TRUE(m.instances[0].model_from_mesh.isApprox(Eigen::Affine3d::Identity()));
    EXPECT_FALSE(m.camera);
}

TEST(GltfReader, TrsIsTranslateTimesRotateTimesScale) {
    // Scale 2, then 90 degrees about +z (quaternion x y z w), then translate (10, 0, 0):
    // (1, 0, 0) -> (2, 0, 0) -> (0, 2, 0) -> (10, 2, 0).
    const double h = std::sqrt(0.5);
    const Scene s = load_scene(
        triangle_file(
            {{"translation", {10, 0, 0}}, {"rotation", {0, 0, h, h}}, {"scale", {2, 2, 2}}})
            .write("trs"));
    ASSERT_EQ(s.meshes.size(), 1u);
    expect_near(s.meshes[0].positions[0], Point3(10, 0, 0));
    expect_near(s.meshes[0].positions[1], Point3(10, 2, 0));
    expect_near(s.meshes[0].positions[2], Point3(8, 0, 0));
}

TEST(GltfReader, ChildTransformsComposeAfterTheirParents) {
    // Parent: a column-major matrix translating by (0, 0, 5); child: scale 3. A vertex is
    // scaled by the child, then moved by the parent: world = parent * child.
    GltfFile f;
    f.doc["scenes"] = Json::array({{{"nodes", Json::array()}}});
    const int positions = f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const int mesh = f.mesh(positions, f.indices({0, 1, 2}));
    const int child = f.node({{"mesh", mesh}, {"scale", {3, 3, 3}}}, false);
    f.node({{"children", {child}}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}});
    const Scene s = load_scene(f.write("nested"));
    ASSERT_EQ(s.meshes.size(), 1u);
    expect_near(s.meshes[0].positions[1], Point3(3, 0, 5));
    expect_near(s.meshes[0].positions[2], Point3(0, 3, 5));
}

TEST(GltfReader, AMatrixWinsOverTrsBesideIt) {
    // glTF forbids both; tinygltf reads the matrix (a translation by 5 in z) and drops the TRS.
    const Scene s =
        load_scene(triangle_file({{"translation", {1, 0, 0}},
                                  {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}})
                       .write("both"));
    expect_near(s.meshes[0].positions[0], Point3(0, 0, 5));
}

TEST(GltfReader, AMeshInstancedTwiceGivesTwoMeshes) {
    GltfFile f = triangle_file({{"name", "first"}});
    f.node({{"name", "second"}, {"mesh", 0}, {"translation", {0, 0, 1}}});
    const Scene s = load_scene(f.write("twice"));
    ASSERT_EQ(s.meshes.size(), 2u);
    EXPECT_EQ(s.meshes[0].name, "twice.gltf: first");
    EXPECT_EQ(s.meshes[1].name, "twice.gltf: second");
    expect_near(s.meshes[1].positions[0], Point3(0, 0, 1));
}

TEST(GltfReader, MirroringNodeKeepsFrontFacesFront) {
    // Scale -1 in x mirrors the triangle; its front must still face +z.
    const Scene s = load_scene(triangle_file({{"scale", {-1, 1, 1}}}).write("mirrored"));
    const TriangleMesh& m = s.meshes[0];
    const auto& t = m.triangles[0];
    const Vec3 n =
        (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
    EXPECT_GT(n.z(), 0.0f);
}

TEST(GltfReader, TrianglesWithoutIndicesAndPrimitivesConcatenate) {
    GltfFile f;
    f.doc["scenes"] = Json::array({{{"nodes", Json::array()}}});
    const int a = f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const int b = f.positions({0, 0, 1, 1, 0, 1, 0, 1, 1});
    f.doc["meshes"] = Json::array(
        {{{"primitives",
           {{{"attributes", {{"POSITION", a}}}}, {{"attributes", {{"POSITION", b}}}}}}}});
    f.node({{"mesh", 0}});
    const GltfModel m = read_gltf(f.write("noindex"));
    ASSERT_EQ(m.meshes[0].polygons.faces.size(), 2u);
    EXPECT_EQ(m.meshes[0].polygons.faces[1], (std::vector<std::uint32_t>{3, 4, 5}));
}

TEST(GltfReader, WithoutScenesEveryRootNodeIsDrawn) {
    GltfFile f = triangle_file();
    f.doc.erase("scenes");
    f.node({{"mesh", 0}}, false);
    EXPECT_EQ(read_gltf(f.write("noscene")).instances.size(), 2u);
}

TEST(GltfReader, ReadsBothTextureCoordinateSets) {
    GltfFile f = triangle_file();
    const std::vector<float> uv0{0, 0, 1, 0, 0, 1};
    const std::vector<std::uint16_t> uv1{0, 0, 65535, 0, 0, 32768};  // normalised
    const int a0 = f.accessor(f.view(uv0.data(), 24), 5126, 3, "VEC2");
    const int a1 = f.accessor(f.view(uv1.data(), 12), 5123, 3, "VEC2");
    f.doc["accessors"][a1]["normalized"] = true;
    f.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = a0;
    f.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_1"] = a1;
    const GltfModel m = read_gltf(f.write("uv"));
    ASSERT_EQ(m.meshes[0].texcoord0.size(), 3u);
    ASSERT_EQ(m.meshes[0].texcoord1.size(), 3u);
    EXPECT_EQ(m.meshes[0].texcoord0[1], Vec2(1, 0));
    EXPECT_EQ(m.meshes[0].texcoord1[1], Vec2(1, 0));
    EXPECT_NEAR(m.meshes[0].texcoord1[2].y(), 32768.0 / 65535.0, 1e-7);
}

TEST(GltfReader, ReadsGlb) {
    const Scene s = load_scene(triangle_file({{"translation", {0, 0, 2}}}).write_glb("tri"));
    ASSERT_EQ(s.meshes.size(), 1u);
    expect_near(s.meshes[0].positions[1], Point3(1, 0, 2));
}

// The radbake material that glTF material `m` maps to, and the scene's warnings.
std::pair<Material, std::vector<std::string>> mapped(const Json& m) {
    GltfFile f = triangle_file({}, 0);
    f.material(m);
    const Scene s = load_scene(f.write("mat"));
    std::vector<std::string> warnings;
    for (const auto& w : s.warnings) warnings.push_back(without_dir(w));
    return {s.materials.at(s.meshes[0].face_material[0]), warnings};
}

bool mentions(const std::vector<std::string>& warnings, const std::string& text) {
    for (const auto& w : warnings) {
        if (w.find(text) != std::string::npos) return true;
    }
    return false;
}

TEST(GltfMaterials, BaseColourIsDiffuseReflectanceAndEmissionIsFactorTimesStrength) {
    const auto [m, warnings] =
        mapped({{"name", "lamp"},
                {"pbrMetallicRoughness",
                 {{"baseColorFactor", {0.5, 0.25, 0.125, 1}}, {"metallicFactor", 0}}},
                {"emissiveFactor", {1, 0.5, 0}},
                {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 20}}}}}});
    EXPECT_EQ(m.name, "lamp");
    EXPECT_EQ(m.type, MaterialType::diffuse);
    EXPECT_TRUE((m.reflectance == Rgb(0.5f, 0.25f, 0.125f)).all());
    EXPECT_TRUE((m.emission == Rgb(20, 10, 0)).all());
    EXPECT_FALSE(mentions(warnings, "materials[0]")) << warnings.size();
}

TEST(GltfMaterials, WhiteIsClampedBelowOneWithAWarning) {
    // No pbrMetallicRoughness: glTF's default is base colour 1, metallic 1, roughness 1.
    const auto [m, warnings] = mapped({{"name", "plain"}});
    EXPECT_EQ(m.type, MaterialType::diffuse);
    EXPECT_TRUE((m.reflectance == Rgb::Constant(0.99f)).all());
    EXPECT_TRUE(mentions(warnings,
                         "mat.gltf: materials[0] \"plain\": read as diffuse; dropped "
                         "baseColorFactor above 0.99 (clamped"));
    EXPECT_TRUE(mentions(warnings, "metallicFactor 1"));
}

TEST(GltfMaterials, SmoothMetalIsAMirror) {
    const auto [m, warnings] = mapped({{"pbrMetallicRoughness",
                                        {{"baseColorFactor", {0.9, 0.8, 0.7, 1}},
                                         {"metallicFactor", 1},
                                         {"roughnessFactor", 0}}}});
    EXPECT_EQ(m.type, MaterialType::mirror);
    EXPECT_TRUE((m.reflectance == Rgb(0.9f, 0.8f, 0.7f)).all());
    EXPECT_EQ(m.name, "materials[0]");
    EXPECT_FALSE(mentions(warnings, "materials[0]"));
}

TEST(GltfMaterials, TransmissionWithIorIsGlass) {
    const auto [m, warnings] =
        mapped({{"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0}}},
                {"extensions",
                 {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
                  {"KHR_materials_ior", {{"ior", 1.33}}}}}});
    EXPECT_EQ(m.type, MaterialType::dielectric);
    EXPECT_FLOAT_EQ(m.ior, 1.33f);
    EXPECT_FALSE(mentions(warnings, "materials[0]"));
    // Without KHR_materials_ior the index is glTF's default, 1.5.
    const auto [d, w2] =
        mapped({{"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0}}},
                {"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 1}}}}}});
    EXPECT_FLOAT_EQ(d.ior, 1.5f);
}

TEST(GltfMaterials, AWarningNamesEveryDroppedFeature) {
    const auto [m, warnings] = mapped(
        {{"name", "velvet"},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {0.5, 0.5, 0.5, 1}},
           {"metallicFactor", 0.25},
           {"roughnessFactor", 0.5}}},
         {"alphaMode", "BLEND"},
         {"extensions",
          {{"KHR_materials_sheen", Json::object()}, {"KHR_materials_specular", Json::object()}}}});
    EXPECT_EQ(m.type, MaterialType::diffuse);
    EXPECT_TRUE((m.reflectance == Rgb::Constant(0.5f)).all());
    EXPECT_TRUE(mentions(warnings,
                         "mat.gltf: materials[0] \"velvet\": read as diffuse; dropped "
                         "metallicFactor 0.25, roughnessFactor 0.5, alphaMode BLEND, "
                         "KHR_materials_sheen, KHR_materials_specular"))
        << (warnings.empty() ? "" : warnings[0]);
}

TEST(GltfMaterials, PrimitiveWithoutMaterialIsDefaultGrey) {
    const Scene s = load_scene(triangle_file().write("nomat"));
    const Material& m = s.materials.at(s.meshes[0].face_material[0]);
    EXPECT_EQ(m.type, MaterialType::diffuse);
    EXPECT_TRUE((m.reflectance == Rgb::Constant(0.8f)).all());
}

TEST(GltfMaterials, SceneFileMaterialOverridesTheModels) {
    GltfFile f = triangle_file({}, 0);
    f.material({{"name", "x"}});
    f.write("model");
    const Scene s = load_scene(write_file(
        "override.json",
        R"({"materials": {"m": {"type": "mirror"}}, "objects": [{"mesh": "model.gltf", "material": "m"}]})"));
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[s.meshes[0].face_material[0]].type, MaterialType::mirror);
}

TEST(GltfMaterials, AModelUsedTwiceSharesItsMaterialsAndNamesClashesByFile) {
    GltfFile f = triangle_file({}, 0);
    f.material({{"name", "white"}, {"pbrMetallicRoughness", {{"metallicFactor", 0}}}});
    f.write("shared");
    const Scene s =
        load_scene(write_file("twice.json",
                              R"({"materials": {"white": {"type": "diffuse", "reflectance": 0.5}},
            "objects": [{"mesh": "shared.gltf"},
                        {"mesh": "shared.gltf", "transform": {"translate": [0, 0, 1]}}]})"));
    ASSERT_EQ(s.meshes.size(), 2u);
    EXPECT_EQ(s.meshes[0].face_material[0], s.meshes[1].face_material[0]);
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[s.meshes[0].face_material[0]].name, "white (shared.gltf)");
}

// A perspective camera on a node at (1, 2, 3) turned 180 degrees about +y: it looks along +z.
GltfFile camera_file(double aspect_ratio) {
    GltfFile f = triangle_file();
    Json perspective = {{"yfov", k_pi / 4}, {"znear", 0.1}};
    if (aspect_ratio > 0) perspective["aspectRatio"] = aspect_ratio;
    f.doc["cameras"] = Json::array({{{"type", "perspective"}, {"perspective", perspective}}});
    f.node({{"camera", 0}, {"translation", {1, 2, 3}}, {"rotation", {0, 1, 0, 0}}});
    return f;
}

TEST(GltfCamera, FirstPerspectiveCameraIsTheScenesCamera) {
    const Scene s = load_scene(camera_file(2.0).write("cam"));
    expect_near(s.camera.position, Point3(1, 2, 3));
    expect_near(s.camera.look_at, Point3(1, 2, 4));
    expect_near(s.camera.up, Vec3(0, 1, 0));
    EXPECT_FLOAT_EQ(s.camera.fov_y_degrees, 45.0f);
    EXPECT_EQ(s.camera.height, 256);
    EXPECT_EQ(s.camera.width, 512);  // aspect ratio 2
    LoadOptions small;
    small.height = 50;
    EXPECT_EQ(load_scene(camera_file(2.0).write("cam"), small).camera.width, 100);
    EXPECT_EQ(load_scene(camera_file(0).write("cam"), small).camera.width, 256);
}

TEST(GltfCamera, SceneFileCameraWinsAndOtherwiseTheModelsIsTransformed) {
    camera_file(1.0).write("cammodel");
    const Scene own = load_scene(write_file(
        "own.json", R"({"camera": {"position": [0, 0, 10], "look_at": [0, 0, 0], "fov_y": 30},
                       "objects": [{"mesh": "cammodel.gltf"}]})"));
    expect_near(own.camera.position, Point3(0, 0, 10));
    EXPECT_FLOAT_EQ(own.camera.fov_y_degrees, 30.0f);
    const Scene moved =
        load_scene(write_file("moved.json", R"({"objects": [{"mesh": "cammodel.gltf",
                                       "transform": {"translate": [100, 0, 0]}}]})"));
    expect_near(moved.camera.position, Point3(101, 2, 3));
    expect_near(moved.camera.look_at, Point3(101, 2, 4));
    EXPECT_FLOAT_EQ(moved.camera.fov_y_degrees, 45.0f);
}

TEST(GltfCornellBox, LoadsTheSameTrianglesMaterialsAndCameraAsSceneJson) {
    const Scene json = load_scene(k_data / "cornell-box" / "scene.json");
    const Scene gltf = load_scene(k_data / "cornell-box" / "cornell-box.gltf");
    for (const auto& w : gltf.warnings) ADD_FAILURE() << "warning: " << w;
    ASSERT_EQ(gltf.meshes.size(), json.meshes.size());
    for (std::size_t i = 0; i < json.meshes.size(); ++i) {
        const TriangleMesh &a = gltf.meshes[i], &b = json.meshes[i];
        EXPECT_EQ(a.positions, b.positions) << b.name;
        EXPECT_EQ(a.triangles, b.triangles) << b.name;
        ASSERT_EQ(a.face_material.size(), b.face_material.size());
        for (std::size_t t = 0; t < a.face_material.size(); ++t) {
            const Material &ma = gltf.materials[a.face_material[t]],
                           &mb = json.materials[b.face_material[t]];
            EXPECT_EQ(ma.name, mb.name);
            EXPECT_EQ(ma.type, mb.type);
            EXPECT_TRUE((ma.reflectance == mb.reflectance).all()) << mb.name;
            EXPECT_TRUE((ma.emission == mb.emission).all()) << mb.name;
        }
    }
    EXPECT_EQ(gltf.camera.position, json.camera.position);
    EXPECT_EQ(gltf.camera.look_at, json.camera.look_at);
    EXPECT_EQ(gltf.camera.up, json.camera.up);
    EXPECT_EQ(gltf.camera.fov_y_degrees, json.camera.fov_y_degrees);
    EXPECT_EQ(gltf.camera.width, json.camera.width);
    EXPECT_EQ(gltf.camera.height, json.camera.height);
}

TEST(GltfCornellBox, BlendersExportLoadsWithItsExtrasNamed) {
    // data/cornell-box/cornell-box-blender.glb: Blender 3.4's glTF exporter on the OBJs
    // (scripts/blender-export-cornell.py). Blender writes float32 factors, so materials agree
    // with scene.json to single precision; it adds KHR_materials_specular and _ior everywhere.
    const Scene json = load_scene(k_data / "cornell-box" / "scene.json");
    const Scene blender = load_scene(k_data / "cornell-box" / "cornell-box-blender.glb");
    ASSERT_EQ(blender.meshes.size(), json.meshes.size());
    EXPECT_EQ(blender.triangle_count(), json.triangle_count());
    ASSERT_EQ(blender.warnings.size(), 8u);
    const std::string& lamp = blender.warnings[5];
    EXPECT_EQ(lamp.substr(lamp.find("materials[5]")),
              "materials[5] \"lamp\": read as diffuse; dropped KHR_materials_ior, "
              "KHR_materials_specular");
    for (std::size_t i = 0; i < json.meshes.size(); ++i) {
        const Material& a = blender.materials[blender.meshes[i].face_material[0]];
        const Material& b = json.materials[json.meshes[i].face_material[0]];
        EXPECT_TRUE(((a.reflectance - b.reflectance).abs() <= 1e-6f * b.reflectance).all());
        EXPECT_TRUE(((a.emission - b.emission).abs() <= 1e-6f * b.emission).all());
    }
    EXPECT_LT((blender.camera.position - json.camera.position).norm(), 1e-4f);
    EXPECT_NEAR(blender.camera.fov_y_degrees, json.camera.fov_y_degrees, 1e-5f);
}

TEST(GltfErrors, IndexOutOfRange) {
    GltfFile f = triangle_file();
    const std::vector<std::uint16_t> i{0, 1, 99};
    std::memcpy(f.bin.data() + 36, i.data(), 6);  // the index view follows the 36 position bytes
    EXPECT_EQ(error_of(f),
              "bad.gltf: meshes[0].primitives[0].indices: index 99 out of range (3 vertices)");
}

TEST(GltfErrors, NonFinitePosition) {
    GltfFile f = triangle_file();
    const float nan = std::nanf("");
    std::memcpy(f.bin.data() + 16, &nan, 4);  // vertex 1, y
    EXPECT_EQ(error_of(f),
              "bad.gltf: meshes[0].primitives[0].attributes.POSITION: vertex 1 is not finite");
}

TEST(GltfErrors, AccessorsThatDoNotFit) {
    GltfFile missing = triangle_file();
    missing.doc["meshes"][0]["primitives"][0]["indices"] = 7;
    EXPECT_EQ(error_of(missing),
              "bad.gltf: meshes[0].primitives[0].indices: accessor 7 does not exist (2 accessors)");

    GltfFile past_end = triangle_file();
    past_end.doc["accessors"][0]["count"] = 4;
    EXPECT_EQ(error_of(past_end),
              "bad.gltf: meshes[0].primitives[0].attributes.POSITION: accessors[0] (4 elements "
              "from byte 0) runs past the end of bufferViews[0] (36 bytes)");

    GltfFile outside = triangle_file();
    outside.doc["bufferViews"][1]["byteLength"] = 100;
    EXPECT_EQ(error_of(outside),
              "bad.gltf: bufferViews[1]: bytes 36 to 136 lie outside buffers[0] (42 bytes)");

    GltfFile no_view = triangle_file();
    no_view.doc["accessors"][1]["bufferView"] = 5;
    EXPECT_EQ(error_of(no_view),
              "bad.gltf: meshes[0].primitives[0].indices (accessors[1]): bufferView 5 does not "
              "exist (2 bufferViews)");

    GltfFile stride = triangle_file();
    stride.doc["bufferViews"][0]["byteStride"] = 4;
    EXPECT_EQ(error_of(stride),
              "bad.gltf: bufferViews[0]: byteStride 4 is smaller than an element of accessors[0] "
              "(12 bytes)");

    GltfFile zeros = triangle_file();
    zeros.doc["accessors"][0].erase("bufferView");
    EXPECT_EQ(error_of(zeros),
              "bad.gltf: meshes[0].primitives[0].attributes.POSITION: "
              "accessors[0] has no bufferView (not supported)");

    // Index accessors tinygltf itself refuses (without naming the primitive) are found first.
    GltfFile odd_view = triangle_file();
    odd_view.doc["accessors"][1]["bufferView"] = 0.5;
    EXPECT_EQ(error_of(odd_view),
              "bad.gltf: meshes[0].primitives[0].indices (accessors[1]): "
              "bufferView is not an integer");
    GltfFile no_index_view = triangle_file();
    no_index_view.doc["accessors"][1].erase("bufferView");
    EXPECT_EQ(error_of(no_index_view),
              "bad.gltf: meshes[0].primitives[0].indices: accessors[1] "
              "has no bufferView (not supported)");
    EXPECT_EQ(without_dir(input_error([&] { read_gltf(no_index_view.write_glb("bad")); })),
              "bad.glb: meshes[0].primitives[0].indices: accessors[1] has no bufferView (not "
              "supported)");

    GltfFile sparse = triangle_file();
    sparse.doc["accessors"][0]["sparse"] = {
        {"count", 1},
        {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
        {"values", {{"bufferView", 0}}}};
    EXPECT_EQ(error_of(sparse),
              "bad.gltf: meshes[0].primitives[0].attributes.POSITION: "
              "accessors[0] is sparse (not supported)");
}

TEST(GltfErrors, WrongComponentTypesAndTypes) {
    GltfFile float_indices = triangle_file();
    float_indices.doc["accessors"][1]["componentType"] = 5126;
    EXPECT_EQ(error_of(float_indices),
              "bad.gltf: meshes[0].primitives[0].indices: accessors[1] has componentType FLOAT, "
              "expected UNSIGNED_BYTE or UNSIGNED_SHORT or UNSIGNED_INT");

    GltfFile short_positions = triangle_file();
    short_positions.doc["accessors"][0]["componentType"] = 5123;
    EXPECT_EQ(error_of(short_positions),
              "bad.gltf: meshes[0].primitives[0].attributes.POSITION: accessors[0] has "
              "componentType UNSIGNED_SHORT, expected FLOAT");

    GltfFile vec2 = triangle_file();
    vec2.doc["accessors"][0]["type"] = "VEC2";
    EXPECT_EQ(error_of(vec2),
              "bad.gltf: meshes[0].primitives[0].attributes.POSITION: "
              "accessors[0] has type VEC2, expected VEC3");
}

TEST(GltfErrors, PrimitivesThatAreNotTriangles) {
    GltfFile lines = triangle_file();
    lines.doc["meshes"][0]["primitives"][0]["mode"] = 1;
    EXPECT_EQ(error_of(lines),
              "bad.gltf: meshes[0].primitives[0].mode: primitive mode 1 (LINES) is not supported: "
              "radbake reads triangles (mode 4)");

    GltfFile no_position = triangle_file();
    no_position.doc["meshes"][0]["primitives"][0]["attributes"] = {{"NORMAL", 0}};
    EXPECT_EQ(error_of(no_position), "bad.gltf: meshes[0].primitives[0].attributes: no POSITION");

    GltfFile two_indices = triangle_file();
    two_indices.doc["accessors"][1]["count"] = 2;
    EXPECT_EQ(error_of(two_indices),
              "bad.gltf: meshes[0].primitives[0].indices: count 2 is not "
              "a multiple of 3 (mode TRIANGLES)");
}

TEST(GltfErrors, BadReferencesAndHierarchies) {
    GltfFile material = triangle_file({}, 3);
    EXPECT_EQ(
        error_of(material),
        "bad.gltf: meshes[0].primitives[0].material: material 3 does not exist (0 materials)");

    GltfFile child = triangle_file({{"children", {9}}});
    EXPECT_EQ(error_of(child), "bad.gltf: nodes[0].children[0]: node 9 does not exist (1 nodes)");

    GltfFile cycle = triangle_file({{"children", {0}}});
    EXPECT_EQ(error_of(cycle),
              "bad.gltf: nodes[0].children[0]: node 0 is reached twice (nodes must form a tree)");

    GltfFile mesh = triangle_file();
    mesh.doc["nodes"][0]["mesh"] = 4;
    EXPECT_EQ(error_of(mesh), "bad.gltf: nodes[0].mesh: mesh 4 does not exist (1 meshes)");

    GltfFile scene = triangle_file();
    scene.doc["scene"] = 2;
    EXPECT_EQ(error_of(scene), "bad.gltf: scene: scene 2 does not exist (1 scenes)");
}

TEST(GltfErrors, ValuesOutsideGltfRanges) {
    GltfFile base = triangle_file({}, 0);
    base.material({{"pbrMetallicRoughness", {{"baseColorFactor", {1.5, 0, 0, 1}}}}});
    EXPECT_EQ(error_of(base),
              "bad.gltf: materials[0].pbrMetallicRoughness.baseColorFactor: value "
              "1.5 is outside [0, 1]");

    GltfFile strength = triangle_file({}, 0);
    strength.material(
        {{"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", -1}}}}}});
    EXPECT_EQ(error_of(strength),
              "bad.gltf: materials[0].extensions."
              "KHR_materials_emissive_strength.emissiveStrength: must not be "
              "negative");

    GltfFile required = triangle_file();
    required.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    EXPECT_EQ(error_of(required),
              "bad.gltf: extensionsRequired: \"KHR_draco_mesh_compression\" is not supported");
}

TEST(GltfErrors, FilesTinygltfCannotReadAreOneLine) {
    // A missing .bin, broken JSON, a truncated .glb, a missing file: tinygltf's own reasons,
    // folded into one line that starts with the file.
    GltfFile f = triangle_file();
    const auto path = f.write("nobin");
    std::filesystem::remove(radbake_test::scratch_dir() / "nobin.bin");
    const std::string no_bin = without_dir(input_error([&] { read_gltf(path); }));
    EXPECT_EQ(no_bin.rfind("nobin.gltf: ", 0), 0u) << no_bin;

    const auto broken = write_file("broken.gltf", "{\"asset\": {\"version\": \"2.0\"},");
    EXPECT_EQ(without_dir(input_error([&] { read_gltf(broken); })).rfind("broken.gltf: ", 0), 0u);

    GltfFile g = triangle_file();
    const auto glb = g.write_glb("cut");
    std::filesystem::resize_file(glb, 30);
    EXPECT_EQ(without_dir(input_error([&] { read_gltf(glb); })).rfind("cut.glb: ", 0), 0u);

    EXPECT_EQ(
        without_dir(input_error([&] { read_gltf(radbake_test::scratch_dir() / "none.glb"); })),
        "none.glb: cannot open file");
}

TEST(GltfErrors, SceneFileNamesTheModel) {
    GltfFile f = triangle_file();
    f.doc["accessors"][1]["count"] = 2;
    f.write("inner");
    const auto scene = write_file("outer.json", R"({"objects": [{"mesh": "inner.gltf"}]})");
    EXPECT_EQ(without_dir(input_error([&] { load_scene(scene); })),
              "inner.gltf: meshes[0].primitives[0].indices: count 2 is not a multiple of 3 "
              "(mode TRIANGLES)");
}

}  // namespace
}  // namespace radbake::mesh
