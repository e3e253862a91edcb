#include "mesh/repair.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mesh/patches.h"
#include "mesh/scene_loader.h"

namespace radbake::mesh {
namespace {

double area_of(const TriangleMesh& m, std::uint32_t material) {
    double a = 0;
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
        if (m.face_material[f] != material) continue;
        const auto& t = m.triangles[f];
        a += 0.5 * double((m.positions[t[1]] - m.positions[t[0]])
                              .cross(m.positions[t[2]] - m.positions[t[0]])
                              .norm());
    }
    return a;
}

/// The unit square in z = 0 (front +z) as two triangles that do not share vertex indices.
TriangleMesh split_square() {
    TriangleMesh m;
    m.name = "square.obj";
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}, {3, 4, 5}};
    m.face_material = {0, 1};
    return m;
}

TEST(Repair, MergesDuplicateVerticesAndRemovesDegenerateFaces) {
    TriangleMesh m = split_square();
    m.positions.push_back({0.5f, 0.5f, 0});  // on the diagonal
    m.triangles.push_back({0, 2, 6});        // collinear corners: zero area
    m.triangles.push_back({1, 1, 2});        // repeated corner
    m.face_material.insert(m.face_material.end(), {0, 0});
    const RepairedMesh r = repair_mesh(m);
    EXPECT_EQ(r.report.duplicate_vertices_merged, 2u);
    EXPECT_EQ(r.report.degenerate_faces_removed, 2u);
    EXPECT_EQ(r.report.self_intersections, 0u);
    EXPECT_EQ(r.report.remeshed_objects, 0u);
    ASSERT_EQ(r.mesh.triangles.size(), 2u);
    EXPECT_EQ(r.mesh.positions.size(), 4u);  // the isolated diagonal point goes too
    EXPECT_EQ(r.source_face, (std::vector<std::uint32_t>{0, 1}));
    EXPECT_EQ(r.mesh.face_material, (std::vector<std::uint32_t>{0, 1}));
    // The two triangles now share their diagonal, wound as before (front +z).
    for (const auto& t : r.mesh.triangles) {
        const Vec3 n = (r.mesh.positions[t[1]] - r.mesh.positions[t[0]])
                           .cross(r.mesh.positions[t[2]] - r.mesh.positions[t[0]]);
        EXPECT_GT(n.z(), 0.0f);
    }
    int shared = 0;
    for (const std::uint32_t a : r.mesh.triangles[0]) {
        for (const std::uint32_t b : r.mesh.triangles[1]) shared += a == b;
    }
    EXPECT_EQ(shared, 2);
}

TEST(Repair, CountsSelfIntersectingFacePairs) {
    TriangleMesh m;
    m.name = "crossing.off";
    // Two triangles that pierce each other, and one far away.
    m.positions = {{0, 0, 0}, {2, 0, 0},  {1, 2, 0},  {1, 1, -1}, {1, 1, 1},
                   {1, 3, 0}, {10, 0, 0}, {11, 0, 0}, {10, 1, 0}};
    m.triangles = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
    m.face_material = {0, 0, 0};
    EXPECT_EQ(repair_mesh(m).report.self_intersections, 1u);
    EXPECT_EQ(repair_mesh(split_square()).report.self_intersections, 0u);
}

TEST(Repair, RemeshingKeepsAreaBoundaryWindingAndMaterials) {
    RepairOptions options;
    options.remesh = true;
    options.target_edge = 0.1f;
    const TriangleMesh input = split_square();
    const RepairedMesh r = repair_mesh(input, options);
    EXPECT_EQ(r.report.remeshed_objects, 1u);
    EXPECT_GT(r.mesh.triangles.size(), 100u);
    // Each material keeps its half of the square: the diagonal between them stays put.
    EXPECT_NEAR(area_of(r.mesh, 0), 0.5, 1e-4);
    EXPECT_NEAR(area_of(r.mesh, 1), 0.5, 1e-4);
    for (const Point3& p : r.mesh.positions) {
        EXPECT_NEAR(p.z(), 0.0f, 1e-6f);
        EXPECT_GE(p.x(), -1e-6f);
        EXPECT_LE(p.x(), 1 + 1e-6f);
        EXPECT_GE(p.y(), -1e-6f);
        EXPECT_LE(p.y(), 1 + 1e-6f);
    }
    for (std::size_t f = 0; f < r.mesh.triangles.size(); ++f) {
        const auto& t = r.mesh.triangles[f];
        const Point3 a = r.mesh.positions[t[0]], b = r.mesh.positions[t[1]],
                     c = r.mesh.positions[t[2]];
        EXPECT_GT((b - a).cross(c - a).z(), 0.0f);  // front still +z
        // Material 0 is the lower-right half (below the diagonal y = x).
        const Point3 centroid = (a + b + c) / 3.0f;
        EXPECT_EQ(r.mesh.face_material[f], centroid.y() < centroid.x() ? 0u : 1u);
        EXPECT_EQ(r.source_face[f], k_unknown_source_face);
    }
}

TEST(Repair, MakePatchesReportsRepairAndRemeshes) {
    Scene scene;
    Material white;
    white.name = "white";
    scene.materials = {white, white};
    TriangleMesh m = split_square();
    m.triangles.push_back({0, 1, 1});
    m.face_material.push_back(0);
    scene.meshes.push_back(m);
    PatchOptions options;
    options.max_edge = 0.2f;
    const PatchMesh plain = make_patches(scene, options);
    EXPECT_EQ(plain.repair.duplicate_vertices_merged, 2u);
    EXPECT_EQ(plain.repair.degenerate_faces_removed, 1u);
    EXPECT_NEAR(plain.total_area(), 1.0, 1e-5);
    options.remesh = true;
    const PatchMesh remeshed = make_patches(scene, options);
    EXPECT_EQ(remeshed.repair.remeshed_objects, 1u);
    EXPECT_NEAR(remeshed.total_area(), 1.0, 1e-4);
    for (const Patch& p : remeshed.patches) EXPECT_GT(p.normal.z(), 0.999f);
}

}  // namespace
}  // namespace radbake::mesh

namespace radbake::mesh {
namespace {

TEST(Repair, RemeshedCornellBoxReachesThePatchCountAndKeepsItsArea) {
    const Scene scene = load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    PatchOptions options;
    options.remesh = true;
    options.target_count = 2000;
    const PatchMesh mesh = make_patches(scene, options);
    EXPECT_EQ(mesh.repair.remeshed_objects, scene.meshes.size());
    EXPECT_NEAR(double(mesh.patches.size()), 2000.0, 20.0);
    // The walls are not all planar quads (the red wall is bent), so allow 0.1%; the floor
    // under the blocks is hidden (mesh/contacts.h).
    EXPECT_GT(mesh.repair.contacts.hidden_area, 0.0);
    EXPECT_NEAR(mesh.total_area() + mesh.repair.contacts.hidden_area, diffuse_area(scene),
                1e-3 * diffuse_area(scene));
}

}  // namespace
}  // namespace radbake::mesh
