#pragma once
// Patch meshes built by hand for the form-factor, solver and energy tests, so those tests do not
// depend on make_patches: quads cut into grids, fan-triangulated discs, boxes and geodesic
// spheres with their front sides chosen, plus mirror and glass geometry in a Scene.
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "mesh/patches.h"
#include "mesh/scene.h"

namespace radbake::radiosity::testing {

struct PatchBuilder {
    mesh::PatchMesh mesh;

    /// First patch index of the next shape, to address groups of patches.
    std::size_t next() const { return mesh.patches.size(); }

    void triangle(const Point3& a, const Point3& b, const Point3& c, const Rgb& rho,
                  const Rgb& emittance = Rgb::Zero()) {
        const auto base = static_cast<std::uint32_t>(mesh.positions.size());
        mesh.positions.insert(mesh.positions.end(), {a, b, c});
        mesh::Patch p;
        p.vertices = {base, base + 1, base + 2};
        p.object = 0;
        p.source_face = static_cast<std::uint32_t>(mesh.patches.size());
        p.material = 0;
        const Vec3 cr = (b - a).cross(c - a);
        p.area = 0.5f * cr.norm();
        p.centroid = (a + b + c) / 3.0f;
        p.normal = cr.normalized();
        p.reflectance = rho;
        p.emittance = emittance;
        mesh.patches.push_back(p);
    }

    /// Parallelogram-ish quad p0 p1 p2 p3 (counter-clockwise seen from the front) cut into an
    /// n x n grid of cells, two triangles each (bilinear grid points).
    void quad(const Point3& p0, const Point3& p1, const Point3& p2, const Point3& p3, int n,
              const Rgb& rho, const Rgb& emittance = Rgb::Zero()) {
        auto at = [&](int i, int j) {
            const float s = static_cast<float>(i) / static_cast<float>(n);
            const float t = static_cast<float>(j) / static_cast<float>(n);
            return Point3((1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 +
                          (1 - s) * t * p3);
        };
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                triangle(at(i, j), at(i + 1, j), at(i + 1, j + 1), rho, emittance);
                triangle(at(i, j), at(i + 1, j + 1), at(i, j + 1), rho, emittance);
            }
        }
    }

