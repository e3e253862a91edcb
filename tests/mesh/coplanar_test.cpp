#include "mesh/coplanar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

#include "mesh/patches.h"

namespace radbake::mesh {
namespace {

constexpr double k_tol = 1e-5;

/// A grid of n x m cells over the rectangle origin + [0, 1] du + [0, 1] dv, two triangles per
/// cell, vertices shared (as a CAD export tessellates a wall). Cells for which `skip` is true are
/// left out; `material` gives each cell's material. Front = du x dv.
ContactSurface grid(int n, int m, const Point3& origin, const Vec3& du, const Vec3& dv,
                    const std::function<bool(int, int)>& skip = {},
                    const std::function<std::uint32_t(int, int)>& material = {},
                    const std::function<float(int, int)>& lift = {}) {
    ContactSurface s;
    const Vec3 normal = du.cross(dv).normalized();
    for (int j = 0; j <= m; ++j) {
        for (int i = 0; i <= n; ++i) {
            const float h = lift ? lift(i, j) : 0.0f;
            s.positions.push_back(origin + (float(i) / n) * du + (float(j) / m) * dv + h * normal);
        }
    }
    const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
    for (int j = 0; j < m; ++j) {
        for (int i = 0; i < n; ++i) {
            if (skip && skip(i, j)) continue;
            const std::uint32_t mat = material ? material(i, j) : 0;
            s.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            s.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
            for (int k = 0; k < 2; ++k) {
                s.face_material.push_back(mat);
                s.source_face.push_back(static_cast<std::uint32_t>(s.source_face.size()));
            }
        }
    }
    return s;
}

Vec3 face_cross(const ContactSurface& s, std::size_t f) {
    const auto& t = s.triangles[f];
    return (s.positions[t[1]] - s.positions[t[0]]).cross(s.positions[t[2]] - s.positions[t[0]]);
}

double total_area(const ContactSurface& s, std::uint32_t material = 0xffffffffu) {
    double a = 0;
    for (std::size_t f = 0; f < s.triangles.size(); ++f) {
        if (material == 0xffffffffu || s.face_material[f] == material)
            a += 0.5 * double(face_cross(s, f).norm());
    }
    return a;
}

/// Undirected edges and how many faces use each.
std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_uses(const ContactSurface& s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
    for (const auto& t : s.triangles) {
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t a = t[c], b = t[(c + 1) % 3];
            ++uses[{std::min(a, b), std::max(a, b)}];
        }
    }
    return uses;
}

/// Every edge used by one face lies on the border of the unit square in the xz plane (y = 0),
/// and every other edge by exactly two: the surface has no T-vertex and no crack inside.
void expect_conforming_square(const ContactSurface& s) {
    const auto on_border = [](const Point3& p) {
        return std::abs(p.x()) < 1e-6f || std::abs(p.x() - 1) < 1e-6f || std::abs(p.z()) < 1e-6f ||
               std::abs(p.z() - 1) < 1e-6f;
    };
    for (const auto& [e, n] : edge_uses(s)) {
        const Point3 a = s.positions[e.first], b = s.positions[e.second];
        if (n == 1) {
            const bool same_line = (std::abs(a.x() - b.x()) < 1e-6f && on_border(a)) ||
                                   (std::abs(a.z() - b.z()) < 1e-6f && on_border(a));
            EXPECT_TRUE(on_border(a) && on_border(b) && same_line)
                << "open edge inside: (" << a.transpose() << ") - (" << b.transpose() << ")";
        } else {
            EXPECT_EQ(n, 2);
        }
    }
}

const Vec3 k_x(1, 0, 0), k_z(0, 0, 1);

TEST(Coplanar, ATessellatedRectangleBecomesTwoTriangles) {
    // Front up: du = z, dv = x gives z x x = +y.
    ContactSurface s = grid(20, 12, Point3(0, 0, 0), k_z, k_x);
    const std::vector<std::uint8_t> all(s.triangles.size(), 1);
    const CoplanarReport r = merge_coplanar(s, all, k_tol);
    EXPECT_EQ(r.regions, 1u);
    EXPECT_EQ(r.faces_in, 480u);
    EXPECT_EQ(r.faces_out, 2u);
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_EQ(s.positions.size(), 4u);  // unused positions are gone
    EXPECT_NEAR(total_area(s), 1.0, 1e-6);
    for (std::size_t f = 0; f < 2; ++f) {
        EXPECT_GT(face_cross(s, f).normalized().y(), 0.9999f);  // orientation kept
        EXPECT_EQ(s.source_face[f], k_unknown_source_face);
    }
}

TEST(Coplanar, AHoleStaysAHole) {
    // 10 x 10 cells with the middle 4 x 4 left out: a square frame, facing down this time.
    ContactSurface s = grid(10, 10, Point3(0, 0, 0), k_x, k_z,
                            [](int i, int j) { return i >= 3 && i < 7 && j >= 3 && j < 7; });
    const std::vector<std::uint8_t> all(s.triangles.size(), 1);
    const CoplanarReport r = merge_coplanar(s, all, k_tol);
    EXPECT_EQ(r.regions, 1u);
    EXPECT_EQ(s.triangles.size(), 8u);  // two loops of four corners: 4 + 4 + 2 - 2 triangles
    EXPECT_NEAR(total_area(s), 1.0 - 0.16, 1e-6);
    for (std::size_t f = 0; f < s.triangles.size(); ++f) {
        const auto& t = s.triangles[f];
        const Point3 c = (s.positions[t[0]] + s.positions[t[1]] + s.positions[t[2]]) / 3.0f;
        EXPECT_FALSE(c.x() > 0.3f && c.x() < 0.7f && c.z() > 0.3f && c.z() < 0.7f) << f;
        EXPECT_LT(face_cross(s, f).normalized().y(), -0.9999f);
    }
}

TEST(Coplanar, AKeptFaceKeepsItsNeighboursConforming) {
    ContactSurface s = grid(8, 8, Point3(0, 0, 0), k_z, k_x);
    std::vector<std::uint8_t> mergeable(s.triangles.size(), 1);
    // Cell (3, 5) is textured: its two triangles stay, with their source faces.
    const std::size_t kept = 2 * (5 * 8 + 3);
    mergeable[kept] = mergeable[kept + 1] = 0;
    const CoplanarReport r = merge_coplanar(s, mergeable, k_tol);
    EXPECT_EQ(r.regions, 1u);
    EXPECT_LT(s.triangles.size(), 20u);
    EXPECT_NEAR(total_area(s), 1.0, 1e-6);
    int sources = 0;
    for (const std::uint32_t f : s.source_face) sources += f == kept || f == kept + 1;
    EXPECT_EQ(sources, 2);
    expect_conforming_square(s);
}

TEST(Coplanar, TwoMaterialsShareTheirBorderAndKeepTheirAreas) {
    ContactSurface s =
        grid(9, 6, Point3(0, 0, 0), k_z, k_x, {}, [](int i, int) { return i < 4 ? 0u : 1u; });
    const std::vector<std::uint8_t> all(s.triangles.size(), 1);
    const CoplanarReport r = merge_coplanar(s, all, k_tol);
    EXPECT_EQ(r.regions, 2u);
    EXPECT_EQ(s.triangles.size(), 4u);
    EXPECT_NEAR(total_area(s, 0), 4.0 / 9.0, 1e-6);
    EXPECT_NEAR(total_area(s, 1), 5.0 / 9.0, 1e-6);
    expect_conforming_square(s);
}

TEST(Coplanar, AFoldIsTwoRegionsJoinedEdgeToEdge) {
    // A floor and a wall standing on its edge z = 1, one mesh with shared vertices along the
    // fold (the wall is a second grid whose first row is the floor's last).
    ContactSurface s = grid(6, 6, Point3(0, 0, 0), k_z, k_x);
    const ContactSurface wall = grid(6, 6, Point3(0, 0, 1), Vec3(0, 1, 0), k_x);
    const auto base = static_cast<std::uint32_t>(s.positions.size());
    std::vector<std::uint32_t> index(wall.positions.size());
    for (std::uint32_t i = 0; i < wall.positions.size(); ++i) {
        index[i] = base + i;
        for (std::uint32_t j = 0; j < base; ++j) {
            if ((s.positions[j] - wall.positions[i]).norm() < 1e-7f) index[i] = j;
        }
    }
    for (std::uint32_t i = 0; i < wall.positions.size(); ++i)
        s.positions.push_back(wall.positions[i]);
    for (std::size_t f = 0; f < wall.triangles.size(); ++f) {
        const auto& t = wall.triangles[f];
        // Front y x x = -z: towards the floor's side, as a room's wall faces.
        s.triangles.push_back({index[t[0]], index[t[1]], index[t[2]]});
        s.face_material.push_back(0);
        s.source_face.push_back(0);
    }
    const std::vector<std::uint8_t> all(s.triangles.size(), 1);
    const CoplanarReport r = merge_coplanar(s, all, k_tol);
    EXPECT_EQ(r.regions, 2u);
    EXPECT_EQ(s.triangles.size(), 4u);
    EXPECT_EQ(s.positions.size(), 6u);
    // The fold is one edge used by a floor face and a wall face.
    int fold_edges = 0;
    for (const auto& [e, n] : edge_uses(s)) {
        const Point3 a = s.positions[e.first], b = s.positions[e.second];
        if (std::abs(a.z() - 1) < 1e-6f && std::abs(b.z() - 1) < 1e-6f && a.y() == 0 &&
            b.y() == 0) {
            ++fold_edges;
            EXPECT_EQ(n, 2);
        }
    }
    EXPECT_EQ(fold_edges, 1);
}

TEST(Coplanar, ABentSurfaceIsLeftAsItIs) {
    // Rising by a thousandth of its size across the grid: curved, if gently; faces stay.
    ContactSurface s = grid(10, 10, Point3(0, 0, 0), k_z, k_x, {}, {}, [](int i, int j) {
        return 1e-3f * float((i - 5) * (i - 5) + (j - 5) * (j - 5)) / 50.0f;
    });
    const std::size_t before = s.triangles.size();
    const std::vector<std::uint8_t> all(s.triangles.size(), 1);
    const CoplanarReport r = merge_coplanar(s, all, k_tol);
    EXPECT_EQ(r.regions, 0u);
    EXPECT_EQ(s.triangles.size(), before);
}

TEST(Coplanar, ArraysOfTheWrongSizeAreRefused) {
    ContactSurface s = grid(2, 2, Point3(0, 0, 0), k_z, k_x);
    EXPECT_THROW(merge_coplanar(s, std::vector<std::uint8_t>(3, 1), k_tol), std::invalid_argument);
    s.source_face.clear();
    const std::vector<std::uint8_t> all(s.triangles.size(), 1);
    EXPECT_THROW(merge_coplanar(s, all, k_tol), std::invalid_argument);
}

}  // namespace
}  // namespace radbake::mesh
