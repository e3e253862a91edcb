// load_scene (mesh/scene_loader.cpp): the Cornell box against DESIGN.md's numbers, the data
// scenes, transforms and groups against hand-computed points, materials from MTL files, the
// framing camera of model files, and every bad input of docs/scene-format.md as a one-line
// InputError naming the file and the line or key.
#include "mesh/scene_loader.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <string>

#include "mesh/errors.h"
#include "mesh/input_files.h"

namespace radbake::mesh {
namespace {

using radbake_test::input_error;
using radbake_test::without_dir;
using radbake_test::write_file;

const std::filesystem::path k_data = RADBAKE_DATA_DIR;

// Fixture models next to the generated scene files: a triangle and a unit square, front +z.
void write_models() {
    write_file("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write_file("square.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
}

const char* k_materials =
    R"("materials": {"white": {"type": "diffuse", "reflectance": 0.5},
                     "lamp": {"type": "diffuse", "reflectance": 0.5, "emission": [1, 2, 3]},
                     "chrome": {"type": "mirror", "reflectance": [1, 1, 1]}})";

Scene load_text(const std::string& objects, const std::string& name = "scene.json") {
    write_models();
    return load_scene(
        write_file(name, std::string("{") + k_materials + ", \"objects\": [" + objects + "]}"));
}

std::string scene_error(const std::string& json) {
    write_models();
    const auto path = write_file("bad.json", json);
    return without_dir(input_error([&] { load_scene(path); }));
}

std::string objects_error(const std::string& objects) {
    return scene_error(std::string("{") + k_materials + ", \"objects\": [" + objects + "]}");
}

Vec3 normal_of(const TriangleMesh& m, std::size_t t) {
    const auto& tri = m.triangles[t];
    return (m.positions[tri[1]] - m.positions[tri[0]])
        .cross(m.positions[tri[2]] - m.positions[tri[0]])
        .normalized();
}

double area_of(const TriangleMesh& m) {
    double area = 0.0;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const auto& tri = m.triangles[t];
        area += 0.5 * (m.positions[tri[1]] - m.positions[tri[0]])
                          .cast<double>()
                          .cross((m.positions[tri[2]] - m.positions[tri[0]]).cast<double>())
                          .norm();
    }
    return area;
}

// Area of a planar quad from its diagonals, |d1 x d2| / 2: independent of the triangulation.
double quad_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& d) {
    return 0.5 * (c - a).cross(d - b).norm();
}

void expect_near(const Point3& a, const Point3& b, float tolerance = 1e-4f) {
    EXPECT_LT((a - b).norm(), tolerance)
        << "(" << a.transpose() << ") vs (" << b.transpose() << ")";
}

TEST(SceneLoader, CornellBoxCountsMaterialsAndCamera) {
    const Scene s = load_scene(k_data / "cornell-box/scene.json");
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
    ASSERT_EQ(s.meshes.size(), 8u);
    EXPECT_TRUE(s.spheres.empty());
    // 6 wall and light quads + 10 block quads, two triangles each.
    EXPECT_EQ(s.triangle_count(), 32u);
    ASSERT_EQ(s.materials.size(), 4u);
    std::map<std::string, const Material*> by_name;
    for (const Material& m : s.materials) by_name[m.name] = &m;
    ASSERT_TRUE(by_name.count("white") && by_name.count("red") && by_name.count("green") &&
                by_name.count("lamp"));
    EXPECT_TRUE((by_name["white"]->reflectance == Rgb(0.885809f, 0.698859f, 0.666422f)).all());
    EXPECT_TRUE((by_name["red"]->reflectance == Rgb(0.570068f, 0.0430135f, 0.0443706f)).all());
    EXPECT_TRUE((by_name["green"]->reflectance == Rgb(0.105421f, 0.37798f, 0.076425f)).all());
    EXPECT_TRUE((by_name["lamp"]->emission == Rgb(18.387f, 13.9873f, 6.75357f)).all());
    EXPECT_TRUE((by_name["lamp"]->reflectance == Rgb::Constant(0.78f)).all());
    for (const char* name : {"white", "red", "green"}) EXPECT_FALSE(by_name[name]->is_emissive());

    EXPECT_EQ(s.camera.position, Point3(278, 273, -800));
    EXPECT_EQ(s.camera.look_at, Point3(278, 273, -799));
    EXPECT_EQ(s.camera.up, Vec3(0, 1, 0));
    EXPECT_FLOAT_EQ(s.camera.fov_y_degrees, 39.3077f);
    EXPECT_EQ(s.camera.width, 256);
    EXPECT_EQ(s.camera.height, 256);
    // The same file gives the same hash.
    EXPECT_EQ(s.content_hash(), load_scene(k_data / "cornell-box/scene.json").content_hash());
}

TEST(SceneLoader, CameraTypesAndTheirLengths) {
    const Scene box = load_scene(k_data / "cornell-box/scene.json");
    EXPECT_EQ(box.camera.type, CameraType::pinhole);
    const Scene lens = load_scene(k_data / "scenes/cornell-thin-lens.json");
    EXPECT_EQ(lens.camera.type, CameraType::thin_lens);
    EXPECT_EQ(lens.camera.aperture_radius, 50.0f);
    EXPECT_EQ(lens.camera.focus_distance, 900.0f);
    EXPECT_FLOAT_EQ(lens.camera.fov_y_degrees, 39.3077f);
    const Scene ortho = load_scene(k_data / "scenes/cornell-orthographic.json");
    EXPECT_EQ(ortho.camera.type, CameraType::orthographic);
    EXPECT_EQ(ortho.camera.view_height, 620.0f);
    // The variants are the same box: the camera is not part of the content hash.
    EXPECT_EQ(lens.content_hash(), box.content_hash());
    EXPECT_EQ(ortho.content_hash(), box.content_hash());
}

