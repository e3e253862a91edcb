#pragma once
// Scenes built in code for the path tracer's tests and benchmarks: the Cornell box of
// docs/design.md and a furnace (a closed, inward-facing geodesic sphere).
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "mesh/scene.h"

namespace radbake::test {

/// Appends the quad (a, b, c, d) (counter-clockwise from the front) as triangles abc, acd.
inline void add_quad(mesh::TriangleMesh& m, const Point3& a, const Point3& b, const Point3& c,
                     const Point3& d, std::uint32_t material) {
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    m.positions.insert(m.positions.end(), {a, b, c, d});
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 2, base + 3});
    m.face_material.insert(m.face_material.end(), {material, material});
}

enum CornellMaterial : std::uint32_t { k_white = 0, k_red = 1, k_green = 2, k_lamp = 3 };

/// The measured Cornell box (millimetres), camera and materials of docs/design.md; one mesh per
/// object (floor, ceiling, back, right, left, light, short block, tall block).
inline mesh::Scene cornell_box(int width = 256, int height = 256) {
    mesh::Scene scene;
    scene.source = "cornell_box (in code)";
    scene.camera.position = Point3(278, 273, -800);
    scene.camera.look_at = Point3(278, 273, -799);
    scene.camera.up = Vec3(0, 1, 0);
    scene.camera.fov_y_degrees = 39.3077f;
    scene.camera.width = width;
    scene.camera.height = height;
    auto material = [](const char* name, Rgb rho, Rgb emission = Rgb::Zero()) {
        mesh::Material m;
        m.name = name;
        m.reflectance = rho;
        m.emission = emission;
        return m;
    };
    scene.materials = {
        material("white", Rgb(0.885809f, 0.698859f, 0.666422f)),
        material("red", Rgb(0.570068f, 0.0430135f, 0.0443706f)),
        material("green", Rgb(0.105421f, 0.37798f, 0.076425f)),
        material("lamp", Rgb(0.78f, 0.78f, 0.78f), Rgb(18.387f, 13.9873f, 6.75357f))};
    using Quad = std::array<Point3, 4>;
    auto object = [&](const char* name, std::vector<Quad> quads, std::uint32_t mat) {
        mesh::TriangleMesh m;
        m.name = name;
        for (const Quad& q : quads) add_quad(m, q[0], q[1], q[2], q[3], mat);
        scene.meshes.push_back(std::move(m));
    };
    using P = Point3;
    object("floor", {{P(552.8f, 0, 0), P(0, 0, 0), P(0, 0, 559.2f), P(549.6f, 0, 559.2f)}},
           k_white);
    object("ceiling",
           {{P(556, 548.8f, 0), P(556, 548.8f, 559.2f), P(0, 548.8f, 559.2f), P(0, 548.8f, 0)}},
           k_white);
    object("back",
           {{P(549.6f, 0, 559.2f), P(0, 0, 559.2f), P(0, 548.8f, 559.2f), P(556, 548.8f, 559.2f)}},
           k_white);
    object("right", {{P(0, 0, 559.2f), P(0, 0, 0), P(0, 548.8f, 0), P(0, 548.8f, 559.2f)}},
           k_green);
    object("left",
           {{P(552.8f, 0, 0), P(549.6f, 0, 559.2f), P(556, 548.8f, 559.2f), P(556, 548.8f, 0)}},
           k_red);
    object("light",
           {{P(343, 548.7f, 227), P(343, 548.7f, 332), P(213, 548.7f, 332), P(213, 548.7f, 227)}},
           k_lamp);
    object("short block",
           {{P(130, 165, 65), P(82, 165, 225), P(240, 165, 272), P(290, 165, 114)},
            {P(290, 0, 114), P(290, 165, 114), P(240, 165, 272), P(240, 0, 272)},
            {P(130, 0, 65), P(130, 165, 65), P(290, 165, 114), P(290, 0, 114)},
            {P(82, 0, 225), P(82, 165, 225), P(130, 165, 65), P(130, 0, 65)},
            {P(240, 0, 272), P(240, 165, 272), P(82, 165, 225), P(82, 0, 225)}},
           k_white);
    object("tall block",
           {{P(423, 330, 247), P(265, 330, 296), P(314, 330, 456), P(472, 330, 406)},
            {P(423, 0, 247), P(423, 330, 247), P(472, 330, 406), P(472, 0, 406)},
            {P(472, 0, 406), P(472, 330, 406), P(314, 330, 456), P(314, 0, 456)},
            {P(314, 0, 456), P(314, 330, 456), P(265, 330, 296), P(265, 0, 296)},
            {P(265, 0, 296), P(265, 330, 296), P(423, 330, 247), P(423, 0, 247)}},
           k_white);
    return scene;
}

/// Geodesic sphere (icosahedron split `levels` times, projected) of radius `radius` at the
/// origin, wound so that front faces point inward.
inline mesh::TriangleMesh inward_geodesic_sphere(float radius, int levels, std::uint32_t mat) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<Point3> p{{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                          {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                          {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    // Outward counter-clockwise faces of the icosahedron.
    std::vector<std::array<std::uint32_t, 3>> f{
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
        auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            const auto it = midpoints.find(key);
            if (it != midpoints.end()) return it->second;
            p.push_back(0.5f * (p[a] + p[b]));
            const auto id = static_cast<std::uint32_t>(p.size() - 1);
            midpoints.emplace(key, id);
            return id;
        };
        std::vector<std::array<std::uint32_t, 3>> next;
        for (const auto& tri : f) {
            const std::uint32_t ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]),
                                ca = midpoint(tri[2], tri[0]);
            next.push_back({tri[0], ab, ca});
            next.push_back({tri[1], bc, ab});
            next.push_back({tri[2], ca, bc});
            next.push_back({ab, bc, ca});
        }
        f = std::move(next);
    }
    mesh::TriangleMesh m;
    m.name = "inward sphere";
    for (const Point3& q : p) m.positions.push_back(radius * q.normalized());
    for (const auto& tri : f) m.triangles.push_back({tri[0], tri[2], tri[1]});  // flip: inward
    m.face_material.assign(m.triangles.size(), mat);
    return m;
}

/// A closed enclosure of uniform reflectance `rho` emitting `le` everywhere on its inside, with
/// the camera at its centre: every pixel should see L = le / (1 - rho).
inline mesh::Scene furnace(float rho, float le, int width = 16, int height = 16) {
    mesh::Scene scene;
    scene.source = "furnace (in code)";
    mesh::Material m;
    m.name = "furnace";
    m.reflectance = Rgb::Constant(rho);
    m.emission = Rgb::Constant(le);
    scene.materials.push_back(m);
    scene.meshes.push_back(inward_geodesic_sphere(1.0f, 3, 0));
    scene.camera.position = Point3(0.05f, -0.03f, 0.02f);
    scene.camera.look_at = Point3(0.3f, 0.2f, 1.0f);
    scene.camera.fov_y_degrees = 90.0f;
    scene.camera.width = width;
    scene.camera.height = height;
    return scene;
}

}  // namespace radbake::test