    /// Disc of `segments` fan triangles around `center`, front side along `normal`.
    void disc(const Point3& center, const Vec3& normal, float radius, int segments, const Rgb& rho,
              const Rgb& emittance = Rgb::Zero()) {
        const Vec3 n = normal.normalized();
        const Vec3 a =
            (std::fabs(n.x()) < 0.9f ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
        const Vec3 b = n.cross(a);
        for (int k = 0; k < segments; ++k) {
            const double t0 = 2.0 * 3.14159265358979323846 * k / segments;
            const double t1 = 2.0 * 3.14159265358979323846 * (k + 1) / segments;
            const Point3 q0 = center + radius * (float(std::cos(t0)) * a + float(std::sin(t0)) * b);
            const Point3 q1 = center + radius * (float(std::cos(t1)) * a + float(std::sin(t1)) * b);
            triangle(center, q0, q1, rho, emittance);
        }
    }

    /// Axis-aligned box [lo, hi] with each face an n x n grid, fronts facing inward.
    void box_inward(const Point3& lo, const Point3& hi, int n, const Rgb& rho,
                    const Rgb& emittance = Rgb::Zero()) {
        const float x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
        quad({x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0}, n, rho, emittance);  // z0, +z
        quad({x0, y0, z1}, {x0, y1, z1}, {x1, y1, z1}, {x1, y0, z1}, n, rho, emittance);  // z1, -z
        quad({x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}, n, rho, emittance);  // x0, +x
        quad({x1, y0, z0}, {x1, y0, z1}, {x1, y1, z1}, {x1, y1, z0}, n, rho, emittance);  // x1, -x
        quad({x0, y0, z0}, {x0, y0, z1}, {x1, y0, z1}, {x1, y0, z0}, n, rho, emittance);  // y0, +y
        quad({x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}, n, rho, emittance);  // y1, -y
    }

    /// Geodesic sphere (icosahedron faces cut into n^2 triangles, points pushed onto the
    /// sphere), closed and watertight, fronts facing inward.
    void sphere_inward(const Point3& center, float radius, int n, const Rgb& rho) {
        for (const auto& [a, b, c] : sphere_triangles(n)) {
            triangle(center + radius * a, center + radius * c, center + radius * b, rho);
        }
    }

    /// Unit-sphere triangles of the geodesic sphere, counter-clockwise seen from outside.
    static std::vector<std::array<Vec3, 3>> sphere_triangles(int n) {
        const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
        const std::array<Vec3, 12> v{Vec3(-1, g, 0),  Vec3(1, g, 0),   Vec3(-1, -g, 0),
                                     Vec3(1, -g, 0),  Vec3(0, -1, g),  Vec3(0, 1, g),
                                     Vec3(0, -1, -g), Vec3(0, 1, -g),  Vec3(g, 0, -1),
                                     Vec3(g, 0, 1),   Vec3(-g, 0, -1), Vec3(-g, 0, 1)};
        const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                              {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                              {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                              {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
        // Points are computed from integer weights on the icosahedron's corners so that shared
        // edges get bit-identical points (no cracks).
        std::map<std::array<int, 12>, Vec3> cache;
        auto point = [&](const int corner[3], int i, int j) {
            std::array<int, 12> key{};
            key[static_cast<std::size_t>(corner[0])] += n - i - j;
            key[static_cast<std::size_t>(corner[1])] += i;
            key[static_cast<std::size_t>(corner[2])] += j;
            auto it = cache.find(key);
            if (it != cache.end()) return it->second;
            Eigen::Vector3d p = Eigen::Vector3d::Zero();
            for (int k = 0; k < 12; ++k)
                p += key[static_cast<std::size_t>(k)] *
                     v[static_cast<std::size_t>(k)].cast<double>();
            const Vec3 q = p.normalized().cast<float>();
            cache.emplace(key, q);
            return q;
        };
        std::vector<std::array<Vec3, 3>> out;
        for (const auto& face : f) {
            for (int j = 0; j < n; ++j) {
                for (int i = 0; i + j < n; ++i) {
                    out.push_back(
                        {point(face, i, j), point(face, i + 1, j), point(face, i, j + 1)});
                    if (i + j + 1 < n) {
                        out.push_back({point(face, i + 1, j), point(face, i + 1, j + 1),
                                       point(face, i, j + 1)});
                    }
                }
            }
        }
        return out;
    }

    double area_of(std::size_t first, std::size_t end) const {
        double a = 0.0;
        for (std::size_t i = first; i < end; ++i) a += mesh.patches[i].area;
        return a;
    }
};

/// A scene holding only specular geometry (the patches carry the diffuse surfaces).
struct SpecularScene {
    mesh::Scene scene;

    std::uint32_t material(mesh::MaterialType type, const Rgb& reflectance, float ior = 1.5f) {
        mesh::Material m;
        m.name = "specular " + std::to_string(scene.materials.size());
        m.type = type;
        m.reflectance = reflectance;
        m.ior = ior;
        scene.materials.push_back(m);
        return static_cast<std::uint32_t>(scene.materials.size() - 1);
    }
    void quad(const Point3& p0, const Point3& p1, const Point3& p2, const Point3& p3,
              std::uint32_t material) {
        mesh::TriangleMesh m;
        m.name = "quad";
        m.positions = {p0, p1, p2, p3};
        m.triangles = {{0, 1, 2}, {0, 2, 3}};
        m.face_material = {material, material};
        scene.meshes.push_back(m);
    }
    void sphere(const Point3& center, float radius, std::uint32_t material) {
        mesh::Sphere s;
        s.name = "sphere";
        s.center = center;
        s.radius = radius;
        s.material = material;
        scene.spheres.push_back(s);
    }
};

/// Area-weighted form factor between two groups of patch sides:
/// F_IJ = (1 / A_I) sum_{i in I} A_i sum_{j in J} F_ij, with F given as f(i, j) on unknowns.
template <class F>
double group_form_factor(const mesh::PatchMesh& m, std::pair<std::size_t, std::size_t> from,
                         int from_side, std::pair<std::size_t, std::size_t> to, int to_side,
                         F&& f) {
    double sum = 0.0, area = 0.0;
    for (std::size_t i = from.first; i < from.second; ++i) {
        const double a = m.patches[i].area;
        area += a;
        for (std::size_t j = to.first; j < to.second; ++j) {
            sum += a * f(static_cast<std::uint32_t>(2 * i + from_side),
                         static_cast<std::uint32_t>(2 * j + to_side));
        }
    }
    return sum / area;
}

}  // namespace radbake::radiosity::testing