TEST(SceneLoader, CornellBoxAreasAndNormalsPointIntoTheRoom) {
    const Scene s = load_scene(k_data / "cornell-box/scene.json");
    struct Expected {
        const char* name;
        const char* material;
        Vec3 normal;  // into the room; the left wall is not quite planar, hence the tolerance
        double area;
    };
    using V = Eigen::Vector3d;
    const Expected walls[] = {
        {"floor.obj", "white", Vec3(0, 1, 0),
         quad_area(V(552.8, 0, 0), V(0, 0, 0), V(0, 0, 559.2), V(549.6, 0, 559.2))},
        {"ceiling.obj", "white", Vec3(0, -1, 0),
         quad_area(V(556, 548.8, 0), V(556, 548.8, 559.2), V(0, 548.8, 559.2), V(0, 548.8, 0))},
        {"back.obj", "white", Vec3(0, 0, -1),
         quad_area(V(549.6, 0, 559.2), V(0, 0, 559.2), V(0, 548.8, 559.2), V(556, 548.8, 559.2))},
        {"right.obj", "green", Vec3(1, 0, 0),
         quad_area(V(0, 0, 559.2), V(0, 0, 0), V(0, 548.8, 0), V(0, 548.8, 559.2))},
        {"left.obj", "red", Vec3(-1, 0, 0), 0.0},
        {"light.obj", "lamp", Vec3(0, -1, 0), 130.0 * 105.0},
    };
    for (const Expected& e : walls) {
        SCOPED_TRACE(e.name);
        const TriangleMesh* mesh = nullptr;
        for (const TriangleMesh& m : s.meshes) {
            if (m.name == e.name) mesh = &m;
        }
        ASSERT_NE(mesh, nullptr);
        ASSERT_EQ(mesh->triangles.size(), 2u);
        for (std::size_t t = 0; t < 2; ++t) {
            EXPECT_GT(normal_of(*mesh, t).dot(e.normal), 0.9999f);
            EXPECT_EQ(s.materials[mesh->face_material[t]].name, e.material);
        }
        if (e.area > 0.0) {
            EXPECT_NEAR(area_of(*mesh), e.area, 1e-6 * e.area);
        }
    }
    // The light hangs 0.1 mm below the ceiling, inside the ceiling's outline.
    for (const TriangleMesh& m : s.meshes) {
        if (m.name != "light.obj") continue;
        for (const Point3& p : m.positions) EXPECT_FLOAT_EQ(p.y(), 548.7f);
    }
    // Blocks: five quads each, every normal points away from the block's centre.
    for (const char* name : {"short-block.obj", "tall-block.obj"}) {
        SCOPED_TRACE(name);
        for (const TriangleMesh& m : s.meshes) {
            if (m.name != name) continue;
            ASSERT_EQ(m.triangles.size(), 10u);
            Point3 centre = Point3::Zero();
            for (const Point3& p : m.positions) centre += p;
            centre /= static_cast<float>(m.positions.size());
            for (std::size_t t = 0; t < m.triangles.size(); ++t) {
                const auto& tri = m.triangles[t];
                const Point3 mid =
                    (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3;
                EXPECT_GT(normal_of(m, t).dot(mid - centre), 0.0f) << "triangle " << t;
            }
        }
    }
    // Short block top, (130,165,65) (82,165,225) (240,165,272) (290,165,114), faces up.
    for (const TriangleMesh& m : s.meshes) {
        if (m.name != "short-block.obj") continue;
        EXPECT_GT(normal_of(m, 0).y(), 0.9999f);
        EXPECT_GT(normal_of(m, 1).y(), 0.9999f);
    }
}

TEST(SceneLoader, CornellBoxPartsLoadAloneWithTheirMtl) {
    const Scene light = load_scene(k_data / "cornell-box/light.obj");
    ASSERT_EQ(light.materials.size(), 1u);
    EXPECT_EQ(light.materials[0].name, "lamp");
    EXPECT_TRUE((light.materials[0].emission == Rgb(18.387f, 13.9873f, 6.75357f)).all());
    EXPECT_TRUE(light.warnings.empty());
    const Scene left = load_scene(k_data / "cornell-box/left.obj");
    EXPECT_TRUE((left.materials[0].reflectance == Rgb(0.570068f, 0.0430135f, 0.0443706f)).all());
    EXPECT_EQ(left.warnings.size(), 1u);  // no emitter
}

TEST(SceneLoader, EmptyObjectListsLoad) {
    const Scene s = load_text(R"({"group": []}, {"group": [{"group": []}]})");
    EXPECT_TRUE(s.meshes.empty());
    EXPECT_TRUE(s.spheres.empty());
    EXPECT_EQ(s.materials.size(), 3u);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("no emitter"), std::string::npos);
}

