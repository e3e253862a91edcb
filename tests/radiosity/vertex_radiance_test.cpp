#include "radiosity/vertex_radiance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "mesh/errors.h"

namespace radbake::radiosity {
namespace {

mesh::Patch patch(const mesh::PatchMesh& m, std::array<std::uint32_t, 3> v,
                  std::uint32_t material) {
    mesh::Patch p{};
    p.vertices = v;
    p.material = material;
    const Point3 a = m.positions[v[0]], b = m.positions[v[1]], c = m.positions[v[2]];
    const Vec3 n = (b - a).cross(c - a);
    p.area = 0.5f * n.norm();
    p.normal = n.normalized();
    p.centroid = (a + b + c) / 3.0f;
    p.reflectance = Rgb::Constant(0.5f);
    p.emittance = Rgb::Zero();
    return p;
}

/// A floor square (z = 0, vertices 0..3) and a wall square (x = 0, vertices 0, 3, 4, 5) meeting
/// at 90 degrees along the edge from vertex 0 to vertex 3; all in one mesh sharing that edge.
mesh::PatchMesh crease_mesh() {
    mesh::PatchMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
    m.patches.push_back(patch(m, {0, 1, 2}, 0));
    m.patches.push_back(patch(m, {0, 2, 3}, 0));
    m.patches.push_back(patch(m, {0, 3, 4}, 0));
    m.patches.push_back(patch(m, {0, 4, 5}, 0));
    return m;
}

/// A flat 2 x 2 grid of squares (9 vertices, 8 triangles) in z = 0.
mesh::PatchMesh flat_grid(std::uint32_t left_material = 0, std::uint32_t right_material = 0) {
    mesh::PatchMesh m;
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 3; ++x) m.positions.emplace_back(float(x), float(y), 0.0f);
    }
    for (std::uint32_t y = 0; y < 2; ++y) {
        for (std::uint32_t x = 0; x < 2; ++x) {
            const std::uint32_t v = 3 * y + x;
            const std::uint32_t material = x == 0 ? left_material : right_material;
            m.patches.push_back(patch(m, {v, v + 1, v + 4}, material));
            m.patches.push_back(patch(m, {v, v + 4, v + 3}, material));
        }
    }
    return m;
}

/// Radiosity 2 * patch + side: front (p + 1), back 10 (p + 1); indirect half of it.
std::pair<std::vector<Rgb>, std::vector<Rgb>> values(std::size_t patches) {
    std::vector<Rgb> b(2 * patches), indirect(2 * patches);
    for (std::size_t p = 0; p < patches; ++p) {
        b[2 * p] = Rgb(float(p + 1), 2.0f * float(p + 1), 0.5f);
        b[2 * p + 1] = 10.0f * b[2 * p];
        indirect[2 * p] = 0.5f * b[2 * p];
        indirect[2 * p + 1] = 0.5f * b[2 * p + 1];
    }
    return {b, indirect};
}

std::set<std::uint32_t> shading_vertices_at(const VertexRadiance& v, const mesh::PatchMesh& m,
                                            std::uint32_t mesh_vertex) {
    std::set<std::uint32_t> out;
    for (std::size_t p = 0; p < m.patches.size(); ++p) {
        for (int c = 0; c < 3; ++c) {
            if (m.patches[p].vertices[c] == mesh_vertex) out.insert(v.corners[p][c]);
        }
    }
    return out;
}

