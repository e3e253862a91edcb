#include "mesh/patches.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "mesh/texture.h"

namespace radbake::mesh {
namespace {

Scene cornell_box() { return load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json"); }

Material diffuse(const char* name, float rho, float emission = 0) {
    Material m;
    m.name = name;
    m.reflectance = Rgb::Constant(rho);
    m.emission = Rgb::Constant(emission);
    return m;
}

/// Axis-aligned closed cube [0, s]^3, faces wound outward.
TriangleMesh cube(float s) {
    TriangleMesh m;
    m.name = "cube";
    for (int i = 0; i < 8; ++i) {
        m.positions.emplace_back(s * float(i & 1), s * float((i >> 1) & 1),
                                 s * float((i >> 2) & 1));
    }
    const std::array<std::array<std::uint32_t, 4>, 6> quads = {
        {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
    for (const auto& q : quads) {
        m.triangles.push_back({q[0], q[1], q[2]});
        m.triangles.push_back({q[0], q[2], q[3]});
    }
    m.face_material.assign(m.triangles.size(), 0);
    return m;
}

double longest_edge(const PatchMesh& mesh, const Patch& p) {
    double l = 0;
    for (int e = 0; e < 3; ++e) {
        l = std::max(
            l,
            double(
                (mesh.positions[p.vertices[e]] - mesh.positions[p.vertices[(e + 1) % 3]]).norm()));
    }
    return l;
}

double smallest_angle(const Point3& a, const Point3& b, const Point3& c) {
    auto angle = [](const Point3& p, const Point3& q, const Point3& r) {
        const Eigen::Vector3d u = (q - p).cast<double>().normalized();
        const Eigen::Vector3d v = (r - p).cast<double>().normalized();
        return std::acos(std::clamp(u.dot(v), -1.0, 1.0));
    };
    return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

/// V - E + F of the patch mesh, counting each undirected edge once.
long euler_characteristic(const PatchMesh& mesh) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    std::set<std::uint32_t> vertices;
    for (const Patch& p : mesh.patches) {
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t a = p.vertices[e], b = p.vertices[(e + 1) % 3];
            edges.insert({std::min(a, b), std::max(a, b)});
            vertices.insert(a);
        }
    }
    return long(vertices.size()) - long(edges.size()) + long(mesh.patches.size());
}

TEST(Patches, EveryPatchEdgeIsAtMostMaxEdge) {
    const Scene scene = cornell_box();
    for (const float max_edge : {200.0f, 75.0f, 31.0f}) {
        PatchOptions options;
        options.max_edge = max_edge;
        const PatchMesh mesh = make_patches(scene, options);
        ASSERT_FALSE(mesh.patches.empty());
        EXPECT_EQ(mesh.max_edge, max_edge);
        double worst = 0;
        for (const Patch& p : mesh.patches) worst = std::max(worst, longest_edge(mesh, p));
        EXPECT_LE(worst, max_edge) << "max_edge " << max_edge;
        EXPECT_GT(worst, 0.5 * max_edge) << "cut much finer than asked";
    }
}

TEST(Patches, AreasSumToTheDiffuseAreaOfTheScene) {
    const Scene scene = cornell_box();
    const double area = diffuse_area(scene);
    // Every surface of the box is diffuse (the lamp too): its area by hand from the published
    // corners (docs/design.md), each quad as two triangles.
    using Quad = std::array<std::array<double, 3>, 4>;
    const std::vector<Quad> quads = {
        {{{552.8, 0, 0}, {0, 0, 0}, {0, 0, 559.2}, {549.6, 0, 559.2}}},
        {{{556, 548.8, 0}, {556, 548.8, 559.2}, {0, 548.8, 559.2}, {0, 548.8, 0}}},
        {{{549.6, 0, 559.2}, {0, 0, 559.2}, {0, 548.8, 559.2}, {556, 548.8, 559.2}}},
        {{{0, 0, 559.2}, {0, 0, 0}, {0, 548.8, 0}, {0, 548.8, 559.2}}},
        {{{552.8, 0, 0}, {549.6, 0, 559.2}, {556, 548.8, 559.2}, {556, 548.8, 0}}},
        {{{343, 548.7, 227}, {343, 548.7, 332}, {213, 548.7, 332}, {213, 548.7, 227}}},
        {{{130, 165, 65}, {82, 165, 225}, {240, 165, 272}, {290, 165, 114}}},
        {{{290, 0, 114}, {290, 165, 114}, {240, 165, 272}, {240, 0, 272}}},
        {{{130, 0, 65}, {130, 165, 65}, {290, 165, 114}, {290, 0, 114}}},
        {{{82, 0, 225}, {82, 165, 225}, {130, 165, 65}, {130, 0, 65}}},
        {{{240, 0, 272}, {240, 165, 272}, {82, 165, 225}, {82, 0, 225}}},
        {{{423, 330, 247}, {265, 330, 296}, {314, 330, 456}, {472, 330, 406}}},
        {{{423, 0, 247}, {423, 330, 247}, {472, 330, 406}, {472, 0, 406}}},
        {{{472, 0, 406}, {472, 330, 406}, {314, 330, 456}, {314, 0, 456}}},
        {{{314, 0, 456}, {314, 330, 456}, {265, 330, 296}, {265, 0, 296}}},
        {{{265, 0, 296}, {265, 330, 296}, {423, 330, 247}, {423, 0, 247}}}};
    const auto triangle = [](const std::array<double, 3>& a, const std::array<double, 3>& b,
                             const std::array<double, 3>& c) {
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
                     z = u[0] * v[1] - u[1] * v[0];
        return 0.5 * std::sqrt(x * x + y * y + z * z);
    };
    double by_hand = 0;
    for (const Quad& q : quads) by_hand += triangle(q[0], q[1], q[2]) + triangle(q[0], q[2], q[3]);
    EXPECT_NEAR(area, by_hand, 1e-4 * by_hand);
    for (const std::size_t count : {300u, 3000u}) {
        PatchOptions options;
        options.target_count = count;
        const PatchMesh mesh = make_patches(scene, options);
        // The floor under the two blocks is hidden (mesh/contacts.h): the rest is all there.
        EXPECT_NEAR(mesh.total_area() + mesh.repair.contacts.hidden_area, area, 1e-5 * area);
        for (const Patch& p : mesh.patches) EXPECT_GT(p.area, 0.0f);
        // The hidden area is the blocks' footprints, by the shoelace formula on the published
        // corners (docs/design.md), within 0.1%.
        const auto shoelace = [](std::vector<std::array<double, 2>> xz) {
            double twice = 0;
            for (std::size_t i = 0; i < xz.size(); ++i) {
                const auto& a = xz[i];
                const auto& b = xz[(i + 1) % xz.size()];
                twice += a[0] * b[1] - a[1] * b[0];
            }
            return 0.5 * std::abs(twice);
        };
        const double footprints = shoelace({{130, 65}, {82, 225}, {240, 272}, {290, 114}}) +
                                  shoelace({{423, 247}, {265, 296}, {314, 456}, {472, 406}});
        EXPECT_NEAR(mesh.repair.contacts.hidden_area, footprints, 1e-3 * footprints);
    }
}

TEST(Patches, PatchCountFollowsTheTargetAndTheSize) {
    const Scene scene = cornell_box();
    for (const std::size_t count : {1000u, 4000u, 16000u}) {
        PatchOptions options;
        options.target_count = count;
        EXPECT_NEAR(double(make_patches(scene, options).patches.size()), double(count),
                    0.01 * double(count));
        // The spread by area is bisection's; the contact split adds pieces smaller than the
        // patch size along the blocks' feet (the floor gets 2.1 x its share at 1000 patches).
        options.contacts.enabled = false;
        const PatchMesh mesh = make_patches(scene, options);
        EXPECT_NEAR(double(mesh.patches.size()), double(count), 0.01 * double(count));
        // Spread by area: each wall's share of the patches is about its share of the area.
        std::vector<double> area(scene.meshes.size(), 0.0), patches(scene.meshes.size(), 0.0);
        for (const Patch& p : mesh.patches) {
            area[p.object] += p.area;
            patches[p.object] += 1;
        }
        const double density = double(mesh.patches.size()) / mesh.total_area();
        for (std::size_t o = 0; o < scene.meshes.size(); ++o) {
            if (area[o] < 0.05 * mesh.total_area()) continue;  // the lamp: a handful of patches
            // Within a factor 2: bisection levels are a factor 2 apart in count.
            const double relative = patches[o] / (area[o] * density);
            EXPECT_GT(relative, 0.5) << scene.meshes[o].name;
            EXPECT_LT(relative, 2.0) << scene.meshes[o].name;
        }
    }
    PatchOptions defaults;
    EXPECT_NEAR(double(make_patches(scene, defaults).patches.size()), 10000.0, 100.0);
    // Halving the patch size gives about four times the patches.
    PatchOptions coarse, fine;
    coarse.max_edge = 60;
    fine.max_edge = 30;
    const double ratio = double(make_patches(scene, fine).patches.size()) /
                         double(make_patches(scene, coarse).patches.size());
    EXPECT_GT(ratio, 3.0);
    EXPECT_LT(ratio, 5.5);
}

TEST(Patches, BisectionKeepsAnglesAtLeastHalfTheInputsSmallest) {
    // A long thin triangle (smallest angle ~5.7 degrees) and the Cornell box (right triangles
    // from its quads): Rivara's bound for longest-edge bisection.
    Scene scene;
    scene.materials.push_back(diffuse("white", 0.5f));
    TriangleMesh thin;
    thin.name = "thin";
    thin.positions = {{0, 0, 0}, {10, 0, 0}, {3, 1, 0}};
    thin.triangles = {{0, 1, 2}};
    thin.face_material = {0};
    scene.meshes.push_back(thin);
    const double input_angle =
        smallest_angle(thin.positions[0], thin.positions[1], thin.positions[2]);
    PatchOptions options;
    options.max_edge = 0.7f;
    const PatchMesh mesh = make_patches(scene, options);
    ASSERT_GT(mesh.patches.size(), 50u);
    double worst = M_PI;
    for (const Patch& p : mesh.patches) {
        worst = std::min(
            worst, smallest_angle(mesh.positions[p.vertices[0]], mesh.positions[p.vertices[1]],
                                  mesh.positions[p.vertices[2]]));
    }
    EXPECT_GE(worst, 0.5 * input_angle - 1e-6);

    // Cornell box: aspect ratio longest^2 / (2 area) stays small (2 for half a square). This
    // is about bisection of the input faces, so without the contact split, whose pieces near
    // the blocks' corners can be thin (docs/radiosity.md, "Contacts and hidden parts").
    PatchOptions box;
    box.target_count = 4000;
    box.contacts.enabled = false;
    const PatchMesh cornell = make_patches(cornell_box(), box);
    double worst_aspect = 0;
    for (const Patch& p : cornell.patches) {
        const double l = longest_edge(cornell, p);
        worst_aspect = std::max(worst_aspect, l * l / (2.0 * p.area));
    }
    EXPECT_LT(worst_aspect, 4.0);
}

TEST(Patches, SubdividedClosedMeshKeepsItsEulerCharacteristic) {
    Scene scene;
    scene.materials.push_back(diffuse("white", 0.5f));
    scene.meshes.push_back(cube(1.0f));
    for (const float max_edge : {2.0f, 0.5f, 0.13f}) {
        PatchOptions options;
        options.max_edge = max_edge;
        const PatchMesh mesh = make_patches(scene, options);
        EXPECT_EQ(euler_characteristic(mesh), 2) << "max_edge " << max_edge;
        EXPECT_NEAR(mesh.total_area(), 6.0, 1e-5);
    }
    // A geodesic sphere is closed too.
    Scene ball;
    ball.materials.push_back(diffuse("white", 0.5f));
    ball.spheres.push_back({"ball", Point3(1, 2, 3), 2.0f, 0});
    PatchOptions options;
    options.max_edge = 0.4f;
    const PatchMesh sphere = make_patches(ball, options);
    EXPECT_EQ(euler_characteristic(sphere), 2);
}

TEST(Patches, RefinementCutsTheMarkedPatchesAndKeepsTheMeshClosed) {
    // A closed cube at 0.5 (Euler characteristic 2): the patches of the +x face (centroid
    // x = 1) are asked for half their longest edge. They get it, the others stay within the old
    // bound, the cube stays closed and conforming (V - E + F = 2), and area is kept.
    Scene scene;
    scene.materials.push_back(diffuse("white", 0.5f));
    scene.meshes.push_back(cube(1.0f));
    PatchOptions options;
    options.max_edge = 0.5f;
    const PatchMesh coarse = make_patches(scene, options);
    std::vector<float> bound(coarse.patches.size(), 0.0f);
    std::size_t marked = 0;
    for (std::size_t i = 0; i < coarse.patches.size(); ++i) {
        if (coarse.patches[i].centroid.x() > 1.0f - 1e-4f) {
            bound[i] = float(0.5 * longest_edge(coarse, coarse.patches[i]));
            ++marked;
        }
    }
    ASSERT_GT(marked, 0u);
    const PatchMesh fine = refine_patches(scene, coarse, bound);
    EXPECT_EQ(euler_characteristic(fine), 2);
    EXPECT_NEAR(fine.total_area(), 6.0, 1e-5);
    EXPECT_GE(fine.patches.size(), coarse.patches.size() + 3 * marked);
    double coarse_longest = 0;
    for (const Patch& p : coarse.patches)
        coarse_longest = std::max(coarse_longest, longest_edge(coarse, p));
    double marked_area = 0;
    for (const Patch& p : fine.patches) {
        EXPECT_LE(longest_edge(fine, p), coarse_longest + 1e-6);
        if (p.centroid.x() > 1.0f - 1e-4f) {
            EXPECT_LE(longest_edge(fine, p), 0.5 * coarse_longest + 1e-6);
            marked_area += p.area;
        }
        EXPECT_EQ(p.material, 0u);
    }
    EXPECT_NEAR(marked_area, 1.0, 1e-5);
    // Nothing asked: the same patches.
    const PatchMesh same =
        refine_patches(scene, coarse, std::vector<float>(coarse.patches.size(), 0.0f));
    EXPECT_EQ(same.patches.size(), coarse.patches.size());
    EXPECT_THROW(refine_patches(scene, coarse, {}), std::invalid_argument);
}

TEST(Patches, RecordsCarryNormalMaterialAndEmittance) {
    const Scene scene = cornell_box();
    PatchOptions options;
    options.target_count = 2000;
    const PatchMesh mesh = make_patches(scene, options);
    for (const Patch& p : mesh.patches) {
        ASSERT_LT(p.object, scene.meshes.size());
        const TriangleMesh& m = scene.meshes[p.object];
        ASSERT_LT(p.source_face, m.triangles.size());
        // Front side kept: the patch faces where its source triangle faces.
        const auto& t = m.triangles[p.source_face];
        const Vec3 source_normal = (m.positions[t[1]] - m.positions[t[0]])
                                       .cross(m.positions[t[2]] - m.positions[t[0]])
                                       .normalized();
        EXPECT_GT(p.normal.dot(source_normal), 0.9999f);
        EXPECT_NEAR(p.normal.norm(), 1.0f, 1e-5f);
        const Material& material = scene.materials[p.material];
        EXPECT_TRUE((p.reflectance == material.reflectance).all());
        EXPECT_TRUE(((p.emittance - k_pi * material.emission).abs() < 1e-4f).all());
        const Point3 centroid = (mesh.positions[p.vertices[0]] + mesh.positions[p.vertices[1]] +
                                 mesh.positions[p.vertices[2]]) /
                                3.0f;
        EXPECT_LT((centroid - p.centroid).norm(), 1e-3f);
    }
}

TEST(Patches, SpheresAreTessellatedToThePatchSizeAndFaceOutward) {
    Scene scene;
    scene.materials.push_back(diffuse("white", 0.5f));
    Material chrome;
    chrome.name = "chrome";
    chrome.type = MaterialType::mirror;
    scene.materials.push_back(chrome);
    scene.spheres.push_back({"ball", Point3(1, 2, 3), 2.0f, 0});
    scene.spheres.push_back({"mirror ball", Point3(10, 0, 0), 1.0f, 1});
    PatchOptions options;
    options.max_edge = 0.3f;
    const PatchMesh mesh = make_patches(scene, options);
    ASSERT_GT(mesh.patches.size(), 500u);
    const Point3 center(1, 2, 3);
    for (const Point3& p : mesh.positions) EXPECT_NEAR((p - center).norm(), 2.0f, 1e-5f);
    for (const Patch& p : mesh.patches) {
        EXPECT_EQ(p.object, 0u);  // meshes.size() + sphere 0; the mirror ball has no patches
        EXPECT_LE(longest_edge(mesh, p), 0.3);
        EXPECT_GT(p.normal.dot((p.centroid - center).normalized()), 0.99f);
    }
    const double sphere_area = 4.0 * M_PI * 4.0;
    EXPECT_LT(mesh.total_area(), sphere_area);
    EXPECT_GT(mesh.total_area(), 0.99 * sphere_area);
}

// A sphere's facets lie inside it; sphere_sagitta bounds how far (at their centres), whatever
// the patch size asks, and the bound costs patches only where it is tighter.
TEST(Patches, SphereSagittaBoundsHowFarFacetsLieInsideTheSphere) {
    Scene scene;
    scene.materials.push_back(diffuse("white", 0.5f));
    const Point3 center(1, 2, 3);
    const float r = 2.0f;
    scene.spheres.push_back({"ball", center, r, 0});
    PatchOptions options;
    options.max_edge = 2.0f;
    const auto deepest = [&](const PatchMesh& mesh) {
        float depth = 0;
        for (const Patch& p : mesh.patches)
            depth = std::max(depth, r - (p.centroid - center).norm());
        return depth;
    };
    const PatchMesh coarse = make_patches(scene, options);
    EXPECT_GT(deepest(coarse), 0.05f);
    options.sphere_sagitta = 0.01f;
    const PatchMesh fine = make_patches(scene, options);
    EXPECT_LE(deepest(fine), 0.01f);
    EXPECT_GT(deepest(fine), 0.004f);  // not much finer than asked
    options.sphere_sagitta = 1.0f;     // looser than the patch size: no change
    EXPECT_EQ(make_patches(scene, options).patches.size(), coarse.patches.size());
}

TEST(Patches, MirrorsAndGlassGetNoPatches) {
    Scene scene;
    scene.materials.push_back(diffuse("white", 0.5f));
    Material glass;
    glass.name = "glass";
    glass.type = MaterialType::dielectric;
    scene.materials.push_back(glass);
    TriangleMesh m = cube(1.0f);
    for (std::size_t f = 0; f < m.face_material.size(); ++f) m.face_material[f] = f < 4 ? 0 : 1;
    scene.meshes.push_back(m);
    PatchOptions options;
    options.max_edge = 0.25f;
    const PatchMesh mesh = make_patches(scene, options);
    EXPECT_NEAR(mesh.total_area(), 2.0, 1e-5);  // four triangles = two unit faces
    for (const Patch& p : mesh.patches) EXPECT_EQ(p.material, 0u);
}

TEST(Patches, NonManifoldInputIsCutToo) {
    // Three triangles on one edge (a fin) and a neighbour wound the other way.
    Scene scene;
    scene.materials.push_back(diffuse("white", 0.5f));
    TriangleMesh fin;
    fin.name = "fin";
    fin.positions = {{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, -1, 0}, {0.5f, 0, 1}, {0.5f, 1, 1}};
    fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {2, 1, 5}};
    fin.face_material.assign(4, 0);
    scene.meshes.push_back(fin);
    double area = 0;
    for (const auto& t : fin.triangles) {
        area += 0.5 * double((fin.positions[t[1]] - fin.positions[t[0]])
                                 .cross(fin.positions[t[2]] - fin.positions[t[0]])
                                 .norm());
    }
    PatchOptions options;
    options.max_edge = 0.2f;
    const PatchMesh mesh = make_patches(scene, options);
    EXPECT_NEAR(mesh.total_area(), area, 1e-5);
    for (const Patch& p : mesh.patches) EXPECT_LE(longest_edge(mesh, p), 0.2);
    std::set<std::uint32_t> faces;
    for (const Patch& p : mesh.patches) faces.insert(p.source_face);
    EXPECT_EQ(faces.size(), 4u);
}

TEST(Patches, BadOptionsThrowInputError) {
    const Scene scene = cornell_box();
    PatchOptions negative;
    negative.max_edge = -1.0f;
    EXPECT_THROW(make_patches(scene, negative), InputError);
    PatchOptions not_a_number;
    not_a_number.max_edge = std::nanf("");
    EXPECT_THROW(make_patches(scene, not_a_number), InputError);
}

TEST(Patches, SameInputGivesTheSamePatches) {
    const Scene scene = cornell_box();
    PatchOptions options;
    options.target_count = 1500;
    const PatchMesh a = make_patches(scene, options), b = make_patches(scene, options);
    ASSERT_EQ(a.patches.size(), b.patches.size());
    for (std::size_t i = 0; i < a.patches.size(); ++i) {
        EXPECT_EQ(a.patches[i].vertices, b.patches[i].vertices);
    }
    EXPECT_EQ(a.positions, b.positions);
}

// Two 8 x 8-cell tessellated floors side by side, one plain and one textured (with UVs): asked to
// merge coplanar faces, make_patches triangulates the plain one again from its outline and
// leaves the textured one's triangles, which map its texture, as they were.
TEST(Patches, MergingCoplanarFacesSkipsTexturedFaces) {
    Scene scene;
    scene.materials.push_back(diffuse("plain", 0.5f));
    Material textured = diffuse("textured", 0.5f);
    Image image(2, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x) image.at(x, y) = Rgb::Constant(0.25f + 0.5f * float(x ^ y));
    textured.reflectance_map.texture = std::make_shared<const Texture>(image);
    ASSERT_EQ(settle_texture_maps(textured), "");
    scene.materials.push_back(textured);
    TriangleMesh m;
    m.name = "floors";
    constexpr int n = 8;
    for (int part = 0; part < 2; ++part) {
        const auto base = static_cast<std::uint32_t>(m.positions.size());
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i)
                m.positions.emplace_back(float(part) * 2.0f + float(i) / n, 0.0f, float(j) / n);
        const auto at = [&](int i, int j) { return base + std::uint32_t(j * (n + 1) + i); };
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                // Facing up (+y): (i, j) -> (i, j + 1) -> (i + 1, j + 1) is counter-clockwise
                // seen from above.
                m.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
                m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
                for (int k = 0; k < 2; ++k) m.face_material.push_back(std::uint32_t(part));
            }
        }
    }
    m.uvs.resize(m.triangles.size());
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        for (int c = 0; c < 3; ++c) {
            const Point3& p = m.positions[m.triangles[t][c]];
            m.uvs[t][c] = Vec2(p.x(), p.z());
        }
    }
    scene.meshes.push_back(m);
    PatchOptions options;
    options.max_edge = 10.0f;  // no cutting: the patches are the merged faces
    options.contacts.enabled = false;
    const PatchMesh kept = make_patches(scene, options);
    EXPECT_EQ(kept.patches.size(), 2u * 2 * n * n);
    EXPECT_EQ(kept.repair.coplanar_regions, 0u);
    options.merge_coplanar = true;
    const PatchMesh merged = make_patches(scene, options);
    EXPECT_EQ(merged.repair.coplanar_regions, 1u);
    EXPECT_EQ(merged.repair.coplanar_faces_in, 2u * n * n);
    EXPECT_EQ(merged.repair.coplanar_faces_out, 2u);
    ASSERT_EQ(merged.patches.size(), 2u + 2 * n * n);
    double plain_area = 0, textured_area = 0;
    for (const Patch& p : merged.patches) {
        EXPECT_GT(p.normal.y(), 0.9999f);
        if (p.material == 0) {
            EXPECT_EQ(p.source_face, k_unknown_source_face);
            plain_area += p.area;
        } else {
            EXPECT_NE(p.source_face, k_unknown_source_face);
            textured_area += p.area;
        }
    }
    EXPECT_NEAR(plain_area, 1.0, 1e-6);
    EXPECT_NEAR(textured_area, 1.0, 1e-6);
}

}  // namespace
}  // namespace radbake::mesh