TEST(SceneLoader, QuadsAreFanTriangulatedKeepingVertexOrder) {
    const Scene s = load_scene(k_data / "cornell-box/scene.json");
    const TriangleMesh& floor = s.meshes[0];
    ASSERT_EQ(floor.name, "floor.obj");
    ASSERT_EQ(floor.positions.size(), 4u);
    EXPECT_EQ(floor.positions[0], Point3(552.8f, 0, 0));
    EXPECT_EQ(floor.positions[3], Point3(549.6f, 0, 559.2f));
    EXPECT_EQ(floor.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(floor.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
}

TEST(SceneLoader, DataScenesLoad) {
    struct Expected {
        const char* file;
        std::size_t meshes, spheres;
    };
    for (const Expected& e :
         {Expected{"scenes/cornell-mirror-glass.json", 6, 2},
          Expected{"scenes/cornell-mirror.json", 7, 0}, Expected{"scenes/glass-sphere.json", 2, 1},
          Expected{"scenes/furnace.json", 1, 0}}) {
        SCOPED_TRACE(e.file);
        const Scene s = load_scene(k_data / e.file);
        EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
        EXPECT_EQ(s.meshes.size(), e.meshes);
        EXPECT_EQ(s.spheres.size(), e.spheres);
    }
    // Both spheres of cornell-mirror-glass rest on the floor (y = 0), inside the box.
    const Scene mg = load_scene(k_data / "scenes/cornell-mirror-glass.json");
    for (const Sphere& sp : mg.spheres) {
        EXPECT_FLOAT_EQ(sp.center.y() - sp.radius, 0.0f);
        EXPECT_GT(sp.center.x() - sp.radius, 0.0f);
        EXPECT_LT(sp.center.x() + sp.radius, 552.8f);
    }
    EXPECT_EQ(mg.materials[mg.spheres[0].material].type, MaterialType::mirror);
    EXPECT_EQ(mg.materials[mg.spheres[1].material].type, MaterialType::dielectric);
    EXPECT_FLOAT_EQ(mg.materials[mg.spheres[1].material].ior, 1.5f);

    // The mirror quad stands inside the box, turned 150 degrees about y from +z: it faces the
    // camera (-z) and leans towards the red wall (+x), which it shows the camera.
    const Scene mirror = load_scene(k_data / "scenes/cornell-mirror.json");
    const TriangleMesh& quad = mirror.meshes.back();
    EXPECT_EQ(mirror.materials[quad.face_material[0]].type, MaterialType::mirror);
    for (std::size_t t = 0; t < 2; ++t) {
        EXPECT_GT(normal_of(quad, t).dot(Vec3(0.5f, 0, -std::sqrt(0.75f))), 0.9999f);
    }
    EXPECT_NEAR(area_of(quad), 300.0 * 360.0, 1e-2);
    for (const Point3& p : quad.positions) {
        EXPECT_LT(p.z(), 559.2f);
        EXPECT_GT(p.x(), 0.0f);
        EXPECT_LT(p.x(), 549.6f);
        EXPECT_GT(p.y(), 0.0f);
        EXPECT_LT(p.y(), 548.7f);
    }

    // glass-sphere: floor faces up, lamp faces down, sphere above the floor.
    const Scene glass = load_scene(k_data / "scenes/glass-sphere.json");
    EXPECT_GT(normal_of(glass.meshes[0], 0).y(), 0.9999f);
    EXPECT_LT(normal_of(glass.meshes[1], 0).y(), -0.9999f);
    EXPECT_TRUE(glass.materials[glass.meshes[1].face_material[0]].is_emissive());
    EXPECT_GT(glass.spheres[0].center.y() - glass.spheres[0].radius, 0.0f);

    // furnace: closed cube, every face points inwards and has rho 0.5, emission 1; the camera is
    // inside.
    const Scene furnace = load_scene(k_data / "scenes/furnace.json");
    const TriangleMesh& cube = furnace.meshes[0];
    ASSERT_EQ(cube.triangles.size(), 12u);
    EXPECT_NEAR(area_of(cube), 6.0 * 200.0 * 200.0, 1e-3);
    for (std::size_t t = 0; t < cube.triangles.size(); ++t) {
        const auto& tri = cube.triangles[t];
        const Point3 mid =
            (cube.positions[tri[0]] + cube.positions[tri[1]] + cube.positions[tri[2]]) / 3;
        EXPECT_LT(normal_of(cube, t).dot(mid), 0.0f);
        const Material& m = furnace.materials[cube.face_material[t]];
        EXPECT_TRUE((m.reflectance == Rgb::Constant(0.5f)).all());
        EXPECT_TRUE((m.emission == Rgb::Ones()).all());
    }
    EXPECT_LT(furnace.camera.position.cwiseAbs().maxCoeff(), 100.0f);
}

TEST(SceneLoader, TranslateThenRotateDiffersFromRotateThenTranslate) {
    const float c = std::cos(0.5f), sn = std::sin(0.5f);  // 0.5 rad about z
    const double degrees = 0.5 * 180.0 / 3.14159265358979323846;
    const std::string rot = R"({"axis": [0, 0, 2], "degrees": )" + std::to_string(degrees) + "}";
    // One object: scale, then rotate, then translate: p' = R (S p) + t.
    const Scene one = load_text(R"({"mesh": "tri.obj", "material": "lamp",
        "transform": {"translate": [10, 20, 30], "rotate": )" +
                                rot + R"(, "scale": [2, 3, 4]}})");
    // A group that rotates an object translated inside it: p' = R (p + t).
    const Scene nested = load_text(R"({"group": [{"mesh": "tri.obj", "material": "lamp",
        "transform": {"translate": [10, 20, 30]}}], "transform": {"rotate": )" +
                                   rot + "}}");
    auto rz = [&](const Point3& p) {
        return Point3(c * p.x() - sn * p.y(), sn * p.x() + c * p.y(), p.z());
    };
    const Point3 corners[] = {Point3(0, 0, 0), Point3(1, 0, 0), Point3(0, 1, 0)};
    for (int k = 0; k < 3; ++k) {
        const Point3 scaled = corners[k].cwiseProduct(Point3(2, 3, 4));
        expect_near(one.meshes[0].positions[k], rz(scaled) + Point3(10, 20, 30));
        expect_near(nested.meshes[0].positions[k], rz(corners[k] + Point3(10, 20, 30)));
    }
    EXPECT_GT((one.meshes[0].positions[0] - nested.meshes[0].positions[0]).norm(), 1.0f);
    // Three levels compose parent * child: translations add up through groups.
    const Scene deep = load_text(R"({"group": [{"group": [{"mesh": "tri.obj", "material": "lamp",
        "transform": {"translate": [0, 0, 1]}}], "transform": {"translate": [0, 2, 0]}}],
        "transform": {"translate": [3, 0, 0], "scale": 10}})");
    expect_near(deep.meshes[0].positions[1], Point3(3 + 10, 20, 10));
}

TEST(SceneLoader, QuaternionEqualsAxisAngle) {
    const double angle = 70.0 * 3.14159265358979323846 / 180.0;
    const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
    const double w = std::cos(angle / 2), k = std::sin(angle / 2);
    char quaternion[200];
    // Not unit length: the loader normalises it.
    std::snprintf(quaternion, sizeof quaternion, "[%.17g, %.17g, %.17g, %.17g]", 3 * w,
                  3 * k * axis.x(), 3 * k * axis.y(), 3 * k * axis.z());
    const Scene by_quaternion = load_text(
        R"({"mesh": "square.obj", "material": "lamp", "transform": {"rotate": {"quaternion": )" +
        std::string(quaternion) + "}}}");
    const Scene by_axis = load_text(
        R"({"mesh": "square.obj", "material": "lamp", "transform": {"rotate": {"axis": [1, -2, 0.5], "degrees": 70}}})");
    const Eigen::AngleAxisf reference(static_cast<float>(angle), axis.cast<float>());
    const Point3 corners[] = {Point3(0, 0, 0), Point3(1, 0, 0), Point3(1, 1, 0), Point3(0, 1, 0)};
    for (int v = 0; v < 4; ++v) {
        expect_near(by_quaternion.meshes[0].positions[v], by_axis.meshes[0].positions[v], 1e-6f);
        expect_near(by_axis.meshes[0].positions[v], reference * corners[v], 1e-6f);
    }
}