TEST(VertexRadiance, SplitsAtANinetyDegreeCreaseAndJoinsBelowTheCreaseAngle) {
    const mesh::PatchMesh m = crease_mesh();
    const auto [b, indirect] = values(m.patches.size());
    const VertexRadiance sharp = compute_vertex_radiance(m, b, indirect, 30.0f);
    // Vertices 0 and 3 are on the crease: one shading vertex on each side of it.
    EXPECT_EQ(shading_vertices_at(sharp, m, 0).size(), 2u);
    EXPECT_EQ(shading_vertices_at(sharp, m, 3).size(), 2u);
    EXPECT_EQ(shading_vertices_at(sharp, m, 2).size(), 1u);
    EXPECT_EQ(sharp.positions.size(), 8u);
    // The floor's copy of vertex 0 averages only floor patches 0 and 1 (equal areas).
    const std::uint32_t floor_0 = sharp.corners[0][0];
    EXPECT_NEAR(sharp.radiance_front[floor_0][0], (1.0f + 2.0f) / 2.0f / k_pi, 1e-6f);
    EXPECT_NEAR(sharp.radiance_back[floor_0][1], 10.0f * 2.0f * 1.5f / k_pi, 1e-5f);
    EXPECT_NEAR(sharp.indirect_front[floor_0][0], 0.5f * 1.5f / k_pi, 1e-6f);

    const VertexRadiance smooth = compute_vertex_radiance(m, b, indirect, 91.0f);
    EXPECT_EQ(shading_vertices_at(smooth, m, 0).size(), 1u);
    EXPECT_EQ(smooth.positions.size(), m.positions.size());
}

TEST(VertexRadiance, SplitsAtMaterialBoundaries) {
    const mesh::PatchMesh m = flat_grid(0, 1);
    const auto [b, indirect] = values(m.patches.size());
    const VertexRadiance v = compute_vertex_radiance(m, b, indirect, 30.0f);
    // The middle column (x = 1: vertices 1, 4, 7) is the material boundary.
    for (const std::uint32_t mid : {1u, 4u, 7u})
        EXPECT_EQ(shading_vertices_at(v, m, mid).size(), 2u);
    for (const std::uint32_t side : {0u, 3u, 2u, 8u})
        EXPECT_EQ(shading_vertices_at(v, m, side).size(), 1u);
    EXPECT_EQ(v.positions.size(), 12u);
}

TEST(VertexRadiance, SplitsAtContactLinesLikeCreases) {
    // One material, but the middle column (x = 1) is a contact line (a wall's foot): marked on
    // the left squares' patches only (edge v+1 -> v+4 is corner 1 -> 2), which is enough.
    mesh::PatchMesh m = flat_grid(0, 0);
    const auto [b, indirect] = values(m.patches.size());
    EXPECT_EQ(compute_vertex_radiance(m, b, indirect, 30.0f).positions.size(), 9u);
    for (const std::size_t p : {0u, 4u}) m.patches[p].contact_edges = 1u << 1;
    const VertexRadiance v = compute_vertex_radiance(m, b, indirect, 30.0f);
    for (const std::uint32_t mid : {1u, 4u, 7u})
        EXPECT_EQ(shading_vertices_at(v, m, mid).size(), 2u);
    for (const std::uint32_t side : {0u, 3u, 2u, 8u})
        EXPECT_EQ(shading_vertices_at(v, m, side).size(), 1u);
    EXPECT_EQ(v.positions.size(), 12u);
}

/// A coarse triangle left of the edge x = 0 (from a to b) and two fine ones right of it that
/// share its midpoint m: vertices a 0, b 1, m 2, c 3 (left), d 4 (right); patch 0 is the coarse
/// one, its edge 0 the shared edge.
mesh::PatchMesh t_vertex_mesh() {
    mesh::PatchMesh m;
    m.positions = {{0, 0, 0}, {0, 2, 0}, {0, 1, 0}, {-1, 1, 0}, {1, 1, 0}};
    m.midpoint_of.assign(m.positions.size(), {mesh::k_not_a_midpoint, mesh::k_not_a_midpoint});
    m.midpoint_of[2] = {0, 1};
    m.patches.push_back(patch(m, {0, 1, 3}, 0));
    m.patches.push_back(patch(m, {0, 4, 2}, 0));
    m.patches.push_back(patch(m, {2, 4, 1}, 0));
    return m;
}