TEST(SceneLoader, MirroringTransformKeepsFrontFacesFront) {
    // square.obj faces +z. Mirrored in x it still faces +z; mirrored in z it faces -z.
    const Scene mx = load_text(
        R"({"mesh": "square.obj", "material": "lamp", "transform": {"scale": [-1, 1, 1]}})");
    const Scene mz = load_text(
        R"({"mesh": "square.obj", "material": "lamp", "transform": {"scale": [1, 1, -1]}})");
    const Scene both = load_text(R"({"group": [{"mesh": "square.obj", "material": "lamp",
        "transform": {"scale": [-1, 1, 1]}}], "transform": {"scale": [1, -1, 1]}})");
    for (std::size_t t = 0; t < 2; ++t) {
        EXPECT_GT(normal_of(mx.meshes[0], t).z(), 0.9999f);
        EXPECT_LT(normal_of(mz.meshes[0], t).z(), -0.9999f);
        EXPECT_GT(normal_of(both.meshes[0], t).z(), 0.9999f);  // determinant +1: no flip
    }
    expect_near(mx.meshes[0].positions[1], Point3(-1, 0, 0));
    EXPECT_NEAR(area_of(mx.meshes[0]), 1.0, 1e-6);
}

TEST(SceneLoader, SpheresTakeSimilarityTransformsOnly) {
    const Scene s = load_text(R"({"group": [{"sphere": {"center": [1, 0, 0], "radius": 2},
        "material": "chrome", "transform": {"scale": 3}}],
        "transform": {"rotate": {"axis": [0, 0, 1], "degrees": 90}, "translate": [0, 0, 5]}},
        {"mesh": "tri.obj", "material": "lamp"})");
    ASSERT_EQ(s.spheres.size(), 1u);
    expect_near(s.spheres[0].center, Point3(0, 3, 5));
    EXPECT_NEAR(s.spheres[0].radius, 6.0f, 1e-5f);
    EXPECT_EQ(s.materials[s.spheres[0].material].name, "chrome");
    EXPECT_EQ(s.spheres[0].name, "objects[0].group[0]");
    // A negative uniform scale is still a similarity.
    const Scene neg =
        load_text(R"({"sphere": {"center": [1, 2, 3], "radius": 1}, "material": "lamp",
        "transform": {"scale": -2}})");
    expect_near(neg.spheres[0].center, Point3(-2, -4, -6));
    EXPECT_NEAR(neg.spheres[0].radius, 2.0f, 1e-6f);
    EXPECT_EQ(objects_error(R"({"group": [{"sphere": {"center": [0, 0, 0], "radius": 1},
        "material": "chrome", "transform": {"rotate": {"axis": [1, 1, 0], "degrees": 30}}}],
        "transform": {"scale": [1, 2, 1]}})"),
              "bad.json: objects[0].group[0]: a sphere cannot take a non-uniform scale");
}

TEST(SceneLoader, MeshMaterialOverridesMtlAndMtlNamesStayDistinctPerFile) {
    const Scene s = load_scene(k_data / "test/clash.json");
    // JSON "paint", clash-a.mtl's "paint", clash-b.mtl's "paint": three materials; clash-a used
    // twice shares one.
    ASSERT_EQ(s.materials.size(), 3u);
    EXPECT_EQ(s.materials[0].name, "paint");
    EXPECT_EQ(s.materials[1].name, "paint (clash-a.mtl)");
    EXPECT_EQ(s.materials[2].name, "paint (clash-b.mtl)");
    ASSERT_EQ(s.meshes.size(), 4u);
    EXPECT_EQ(s.meshes[0].face_material[0], 1u);
    EXPECT_EQ(s.meshes[1].face_material[0], 2u);
    EXPECT_EQ(s.meshes[2].face_material[0], 1u);
    EXPECT_EQ(s.meshes[3].face_material[0], 0u);
    EXPECT_TRUE((s.materials[1].reflectance == Rgb(0.7f, 0.1f, 0.1f)).all());
    EXPECT_TRUE((s.materials[2].reflectance == Rgb(0.1f, 0.1f, 0.7f)).all());
    EXPECT_TRUE(s.warnings.empty());
}

TEST(SceneLoader, ObjModelTakesItsMtlMaterials) {
    const Scene s = load_scene(k_data / "test/materials.obj");
    ASSERT_EQ(s.meshes.size(), 1u);
    const TriangleMesh& m = s.meshes[0];
    ASSERT_EQ(m.triangles.size(), 10u);
    auto material_of_square = [&](int square) -> const Material& {
        EXPECT_EQ(m.face_material[2 * square], m.face_material[2 * square + 1]);
        return s.materials[m.face_material[2 * square]];
    };
    EXPECT_TRUE((material_of_square(0).reflectance == Rgb::Constant(0.8f)).all());
    EXPECT_EQ(material_of_square(0).type, MaterialType::diffuse);
    EXPECT_EQ(material_of_square(1).name, "paint");
    EXPECT_TRUE((material_of_square(1).reflectance == Rgb(0.6f, 0.5f, 0.4f)).all());
    EXPECT_TRUE((material_of_square(2).emission == Rgb(4, 3, 2)).all());
    EXPECT_EQ(material_of_square(3).type, MaterialType::mirror);
    EXPECT_TRUE((material_of_square(3).reflectance == Rgb::Constant(0.9f)).all());
    EXPECT_EQ(material_of_square(4).type, MaterialType::dielectric);
    EXPECT_FLOAT_EQ(material_of_square(4).ior, 1.45f);
    // Only the materials in use: default, paint, lamp, chrome, glass ("unused" is not).
    EXPECT_EQ(s.materials.size(), 5u);
    EXPECT_TRUE(s.warnings.empty());
}

// Projects `p` with the pinhole model of DESIGN.md; returns pixel coordinates.
Eigen::Vector2f project(const Camera& c, const Point3& p) {
    const Vec3 forward = (c.look_at - c.position).normalized();
    const Vec3 right = forward.cross(c.up).normalized();
    const Vec3 up = right.cross(forward);
    const Vec3 d = p - c.position;
    const float depth = d.dot(forward);
    const float t = std::tan(0.5f * c.fov_y_degrees * k_pi / 180.0f);
    const float x = d.dot(right) / (depth * t * c.width / c.height);
    const float y = d.dot(up) / (depth * t);
    return {0.5f * (x + 1) * c.width, 0.5f * (1 - y) * c.height};
}

TEST(SceneLoader, ModelCameraFramesTheBoundingSphere) {
    for (const auto& [width, height] : {std::pair{256, 256}, {400, 100}, {100, 300}}) {
        SCOPED_TRACE(std::to_string(width) + "x" + std::to_string(height));
        LoadOptions options;
        options.width = width;
        options.height = height;
        const Scene s = load_scene(k_data / "test/materials.obj", options);
        const Camera& c = s.camera;
        EXPECT_EQ(c.width, width);
        EXPECT_EQ(c.height, height);
        EXPECT_FLOAT_EQ(c.fov_y_degrees, 40.0f);
        // Looks along -z from the +z side, at the centre of the box [0, 5] x [0, 1] x {0}.
        const Vec3 forward = (c.look_at - c.position).normalized();
        EXPECT_GT(forward.dot(Vec3(0, 0, -1)), 0.99999f);
        expect_near(c.look_at, Point3(2.5f, 0.5f, 0));
        // Every point of the bounding sphere projects inside the image; the sphere touches the
        // narrower side of the view (it is framed, not lost in the distance).
        const Point3 centre(2.5f, 0.5f, 0);
        const float radius = 0.5f * std::sqrt(26.0f);
        float max_x = 0, max_y = 0;
        for (int i = 0; i < 2000; ++i) {
            const float z = 1 - 2 * (i + 0.5f) / 2000, phi = 2.399963f * i;
            const float r = std::sqrt(1 - z * z);
            const Point3 p = centre + radius * Point3(r * std::cos(phi), r * std::sin(phi), z);
            const Eigen::Vector2f px = project(c, p);
            const float slack = 1e-3f * static_cast<float>(std::max(width, height));
            EXPECT_GE(px.x(), -slack);
            EXPECT_LE(px.x(), static_cast<float>(width) + slack);
            EXPECT_GE(px.y(), -slack);
            EXPECT_LE(px.y(), static_cast<float>(height) + slack);
            max_x = std::max(max_x, std::abs(px.x() - 0.5f * width) / (0.5f * width));
            max_y = std::max(max_y, std::abs(px.y() - 0.5f * height) / (0.5f * height));
        }
        EXPECT_GT(std::max(max_x, max_y), 0.95f);
    }
    // Scene files keep their camera; options still override the image size.
    LoadOptions options;
    options.width = 64;
    const Scene box = load_scene(k_data / "cornell-box/scene.json", options);
    EXPECT_EQ(box.camera.width, 64);
    EXPECT_EQ(box.camera.height, 256);
    EXPECT_EQ(box.camera.position, Point3(278, 273, -800));
}

TEST(SceneLoader, DegenerateFacesAreDroppedAndCounted) {
    const Scene s = load_scene(k_data / "test/degenerate.obj");
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].triangles.size(), 3u);
    EXPECT_EQ(s.meshes[0].positions.size(), 4u);  // the four coinciding vertices are unused
    ASSERT_EQ(s.warnings.size(), 2u);
    EXPECT_EQ(s.warnings[0],
              (k_data / "test/degenerate.obj").string() + ": dropped 3 degenerate faces");
    EXPECT_NE(s.warnings[1].find("no emitter"), std::string::npos);
}

TEST(SceneLoader, NoEmitterIsAWarningNotAnError) {
    const Scene s = load_text(R"({"mesh": "square.obj", "material": "white"},
        {"mesh": "tri.obj"})",
                              "dark.json");
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_EQ(
        without_dir(s.warnings[0]),
        "dark.json: no emitter (no surface uses an emissive material); the render will be black");
    // An emissive material that is defined but not used still leaves the scene dark.
    EXPECT_EQ(s.meshes.size(), 2u);
    // tri.obj has no MTL: default grey.
    EXPECT_TRUE(
        (s.materials[s.meshes[1].face_material[0]].reflectance == Rgb::Constant(0.8f)).all());
    EXPECT_EQ(s.materials[s.meshes[1].face_material[0]].name, "default");
}

TEST(SceneLoader, ContentHashFollowsMaterialsAndGeometryNotCamera) {
    const Scene a = load_text(R"({"mesh": "square.obj", "material": "lamp"})");
    Scene b = a;
    EXPECT_EQ(a.content_hash(), b.content_hash());
    b.materials[0].reflectance[1] = 0.51f;
    EXPECT_NE(a.content_hash(), b.content_hash());
    Scene c = a;
    c.materials[1].emission[2] = 3.5f;
    EXPECT_NE(a.content_hash(), c.content_hash());
    Scene d = a;
    d.camera.fov_y_degrees = 10;
    EXPECT_EQ(a.content_hash(), d.content_hash());
    // Changing a material in the file changes the hash of what is loaded.
    write_models();
    const auto path = write_file(
        "hash.json", std::string("{") + k_materials +
                         R"(, "objects": [{"mesh": "square.obj", "material": "lamp"}]})");
    const std::uint64_t before = load_scene(path).content_hash();
    write_file("hash.json", R"({"materials": {"white": {"type": "diffuse", "reflectance": 0.5},
        "lamp": {"type": "diffuse", "reflectance": 0.5, "emission": [1, 2, 3.25]},
        "chrome": {"type": "mirror", "reflectance": [1, 1, 1]}},
        "objects": [{"mesh": "square.obj", "material": "lamp"}]})");
    EXPECT_NE(load_scene(path).content_hash(), before);
    EXPECT_EQ(load_text(R"({"mesh": "square.obj", "material": "lamp"})").content_hash(),
              a.content_hash());
}