TEST(VertexRadiance, AnchorsTVerticesToTheCoarseEdgeButNotAcrossAContactLine) {
    mesh::PatchMesh m = t_vertex_mesh();
    const auto [b, indirect] = values(m.patches.size());
    const VertexRadiance joined = compute_vertex_radiance(m, b, indirect, 30.0f);
    ASSERT_EQ(joined.anchors.size(), 1u);
    const TAnchor& a = joined.anchors[0];
    EXPECT_EQ(joined.source_vertex[a.vertex], 2u);
    EXPECT_FLOAT_EQ(a.t, 0.5f);
    EXPECT_FLOAT_EQ(joined.radiance_front[a.vertex][0],
                    0.5f * (joined.radiance_front[a.end0][0] + joined.radiance_front[a.end1][0]));

    // The shared edge a contact line (a near occluder's outline): the two sides are shaded
    // apart, and the fine side's midpoint keeps the mean of its own patches.
    m.patches[0].contact_edges = 1u << 0;
    const VertexRadiance split = compute_vertex_radiance(m, b, indirect, 30.0f);
    EXPECT_TRUE(split.anchors.empty());
    EXPECT_EQ(shading_vertices_at(split, m, 0).size(), 2u);
    const std::uint32_t mid = split.corners[1][2];
    EXPECT_NEAR(split.radiance_front[mid][0], (2.0f + 3.0f) / 2.0f / k_pi, 1e-6f);
}

TEST(VertexRadiance, IsContinuousInsideOneMaterialAndAreaWeighted) {
    const mesh::PatchMesh m = flat_grid();
    const auto [b, indirect] = values(m.patches.size());
    const VertexRadiance v = compute_vertex_radiance(m, b, indirect, 30.0f);
    ASSERT_EQ(v.positions.size(), 9u);  // one shading vertex per mesh vertex
    for (std::uint32_t i = 0; i < 9; ++i) {
        EXPECT_EQ(shading_vertices_at(v, m, i).size(), 1u);
        const std::uint32_t s = *shading_vertices_at(v, m, i).begin();
        EXPECT_EQ(v.source_vertex[s], i);
        EXPECT_EQ(v.positions[s], m.positions[i]);
        // Area-weighted mean of the patches around it (all of area 1/2 here).
        double sum = 0, weight = 0;
        for (std::size_t p = 0; p < m.patches.size(); ++p) {
            for (const std::uint32_t c : m.patches[p].vertices) {
                if (c == i) {
                    sum += m.patches[p].area * b[2 * p][0];
                    weight += m.patches[p].area;
                }
            }
        }
        EXPECT_NEAR(v.radiance_front[s][0], sum / weight / M_PI, 1e-5);
    }
    // Interpolation on a patch reproduces its corners and is linear between them.
    const Rgb at_corner = interpolate_radiance(v, 3, 0, 1.0f, 0.0f);
    EXPECT_TRUE(((at_corner - v.radiance_front[v.corners[3][1]]).abs() < 1e-6f).all());
    const Rgb middle = interpolate_radiance(v, 3, 1, 0.5f, 0.5f);
    const Rgb expected =
        0.5f * (v.radiance_back[v.corners[3][1]] + v.radiance_back[v.corners[3][2]]);
    EXPECT_TRUE(((middle - expected).abs() < 1e-5f).all());
    // A constant radiosity gives the same constant radiance everywhere.
    std::vector<Rgb> constant(2 * m.patches.size(), Rgb::Constant(3.0f));
    const VertexRadiance flat = compute_vertex_radiance(m, constant, constant, 30.0f);
    for (const Rgb& r : flat.radiance_front) EXPECT_NEAR(r[0], 3.0f / k_pi, 1e-6f);
}

TEST(VertexRadiance, RejectsBadCreaseAnglesAndSizes) {
    const mesh::PatchMesh m = flat_grid();
    const auto [b, indirect] = values(m.patches.size());
    EXPECT_THROW(compute_vertex_radiance(m, b, indirect, -1.0f), InputError);
    EXPECT_THROW(compute_vertex_radiance(m, b, indirect, 181.0f), InputError);
    const std::vector<Rgb> short_b(b.begin(), b.end() - 1);
    EXPECT_THROW(compute_vertex_radiance(m, short_b, indirect, 30.0f), InputError);
}

}  // namespace
}  // namespace radbake::radiosity