TEST(SceneLoader, JsonSyntaxErrorsGiveLineAndColumn) {
    auto starts_with = [](const std::string& message, const std::string& prefix) {
        EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
    };
    // Line and column of the last character nlohmann read: the offending one, or the end of
    // the offending token.
    starts_with(scene_error("{\n  \"objects\": [\n    {\"mesh\": \"tri.obj\",}\n  ]\n}\n"),
                "bad.json:3:24: syntax error while parsing object key");
    starts_with(scene_error("{\"objects\": [] \"camera\": {}}"), "bad.json:1:23: syntax error");
    starts_with(scene_error("{\"objects\": [\n"), "bad.json:2:1: syntax error");
    starts_with(scene_error("{\"objects\": [{\"sphere\": {\"center\": [0, NaN, 0]}}]}"),
                "bad.json:1:40: syntax error");
    starts_with(scene_error("{\n\n   x\n}"), "bad.json:3:4: syntax error");
    starts_with(scene_error(""), "bad.json:1:1: syntax error");
    // A number too large for a double is nlohmann's out_of_range error, found in the text
    // (line 4: the materials of k_materials take lines 1 to 3).
    EXPECT_EQ(objects_error(R"({"mesh": "tri.obj",
        "transform": {"translate": [0, 1e999, 0]}})"),
              "bad.json:4:40: number overflow parsing '1e999'");
}

TEST(SceneLoader, BadScenesNameFileAndKey) {
    const std::string m = k_materials;
    auto with_camera = [&](const std::string& camera) {
        return scene_error("{" + m + R"(, "objects": [], "camera": )" + camera + "}");
    };
    auto with_material = [&](const std::string& material) {
        return scene_error(R"({"materials": {"x": )" + material + R"(}, "objects": []})");
    };
    // Unknown keys anywhere.
    EXPECT_EQ(scene_error(R"({"objects": [], "lights": []})"),
              "bad.json: lights: unknown key (expected one of: camera, materials, objects, sky)");
    EXPECT_EQ(
        with_camera(R"({"position": [0, 0, 0], "look_at": [0, 0, 1], "fov_y": 40, "fov": 3})"),
        "bad.json: camera.fov: unknown key (expected one of: type, position, look_at, up, fov_y, "
        "width, height)");
    EXPECT_EQ(with_material(R"({"type": "mirror", "reflectance": 1, "emission": 2})"),
              "bad.json: materials.x.emission: unknown key (expected one of: type, reflectance)");
    EXPECT_EQ(
        objects_error(
            R"({"mesh": "tri.obj", "transform": {"rotate": {"axis": [0, 1, 0], "degrees": 4, "angle": 3}}})"),
        "bad.json: objects[0].transform.rotate.angle: unknown key (expected one of: axis, degrees, "
        "quaternion)");
    EXPECT_EQ(objects_error(R"({"group": [{"mesh": "tri.obj", "colour": "red"}]})"),
              "bad.json: objects[0].group[0].colour: unknown key (expected one of: mesh, material, "
              "transform)");
    EXPECT_EQ(
        objects_error(R"({"sphere": {"centre": [0, 0, 0], "radius": 1}, "material": "white"})"),
        "bad.json: objects[0].sphere.centre: unknown key (expected one of: center, radius)");
    // Unknown material names.
    EXPECT_EQ(
        objects_error(
            R"({"mesh": "tri.obj"}, {"mesh": "tri.obj"}, {"mesh": "tri.obj", "material": "chrom"})"),
        "bad.json: objects[2].material: unknown material \"chrom\" (defined: chrome, lamp, white)");
    EXPECT_EQ(objects_error(R"({"sphere": {"center": [0, 0, 0], "radius": 1}})"),
              "bad.json: objects[0]: a sphere needs a \"material\"");
    // Wrong JSON types.
    EXPECT_EQ(scene_error(R"({"objects": {}})"), "bad.json: objects: expected an array of objects");
    EXPECT_EQ(objects_error(R"({"mesh": 3})"),
              "bad.json: objects[0].mesh: expected a string, got number");
    EXPECT_EQ(objects_error(R"({"mesh": "tri.obj", "transform": {"translate": [1, 2]}})"),
              "bad.json: objects[0].transform.translate: expected an array of 3 numbers, got an "
              "array of 2");
    EXPECT_EQ(objects_error(R"({"mesh": "tri.obj", "transform": {"translate": [1, "2", 3]}})"),
              "bad.json: objects[0].transform.translate[1]: expected a number, got string");
    EXPECT_EQ(
        with_camera(R"({"position": [0, 0, 0], "look_at": [0, 0, 1], "fov_y": 40, "width": 12.5})"),
        "bad.json: camera.width: expected a positive integer, got number");
    EXPECT_EQ(with_material(R"({"type": "diffuse", "reflectance": "grey"})"),
              "bad.json: materials.x.reflectance: expected a number or an array of 3 numbers, got "
              "string");
    EXPECT_EQ(with_material("[1, 2]"), "bad.json: materials.x: expected an object, got array");
    EXPECT_EQ(objects_error("3"), "bad.json: objects[0]: expected an object, got number");
    EXPECT_EQ(
        objects_error(R"({"mesh": "tri.obj", "sphere": {}})"),
        "bad.json: objects[0]: an object needs exactly one of \"mesh\", \"sphere\" or \"group\"");
    EXPECT_EQ(
        objects_error(R"({"material": "white"})"),
        "bad.json: objects[0]: an object needs exactly one of \"mesh\", \"sphere\" or \"group\"");
    // Numbers that do not fit in single precision (JSON has no NaN or infinity literal).
    EXPECT_EQ(
        objects_error(R"({"mesh": "tri.obj", "transform": {"translate": [0, 1e300, 0]}})"),
        "bad.json: objects[0].transform.translate[1]: number is not finite in single precision");
    EXPECT_EQ(
        objects_error(R"({"sphere": {"center": [0, 0, 1e39], "radius": 1}, "material": "white"})"),
        "bad.json: objects[0].sphere.center[2]: number is not finite in single precision");
    // Material values out of range.
    EXPECT_EQ(
        with_material(R"({"type": "diffuse", "reflectance": [0.5, 1, 0.5]})"),
        "bad.json: materials.x.reflectance: diffuse reflectance [0.5, 1, 0.5] is outside [0, 1)");
    EXPECT_EQ(with_material(R"({"type": "diffuse", "reflectance": -0.25})"),
              "bad.json: materials.x.reflectance: diffuse reflectance [-0.25, -0.25, -0.25] is "
              "outside [0, 1)");
    EXPECT_EQ(
        with_material(R"({"type": "mirror", "reflectance": [1, 1.01, 1]})"),
        "bad.json: materials.x.reflectance: mirror reflectance [1, 1.01, 1] is outside [0, 1]");
    EXPECT_EQ(with_material(R"({"type": "diffuse", "reflectance": 0.5, "emission": [1, -1, 1]})"),
              "bad.json: materials.x.emission: emission [1, -1, 1] is negative");
    EXPECT_EQ(with_material(R"({"type": "dielectric", "ior": 0})"),
              "bad.json: materials.x.ior: ior must be positive");
    EXPECT_EQ(with_material(R"({"type": "dielectric", "ior": -1.5})"),
              "bad.json: materials.x.ior: ior must be positive");
    EXPECT_EQ(with_material(R"({"type": "plastic"})"),
              "bad.json: materials.x.type: unknown material type \"plastic\" (expected diffuse, "
              "mirror or dielectric)");
    EXPECT_EQ(with_material(R"({"reflectance": 0.5})"),
              "bad.json: materials.x: missing \"type\" (diffuse, mirror or dielectric)");
    // Spheres, transforms, camera.
    EXPECT_EQ(
        objects_error(R"({"sphere": {"center": [0, 0, 0], "radius": 0}, "material": "white"})"),
        "bad.json: objects[0].sphere.radius: must be positive");
    EXPECT_EQ(
        objects_error(R"({"sphere": {"center": [0, 0, 0], "radius": -2}, "material": "white"})"),
        "bad.json: objects[0].sphere.radius: must be positive");
    EXPECT_EQ(objects_error(R"({"mesh": "tri.obj", "transform": {"scale": [1, 0, 1]}})"),
              "bad.json: objects[0].transform.scale: scale must not be zero");
    EXPECT_EQ(objects_error(
                  R"({"mesh": "tri.obj", "transform": {"rotate": {"quaternion": [0, 0, 0, 0]}}})"),
              "bad.json: objects[0].transform.rotate.quaternion: quaternion is zero");
    EXPECT_EQ(
        objects_error(
            R"({"mesh": "tri.obj", "transform": {"rotate": {"axis": [0, 0, 0], "degrees": 5}}})"),
        "bad.json: objects[0].transform.rotate.axis: axis is zero");
    EXPECT_EQ(
        objects_error(R"({"mesh": "tri.obj", "transform": {"rotate": {"degrees": 5}}})"),
        "bad.json: objects[0].transform.rotate: needs \"axis\" and \"degrees\", or \"quaternion\"");
    // Camera types and their keys.
    const std::string eye = R"("position": [0, 0, 0], "look_at": [0, 0, 1], )";
    EXPECT_EQ(with_camera("{" + eye + R"("type": "fisheye", "fov_y": 40})"),
              "bad.json: camera.type: unknown camera type \"fisheye\" (expected pinhole, "
              "thin-lens or orthographic)");
    EXPECT_EQ(with_camera("{" + eye + R"("fov_y": 40, "focus_distance": 3})"),
              "bad.json: camera.focus_distance: unknown key (expected one of: type, position, "
              "look_at, up, fov_y, width, height)");
    EXPECT_EQ(with_camera("{" + eye + R"("type": "orthographic", "fov_y": 40, "view_height": 1})"),
              "bad.json: camera.fov_y: unknown key (expected one of: type, position, look_at, up, "
              "view_height, width, height)");
    EXPECT_EQ(with_camera("{" + eye + R"("type": "orthographic"})"),
              "bad.json: camera: missing \"view_height\"");
    EXPECT_EQ(with_camera("{" + eye + R"("type": "thin-lens", "fov_y": 40, "aperture_radius": 1})"),
              "bad.json: camera: missing \"focus_distance\"");
    EXPECT_EQ(with_camera("{" + eye +
                          R"("type": "thin-lens", "fov_y": 40, "aperture_radius": -0.5,
                              "focus_distance": 2})"),
              "bad.json: camera.aperture_radius: must be zero or more");
    EXPECT_EQ(with_camera("{" + eye +
                          R"("type": "thin-lens", "fov_y": 40, "aperture_radius": 0.5,
                              "focus_distance": 0})"),
              "bad.json: camera.focus_distance: must be positive");
    // Lengths are bounded like coordinates (mesh::k_max_coordinate): they move ray origins.
    EXPECT_EQ(with_camera("{" + eye +
                          R"("type": "thin-lens", "fov_y": 40, "aperture_radius": 1e16,
                              "focus_distance": 2})"),
              "bad.json: camera.aperture_radius: is beyond 1e15, the largest length radbake "
              "accepts");
    EXPECT_EQ(with_camera("{" + eye +
                          R"("type": "thin-lens", "fov_y": 40, "aperture_radius": 0.5,
                              "focus_distance": 3e30})"),
              "bad.json: camera.focus_distance: is beyond 1e15, the largest length radbake "
              "accepts");
    EXPECT_EQ(with_camera("{" + eye + R"("type": "orthographic", "view_height": 2e15})"),
              "bad.json: camera.view_height: is beyond 1e15, the largest length radbake accepts");
    EXPECT_EQ(with_camera("{" + eye + R"("type": "orthographic", "view_height": "big"})"),
              "bad.json: camera.view_height: expected a number, got string");
    EXPECT_EQ(with_camera("{" + eye + R"("type": 3, "fov_y": 40})"),
              "bad.json: camera.type: expected a string, got number");
    EXPECT_EQ(with_camera(R"({"position": [0, 0, 0], "look_at": [0, 0, 1], "fov_y": 180})"),
              "bad.json: camera.fov_y: must be between 0 and 180 degrees");
    EXPECT_EQ(with_camera(R"({"position": [0, 0, 0], "look_at": [0, 0, 0], "fov_y": 40})"),
              "bad.json: camera.look_at: equals camera.position");
    EXPECT_EQ(with_camera(R"({"position": [0, 0, 0], "look_at": [0, 5, 0], "fov_y": 40})"),
              "bad.json: camera.up: is zero or parallel to the view direction");
    EXPECT_EQ(with_camera(R"({"position": [0, 0, 0], "fov_y": 40})"),
              "bad.json: camera: missing \"look_at\"");
    EXPECT_EQ(
        with_camera(R"({"position": [0, 0, 0], "look_at": [0, 0, 1], "fov_y": 40, "height": 0})"),
        "bad.json: camera.height: must be a positive integer up to 1048576");
    EXPECT_EQ(scene_error(R"({"materials": {}})"), "bad.json: missing \"objects\"");
    EXPECT_EQ(objects_error(R"({"mesh": "tri.obj"}, {"group": [{"mesh": "tri.obj"},
        {"mesh": "tri.obj", "transform": {"scale": 2, "scale": 3}}]})"),
              "bad.json: objects[1].group[1].transform.scale: duplicate key");
    EXPECT_EQ(scene_error(R"({"objects": [], "objects": []})"), "bad.json: objects: duplicate key");
    EXPECT_EQ(scene_error("[]"), "bad.json: expected an object, got array");
}

TEST(SceneLoader, BadReferencedFilesNameTheirLine) {
    // Missing files: the scene file itself, a mesh it names, an MTL an OBJ names.
    EXPECT_EQ(
        without_dir(input_error([] { load_scene(radbake_test::scratch_dir() / "nothing.json"); })),
        "nothing.json: cannot open: no such file");
    EXPECT_EQ(objects_error(R"({"mesh": "flor.obj"})"),
              "bad.json: objects[0].mesh: cannot open \"flor.obj\" (flor.obj): no such file");
    write_file("model.txt", "v 0 0 0\n");
    EXPECT_EQ(objects_error(R"({"mesh": "model.txt"})"),
              "bad.json: objects[0].mesh: unsupported model format \".txt\" (expected .obj, .ply, "
              ".off, .gltf or .glb)");
    write_file(
        "nomtl.obj",
        "# no such library\nmtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    EXPECT_EQ(objects_error(R"({"mesh": "nomtl.obj"})"),
              "nomtl.obj:2: cannot open MTL file \"missing.mtl\"");
    // With a material override the MTL is not needed.
    EXPECT_EQ(load_text(R"({"mesh": "nomtl.obj", "material": "lamp"})").triangle_count(), 1u);
    write_file("one.mtl", "newmtl a\nKd 0.5 0.5 0.5\n");
    write_file("wrongname.obj", "mtllib one.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl b\nf 1 2 3\n");
    EXPECT_EQ(objects_error(R"({"mesh": "wrongname.obj"})"),
              "wrongname.obj:5: usemtl \"b\": no such material in one.mtl");
    write_file("badmtl.mtl", "newmtl a\nKd 0.5 1.5 0.5\n");
    write_file("badmtl.obj", "mtllib badmtl.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    EXPECT_EQ(
        objects_error(R"({"mesh": "badmtl.obj"})"),
        "badmtl.mtl:2: diffuse reflectance Kd 0.5 1.5 0.5 is outside [0, 1) (material \"a\")");
    write_file("floor.obj",
               "# eight corners, six faces, then a bad one\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv "
               "0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
               "f 1 2 3\nf 2 4 3\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\n\nf 1 2 9\n");
    EXPECT_EQ(objects_error(R"({"mesh": "floor.obj"})"),
              "floor.obj:17: face index 9 out of range (8 vertices)");
    // Model files by themselves.
    EXPECT_EQ(without_dir(input_error([] { load_scene(write_file("model.stl", "solid")); })),
              "model.stl: unknown scene format \".stl\" (expected .json, .obj, .ply, .off, .gltf "
              "or .glb)");
    LoadOptions zero;
    zero.height = 0;
    EXPECT_EQ(input_error([&] { load_scene(k_data / "test/cube.off", zero); }),
              "option height: must be a positive number of pixels");
}

TEST(SceneLoader, PathsAreRelativeToTheSceneFileAndAbsolutePathsWork) {
    // Load the Cornell box by a relative path from another working directory.
    const std::filesystem::path before = std::filesystem::current_path();
    std::filesystem::current_path(k_data / "test");
    const Scene s = load_scene("../cornell-box/scene.json");
    std::filesystem::current_path(before);
    EXPECT_EQ(s.triangle_count(), 32u);
    // A scene in the scratch folder naming fixtures by absolute path, in all three formats.
    const std::string cube = (k_data / "test/cube").string();
    const Scene abs = load_scene(write_file(
        "absolute.json", R"({"materials": {"lamp":
        {"type": "diffuse", "reflectance": 0.5, "emission": 1}}, "objects": [
        {"mesh": ")" + cube + R"(.off", "material": "lamp", "transform": {"scale": 2}},
        {"mesh": ")" + cube +
                             R"(-ascii.ply", "material": "lamp", "transform": {"scale": [1, 2, 3]}},
        {"mesh": ")" + cube + R"(-binary.ply", "material": "lamp"}]})"));
    ASSERT_EQ(abs.meshes.size(), 3u);
    EXPECT_NEAR(area_of(abs.meshes[0]), 24.0, 1e-4);
    EXPECT_NEAR(area_of(abs.meshes[1]), 2 * (2.0 + 3.0 + 6.0), 1e-4);
    EXPECT_NEAR(area_of(abs.meshes[2]), 6.0, 1e-6);
    EXPECT_TRUE(abs.warnings.empty());
}

TEST(SceneLoader, CommandLineReportsBadInputWithExitCode2) {
    const auto scene = write_file("cli.json", "{\"objects\": [{\"mesh\": \"none.obj\"}]}");
    const auto err = radbake_test::scratch_dir() / "cli.err";
    const std::string command = std::string(RADBAKE_BINARY) + " -q render " + scene.string() +
                                " -o " + (radbake_test::scratch_dir() / "cli.exr").string() +
                                " 2> " + err.string();
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2);
    std::ifstream in(err);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(without_dir(line),
              "radbake: error: cli.json: objects[0].mesh: cannot open \"none.obj\" (none.obj): no "
              "such file");
}

TEST(SceneLoader, SceneFileWithoutCameraGetsAFramingCamera) {
    write_models();
    const auto path = write_file("nocamera.json", R"({"objects": [{"mesh": "square.obj",
        "transform": {"translate": [10, 0, 0]}}]})");
    const Scene s = load_scene(path);
    expect_near(s.camera.look_at, Point3(10.5f, 0.5f, 0));
    EXPECT_GT(s.camera.position.z(), 1.0f);
}

}  // namespace
}  // namespace radbake::mesh
