#include "radiosity/hierarchical.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <map>
#include <optional>

#include "mesh/errors.h"
#include "mesh/scene.h"
#include "radiosity/bake.h"
#include "radiosity/form_factors.h"
#include "radiosity/links.h"
#include "radiosity/vertex_radiance.h"
#include "tests/radiosity/form_factors_test_scenes.h"
#include "tests/sanitized.h"

namespace radbake::radiosity {
namespace {

using testing::PatchBuilder;

PatchBuilder welded(PatchBuilder b);

/// F(x -> quad q0 q1 q2 q3) for a receiver at x with unit normal n: the exact point-to-triangle
/// factors of its two triangles (the quad above x's horizon).
double quad_factor(const Point3& x, const Vec3& n, const Point3& q0, const Point3& q1,
                   const Point3& q2, const Point3& q3) {
    return point_triangle_form_factor(x, n, q0, q1, q2) +
           point_triangle_form_factor(x, n, q0, q2, q3);
}

HierarchicalSolution hierarchical(const PatchBuilder& b, float error = 0.1f, float min_edge = 0) {
    HierarchicalOptions o;
    o.error = error;
    o.min_edge = min_edge;
    SolverOptions s;
    s.tolerance = 1e-6;
    return solve_hierarchical(mesh::Scene{}, b.mesh, o, s);
}

// A closed box: every leaf's links and its ancestors' cover its whole hemisphere, so with every
// face emitting E the irradiance averaged over the box's area is E (the area-weighted row sum
// of F is 1; each leaf's own sum carries the error the oracle allows it).
TEST(Hierarchical, ClosedBoxLinksCoverTheHemisphereOnAverage) {
    PatchBuilder b;
    const Rgb rho(0.3f, 0.5f, 0.8f), e(1.0f, 2.0f, 0.5f);
    b.box_inward({0, 0, 0}, {1, 1.5f, 0.8f}, 1, rho, e);
    const HierarchicalSolution h = hierarchical(b);
    double covered = 0, area = 0;
    for (std::size_t i = 0; i < h.patches.patches.size(); ++i) {
        const float a = h.patches.patches[i].area;
        covered += a * h.solution.direct[2 * i][1] / (rho[1] * e[1]);
        area += a;
        EXPECT_EQ(h.solution.radiosity[2 * i + 1][0], 0.0f);  // outside: no light, no emission
    }
    EXPECT_NEAR(covered / area, 1.0, 0.01);
    EXPECT_GT(h.stats.leaves, b.mesh.patches.size());  // it did refine
}

// DESIGN.md: inside a closed sphere of area A and uniform rho, a source of power Phi gives the
// indirect irradiance rho Phi / (A (1 - rho)) at every point of the wall. The worst relative
// error of a solution's leaves against it, for a sphere whose patch 17 emits.
double worst_integrating_sphere_error(const PatchBuilder& b, const HierarchicalSolution& h) {
    const Rgb rho = b.mesh.patches[0].reflectance;
    const double area = b.area_of(0, b.mesh.patches.size());
    const Rgb phi = b.mesh.patches[17].emittance * b.mesh.patches[17].area;
    double worst = 0;
    for (std::size_t i = 0; i < h.patches.patches.size(); ++i) {
        const Rgb e = h.patches.patches[i].emittance;
        for (int c = 0; c < 3; ++c) {
            const double expected = rho[c] * phi[c] / (area * (1.0 - rho[c]));
            const double indirect =
                h.solution.radiosity[2 * i][c] - e[c] - h.solution.direct[2 * i][c];
            worst = std::max(worst, std::fabs(indirect / rho[c] / expected - 1.0));
        }
    }
    return worst;
}

TEST(Hierarchical, IntegratingSphereIndirectIrradianceIsUniform) {
    PatchBuilder b;
    const Rgb rho(0.6f, 0.4f, 0.75f);
    b.sphere_inward({0, 0, 0}, 1.0f, 4, rho);
    b.mesh.patches[17].emittance = Rgb(50, 40, 30);
    const HierarchicalSolution h = hierarchical(b);
    const double worst = worst_integrating_sphere_error(b, h);
    EXPECT_LT(worst, 0.03);
    RecordProperty("worst_relative_error", std::to_string(worst));
}

// The integrating sphere again, as a tessellated model is loaded (faces sharing their
// vertices): its faces form a few curved surface groups, not one root each, and each group
// lights its own inside through the links between its parts.
TEST(Hierarchical, AWeldedIntegratingSphereIsAFewGroupsThatLightThemselves) {
    const PatchBuilder b = [] {
        PatchBuilder s;
        s.sphere_inward({0, 0, 0}, 1.0f, 4, Rgb(0.6f, 0.4f, 0.75f));
        s.mesh.patches[17].emittance = Rgb(50, 40, 30);
        return welded(s);
    }();
    const Hierarchy tree(b.mesh);
    // Every face lies within 45 degrees of its group's first face, and there are few groups.
    std::size_t roots = 0;
    std::vector<std::uint32_t> stack{tree.root()};
    while (!stack.empty()) {
        const std::uint32_t id = stack.back();
        const Node& n = tree.node(id);
        stack.pop_back();
        if (!n.planar()) {
            stack.push_back(n.first_child);
            stack.push_back(n.first_child + 1);
            continue;
        }
        ++roots;
        std::vector<std::uint32_t> faces;
        std::vector<std::uint32_t> inner{id};
        while (!inner.empty()) {
            const Node& m = tree.node(inner.back());
            inner.pop_back();
            if (m.kind == NodeKind::element) {
                faces.push_back(m.root_face);
            } else {
                inner.push_back(m.first_child);
                inner.push_back(m.first_child + 1);
            }
        }
        const std::uint32_t first = *std::min_element(faces.begin(), faces.end());
        for (const std::uint32_t f : faces) {
            EXPECT_GE(b.mesh.patches[f].normal.dot(b.mesh.patches[first].normal), k_group_cone);
        }
        EXPECT_EQ(n.curved, faces.size() > 1);
    }
    EXPECT_GT(roots, 1u);
    EXPECT_LT(roots, b.mesh.patches.size() / 8);

    const HierarchicalSolution h = hierarchical(b);
    EXPECT_GT(h.stats.curved_clusters, 0u);
    const double worst = worst_integrating_sphere_error(b, h);
    EXPECT_LT(worst, 0.03);
    RecordProperty("worst_relative_error", std::to_string(worst));
}

}  // namespace
}  // namespace radbake::radiosity

namespace radbake::radiosity {
namespace {

/// F from face A (patches [0, 2)) to face B ([2, 4)) summed over the links of element pairs.
double element_form_factor(const PatchBuilder& b, int samples) {
    Hierarchy h(b.mesh);
    std::vector<std::array<std::uint32_t, 3>> tris;
    for (const auto& p : b.mesh.patches) tris.push_back(p.vertices);
    const std::array<TriangleSet, 1> sets{TriangleSet{b.mesh.positions, tris}};
    const RayScene rays(sets, {});
    const LinkEstimator estimator(h, rays, 1);
    std::uint64_t cast = 0;
    double f = 0, area = 0;
    for (std::uint32_t i = 0; i < 2; ++i) {
        area += b.mesh.patches[i].area;
        for (std::uint32_t j = 2; j < 4; ++j) {
            const std::uint32_t a = h.face_node(i);
            for (const Link& l : estimator.evaluate(a, h.face_node(j), samples, cast)) {
                const double f_ij =
                    l.a == a ? l.f_ab : l.f_ab * h.side_area(l.a) / h.side_area(l.b);
                f += b.mesh.patches[i].area * f_ij;
            }
        }
    }
    EXPECT_EQ(cast, std::uint64_t(4 * samples));
    return f / area;
}

// DESIGN.md's closed forms, by the link estimator on two triangles per square.
TEST(LinkEstimator, UnitSquaresMatchTheirClosedForms) {
    PatchBuilder perpendicular;
    perpendicular.quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, 1, Rgb::Constant(0.5f));
    perpendicular.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 1, Rgb::Constant(0.5f));
    EXPECT_NEAR(element_form_factor(perpendicular, 256), 0.20004, 0.004);
    PatchBuilder parallel;
    parallel.quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, 1, Rgb::Constant(0.5f));
    parallel.quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}, 1, Rgb::Constant(0.5f));
    EXPECT_NEAR(element_form_factor(parallel, 256), 0.19982, 0.004);
}

}  // namespace
}  // namespace radbake::radiosity

namespace radbake::radiosity {
namespace {

// The mean irradiance of a unit square from an emitting unit square, one unit above it or
// standing on its edge, is E F with F = 0.19982 and 0.20004 (DESIGN.md), however the hierarchy
// splits the two; at coarse settings too, where links are kept on their own samples' spread.
// The sanitized build leaves out the finest setting, most of the test's time there.
TEST(Hierarchical, SquaresExchangeTheirClosedForms) {
    std::vector<float> errors = {1.0f, 0.1f};
    if (!radbake_test::k_sanitized_build) errors.push_back(0.01f);
    for (const bool perpendicular : {false, true})
        for (const int n : {1, 4}) {
            PatchBuilder b;
            const Rgb e(10, 10, 10);
            b.quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, n, Rgb::Constant(0.5f));  // +y
            if (perpendicular) {
                b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, n, Rgb::Constant(0.5f),
                       e);  // +z
            } else {
                b.quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}, n, Rgb::Constant(0.5f),
                       e);  // -y
            }
            const double exact = perpendicular ? 0.20004 : 0.19982;
            for (const float error : errors) {
                const HierarchicalSolution h = hierarchical(b, error);
                double sum = 0, area = 0;
                for (std::size_t i = 0; i < h.patches.patches.size(); ++i) {
                    if (h.patches.patches[i].emittance[0] > 0) continue;
                    sum += h.patches.patches[i].area * h.solution.direct[2 * i][0] / 0.5;
                    area += h.patches.patches[i].area;
                }
                EXPECT_NEAR(sum / area / 10.0, exact, 0.004)
                    << "n " << n << " error " << error << " perpendicular " << perpendicular;
            }
        }
}

}  // namespace
}  // namespace radbake::radiosity

namespace radbake::radiosity {
namespace {

// A small emitter one unit above the centre of a 2 x 2 floor: the floor receives
// F(emitter -> floor) = 4 * (1 / 2 pi) * 2 (1 / sqrt 2) atan(1 / sqrt 2) = 0.5541 of its power
// (the point-to-rectangle form factor; the emitter is small enough to be a point here).
TEST(Hierarchical, SmallEmitterOverAFloorSendsItsClosedForm) {
    const double expected =
        4.0 / (2.0 * 3.14159265358979) * std::sqrt(2.0) * std::atan(1.0 / std::sqrt(2.0));
    for (const float error : {1.0f, 0.1f, 0.01f}) {
        PatchBuilder b;
        const Rgb e(10, 10, 10);
        b.quad({-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, 1, Rgb::Constant(0.5f));  // +y
        const float h = 0.02f;
        b.quad({-h, 1, -h}, {h, 1, -h}, {h, 1, h}, {-h, 1, h}, 1, Rgb::Constant(0.5f), e);  // -y
        const HierarchicalSolution s = hierarchical(b, error);
        double power = 0, emitted = 0;
        for (std::size_t i = 0; i < s.patches.patches.size(); ++i) {
            const mesh::Patch& p = s.patches.patches[i];
            if (p.emittance[0] > 0) {
                emitted += p.area * p.emittance[0];
            } else {
                power += p.area * s.solution.direct[2 * i][0] / 0.5;
            }
        }
        EXPECT_NEAR(power / emitted, expected, 0.01) << "error " << error;
    }
}

/// Shading vertices of `v` that the final gather measured (T-vertices take their coarse edge's
/// values instead).
std::vector<std::uint8_t> gathered_vertices(const VertexRadiance& v) {
    std::vector<std::uint8_t> gathered(v.positions.size(), 1);
    for (const TAnchor& a : v.anchors) gathered[a.vertex] = 0;
    return gathered;
}

// The final gather measures the direct light at each vertex: on a floor under a small square
// lamp, radiance minus its indirect part is rho / pi * E * F(vertex -> lamp), F the exact
// point-to-polygon factor (a second estimator: the gather samples the lamp with shadow rays).
TEST(Hierarchical, FinalGatherMeasuresTheDirectLightAtEachVertex) {
    PatchBuilder b;
    const float rho = 0.5f, e = 10.0f, h = 0.1f;
    b.quad({-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, 1, Rgb::Constant(rho));  // +y
    b.quad({-h, 1, -h}, {h, 1, -h}, {h, 1, h}, {-h, 1, h}, 1, Rgb::Constant(0.5f),
           Rgb::Constant(e));  // -y
    const HierarchicalSolution s = hierarchical(welded(b), 0.1f);
    ASSERT_TRUE(s.vertices.has_value());
    const VertexRadiance& v = *s.vertices;
    const std::vector<std::uint8_t> gathered = gathered_vertices(v);
    const Point3 l0(-h, 1, -h), l1(h, 1, -h), l2(h, 1, h), l3(-h, 1, h);
    std::size_t checked = 0;
    double worst = 0, mean = 0;
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        const Point3& x = v.positions[i];
        if (!gathered[i] || x.y() != 0.0f) continue;
        const Vec3 up(0, 1, 0);
        const double expected = rho / 3.14159265358979 * e * quad_factor(x, up, l0, l1, l2, l3);
        const double direct = v.radiance_front[i][1] - v.indirect_front[i][1];
        worst = std::max(worst, std::fabs(direct / expected - 1.0));
        mean += direct / expected - 1.0;
        ++checked;
    }
    mean /= double(std::max<std::size_t>(checked, 1));
    EXPECT_GT(checked, 20u);
    // 256 light samples per vertex: each vertex within 2%, no bias over all of them.
    EXPECT_LT(worst, 0.02) << checked << " floor vertices";
    EXPECT_LT(std::fabs(mean), 0.002);
    RecordProperty("worst_relative_error", std::to_string(worst));
}

// In a closed sphere the light reflected at least once is uniform (DESIGN.md): the indirect
// part the gather measures at every vertex is rho / pi * rho Phi / (A (1 - rho)).
TEST(Hierarchical, FinalGatherIndirectInAnIntegratingSphereIsUniform) {
    PatchBuilder b;
    const Rgb rho(0.6f, 0.4f, 0.75f);
    b.sphere_inward({0, 0, 0}, 1.0f, 4, rho);
    b.mesh.patches[17].emittance = Rgb(50, 40, 30);
    // The lamp is its own material, as emission is in a scene: shading vertices do not average
    // its emission into the wall around it.
    b.mesh.patches[17].material = 7;
    const double area = b.area_of(0, b.mesh.patches.size());
    const Rgb phi = b.mesh.patches[17].emittance * b.mesh.patches[17].area;
    const HierarchicalSolution h = hierarchical(welded(b));
    ASSERT_TRUE(h.vertices.has_value());
    const VertexRadiance& v = *h.vertices;
    double worst = 0, mean = 0;
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const double expected =
                rho[c] / 3.14159265358979 * rho[c] * phi[c] / (area * (1.0 - rho[c]));
            worst = std::max(worst, std::fabs(v.indirect_front[i][c] / expected - 1.0));
            mean += (v.indirect_front[i][c] / expected - 1.0) / (3.0 * v.positions.size());
        }
    }
    // Each vertex reads leaves that carry up to 3% (the test above) through 400 rays; over all
    // vertices the level is right.
    EXPECT_LT(worst, 0.05);
    EXPECT_LT(std::fabs(mean), 0.005);
    RecordProperty("worst_relative_error", std::to_string(worst));
}

}  // namespace
}  // namespace radbake::radiosity

namespace radbake::radiosity {
namespace {

/// An open room with a lamp and a block: refinement leaves elements of many sizes side by side.
PatchBuilder lit_room() {
    PatchBuilder b;
    const Rgb white(0.8f, 0.7f, 0.65f), red(0.6f, 0.05f, 0.05f);
    b.quad({0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0}, 1, white);  // floor, +y
    b.quad({0, 0, 2}, {0, 2, 2}, {2, 2, 2}, {2, 0, 2}, 1, white);  // back, -z
    b.quad({0, 0, 0}, {0, 2, 0}, {0, 2, 2}, {0, 0, 2}, 1, red);    // x = 0, +x
    b.quad({0.7f, 1.9f, 0.7f}, {1.3f, 1.9f, 0.7f}, {1.3f, 1.9f, 1.3f}, {0.7f, 1.9f, 1.3f}, 1,
           Rgb::Constant(0.7f), Rgb(12, 10, 8));
    b.quad({0.5f, 0.5f, 0.9f}, {0.5f, 0.5f, 1.5f}, {1.0f, 0.5f, 1.5f}, {1.0f, 0.5f, 0.9f}, 1,
           white);  // a floating shelf, +y, casting a shadow
    return b;
}

// The same bytes for one and two threads: links are evaluated in parallel but refined and
// gathered in a fixed order. The sanitized build refines less (error 0.2), through the same code.
TEST(Hierarchical, SameResultForOneAndTwoThreads) {
    const PatchBuilder b = lit_room();
    const float error = radbake_test::k_sanitized_build ? 0.2f : 0.05f;
    std::vector<Rgb> first, first_vertices;
    for (const int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        const HierarchicalSolution h = hierarchical(b, error);
        ASSERT_TRUE(h.vertices.has_value());
        if (first.empty()) {
            first = h.solution.radiosity;
            first_vertices = h.vertices->radiance_front;
            continue;
        }
        ASSERT_EQ(h.solution.radiosity.size(), first.size());
        EXPECT_EQ(
            std::memcmp(h.solution.radiosity.data(), first.data(), first.size() * sizeof(Rgb)), 0);
        ASSERT_EQ(h.vertices->radiance_front.size(), first_vertices.size());
        EXPECT_EQ(std::memcmp(h.vertices->radiance_front.data(), first_vertices.data(),
                              first_vertices.size() * sizeof(Rgb)),
                  0);
    }
}

// A memory bound stops refinement where it is, and says so; the bake is still whole.
TEST(Hierarchical, RefinementStopsAtTheMemoryBound) {
    const PatchBuilder b = lit_room();
    HierarchicalOptions o;
    o.error = 0.05f;
    SolverOptions solver;
    const HierarchicalSolution free = solve_hierarchical(mesh::Scene{}, b.mesh, o, solver);
    EXPECT_FALSE(free.stats.memory_limit_reached);
    o.max_bytes = 2'000'000;
    const HierarchicalSolution bounded = solve_hierarchical(mesh::Scene{}, b.mesh, o, solver);
    EXPECT_TRUE(bounded.stats.memory_limit_reached);
    EXPECT_LT(bounded.stats.elements, free.stats.elements);
    ASSERT_TRUE(bounded.vertices.has_value());
    EXPECT_EQ(bounded.vertices->corners.size(), bounded.patches.patches.size());
    EXPECT_EQ(bounded.solution.radiosity.size(), 2 * bounded.patches.patches.size());
}

/// Barycentrics (b1, b2) of point p in patch t (p = (1-b1-b2) v0 + b1 v1 + b2 v2).
std::pair<float, float> barycentrics(const mesh::PatchMesh& m, std::size_t t, const Point3& p) {
    const auto& v = m.patches[t].vertices;
    const Vec3 e1 = m.positions[v[1]] - m.positions[v[0]],
               e2 = m.positions[v[2]] - m.positions[v[0]];
    const Vec3 d = p - m.positions[v[0]];
    const float a = e1.dot(e1), bb = e1.dot(e2), c = e2.dot(e2), r1 = d.dot(e1), r2 = d.dot(e2);
    const float det = a * c - bb * bb;
    return {(c * r1 - bb * r2) / det, (a * r2 - bb * r1) / det};
}

/// The same mesh with bit-identical points merged, so that neighbouring faces share vertices
/// (PatchBuilder gives every triangle its own three).
PatchBuilder welded(PatchBuilder b) {
    std::map<std::array<float, 3>, std::uint32_t> index;
    std::vector<Point3> positions;
    std::vector<std::uint32_t> remap(b.mesh.positions.size());
    for (std::size_t i = 0; i < b.mesh.positions.size(); ++i) {
        const Point3& p = b.mesh.positions[i];
        const auto [it, inserted] =
            index.try_emplace({p.x(), p.y(), p.z()}, static_cast<std::uint32_t>(positions.size()));
        if (inserted) positions.push_back(p);
        remap[i] = it->second;
    }
    for (mesh::Patch& patch : b.mesh.patches) {
        for (std::uint32_t& v : patch.vertices) v = remap[v];
    }
    b.mesh.positions = std::move(positions);
    return b;
}

// Adaptive leaves meet at T-vertices. Wherever an edge of one leaf lies along an edge of its
// neighbour, smooth shading interpolated from either side gives the same radiance: no cracks.
TEST(Hierarchical, SmoothShadingIsContinuousAcrossTVertices) {
    const PatchBuilder b = welded(lit_room());
    const HierarchicalSolution h = hierarchical(b, 0.3f);
    const mesh::PatchMesh& m = h.patches;
    std::vector<Rgb> indirect(h.solution.radiosity.size(), Rgb::Zero());
    const VertexRadiance averaged =
        compute_vertex_radiance(m, h.solution.radiosity, indirect, 30.0f);
    ASSERT_TRUE(h.vertices.has_value());
    // Both the leaves' means and the final gather's values (anchored the same way).
    for (const VertexRadiance* vp : {&averaged, &*h.vertices}) {
        const VertexRadiance& v = *vp;
        ASSERT_FALSE(v.anchors.empty());  // the mesh has T-vertices
        std::size_t shared = 0;
        double worst = 0;
        for (std::size_t i = 0; i < m.patches.size(); ++i) {
            for (std::size_t j = 0; j < m.patches.size(); ++j) {
                if (i == j || m.patches[i].material != m.patches[j].material ||
                    m.patches[i].normal.dot(m.patches[j].normal) < 0.99f)
                    continue;
                for (int ei = 0; ei < 3; ++ei) {
                    const Point3 p = m.positions[m.patches[i].vertices[ei]];
                    const Point3 q = m.positions[m.patches[i].vertices[(ei + 1) % 3]];
                    for (int ej = 0; ej < 3; ++ej) {
                        // Edge (r, s) of patch j inside edge (p, q) of patch i, not the same edge.
                        const Point3 r = m.positions[m.patches[j].vertices[ej]];
                        const Point3 s = m.positions[m.patches[j].vertices[(ej + 1) % 3]];
                        const Vec3 pq = q - p;
                        const float len2 = pq.squaredNorm();
                        auto on = [&](const Point3& x) {
                            const float t = (x - p).dot(pq) / len2;
                            return t > -1e-5f && t < 1 + 1e-5f &&
                                   (x - p - t * pq).squaredNorm() < 1e-10f * len2;
                        };
                        if (!on(r) || !on(s) || (r - s).squaredNorm() > 0.999f * len2) continue;
                        ++shared;
                        for (const float t : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) {
                            const Point3 x = r + t * (s - r);
                            const auto [a1, a2] = barycentrics(m, i, x);
                            const auto [c1, c2] = barycentrics(m, j, x);
                            for (int side = 0; side < 2; ++side) {
                                const Rgb li = interpolate_radiance(v, i, side, a1, a2);
                                const Rgb lj = interpolate_radiance(v, j, side, c1, c2);
                                worst = std::max(worst, double((li - lj).abs().maxCoeff() /
                                                               std::max(1e-3f, li.maxCoeff())));
                            }
                        }
                    }
                }
            }
        }
        EXPECT_GT(shared, 0u);
        EXPECT_LT(worst, 1e-4) << shared << " edges along coarser edges";
        RecordProperty("t_junction_edges", std::to_string(shared));
    }
}

}  // namespace
}  // namespace radbake::radiosity

namespace radbake::radiosity {
namespace {

// A contact line on an input face's edge stays marked on every leaf edge along it (smooth
// shading does not cross it), and on no other leaf edge.
TEST(Hierarchical, LeavesKeepTheContactLinesOfTheirInputFace) {
    PatchBuilder b;
    b.triangle({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, Rgb::Constant(0.5f));  // floor, +y
    b.mesh.patches[0].contact_edges = 1;  // edge (v0, v1): the line x = 0, y = 0
    b.quad({0.2f, 1, 0.2f}, {0.4f, 1, 0.2f}, {0.4f, 1, 0.4f}, {0.2f, 1, 0.4f}, 1,
           Rgb::Constant(0.5f), Rgb(10, 10, 10));  // lamp, -y
    const HierarchicalSolution h = hierarchical(b, 0.01f);
    std::size_t marked = 0;
    for (std::size_t i = 0; i < h.patches.patches.size(); ++i) {
        const mesh::Patch& p = h.patches.patches[i];
        if (p.emittance[0] > 0) continue;
        for (int e = 0; e < 3; ++e) {
            const Point3& a = h.patches.positions[p.vertices[e]];
            const Point3& c = h.patches.positions[p.vertices[(e + 1) % 3]];
            const bool on_line = std::fabs(a.x()) < 1e-6f && std::fabs(c.x()) < 1e-6f;
            EXPECT_EQ(((p.contact_edges >> e) & 1) != 0, on_line) << "leaf " << i << " edge " << e;
            marked += on_line;
        }
    }
    EXPECT_GT(marked, 2u);  // the face was refined along the line
}

}  // namespace
}  // namespace radbake::radiosity

namespace radbake::radiosity {
namespace {

mesh::TriangleMesh quad_mesh(const std::string& name, std::array<Point3, 4> c,
                             std::uint32_t material) {
    mesh::TriangleMesh m;
    m.name = name;
    m.positions.assign(c.begin(), c.end());
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    m.face_material = {material, material};
    return m;
}

/// Front radiance of the bake at floor point x (y = 0), interpolated in the leaf holding it.
std::optional<Rgb> floor_radiance(const Bake& bake, const Point3& x) {
    const mesh::PatchMesh& m = bake.patches;
    for (std::size_t i = 0; i < m.patches.size(); ++i) {
        const mesh::Patch& p = m.patches[i];
        if (p.normal.y() < 0.99f || std::fabs(p.centroid.y()) > 1e-6f) continue;
        const auto [b1, b2] = barycentrics(m, i, x);
        if (b1 < -1e-6f || b2 < -1e-6f || b1 + b2 > 1 + 1e-6f) continue;
        return interpolate_radiance(bake.vertices, i, 0, b1, b2);
    }
    return std::nullopt;
}

/// A diffuse sphere (material 0, reflectance rho) and a square lamp of half side s at height y
/// facing down (material 1, black, radiance e), nothing else.
struct SphereUnderLamp {
    mesh::Scene scene;
    std::array<Point3, 4> lamp;

    SphereUnderLamp(const Point3& center, float radius, float rho, float e, float s, float y)
        : lamp{Point3(-s, y, -s), Point3(s, y, -s), Point3(s, y, s), Point3(-s, y, s)} {
        scene.materials.resize(2);
        scene.materials[0].reflectance = Rgb::Constant(rho);
        scene.materials[1].reflectance = Rgb::Zero();
        scene.materials[1].emission = Rgb::Constant(e);
        scene.meshes.push_back(quad_mesh("lamp", lamp, 1));  // -y
        scene.spheres.push_back({"ball", center, radius, 0});
    }
    /// F(x -> lamp) for a receiver at x with unit normal n (exact, the lamp above its horizon).
    double lamp_factor(const Point3& x, const Vec3& n) const {
        return quad_factor(x, n, lamp[0], lamp[1], lamp[2], lamp[3]);
    }
};

// A black plate 1 cm above a floor, under a large black lamp: the plate casts no shadow more
// than 1.2 cm past its outline, and the floor's radiance there is rho * L_e * F(x -> lamp)
// (no light comes back). The plate's outline is a near-occluder cut (mesh/contacts.h), and its
// vertices sit in the band the plate darkens by up to half. Gathered where they are, their
// value spreads over leaves of 5 cm and more (measured: 10% to 48% too dark from 2 to 12 cm
// out); gathered three gaps away, shading from 2 cm out is within 3.2% of the closed form.
TEST(Hierarchical, ANearOccluderDarkensNoMoreThanItsShadow) {
    mesh::Scene scene;
    scene.materials.resize(3);
    scene.materials[0].reflectance = Rgb::Constant(0.5f);
    scene.materials[1].reflectance = Rgb::Zero();
    scene.materials[2].reflectance = Rgb::Zero();
    const float e = 10.0f, rho = 0.5f;
    scene.materials[2].emission = Rgb::Constant(e);
    scene.meshes.push_back(quad_mesh(  // +y
        "floor", {Point3(-1, 0, -1), Point3(-1, 0, 1), Point3(1, 0, 1), Point3(1, 0, -1)}, 0));
    const float h = 0.2f, gap = 0.01f;
    scene.meshes.push_back(quad_mesh(
        "plate",  // +y
        {Point3(-h, gap, -h), Point3(-h, gap, h), Point3(h, gap, h), Point3(h, gap, -h)}, 1));
    const Point3 l0(-1, 1.5f, -1), l1(1, 1.5f, -1), l2(1, 1.5f, 1), l3(-1, 1.5f, 1);
    scene.meshes.push_back(quad_mesh("lamp", {l0, l1, l2, l3}, 2));  // -y
    BakeOptions options;
    options.method = BakeMethod::hierarchical;
    options.hierarchical.min_edge = 0.1f;
    options.hierarchical.gather_contrast = 0.01f;
    const Bake bake = run_bake(scene, options);
    ASSERT_GT(bake.stats.repair.contacts.near_pairs, 0u);
    EXPECT_GT(bake.stats.hierarchy.gather.offset_sides, 0u);

    double worst = 0;
    std::size_t checked = 0;
    for (const float d : {0.02f, 0.03f, 0.05f, 0.08f, 0.12f}) {
        for (const float along : {-0.15f, -0.05f, 0.0f, 0.1f, 0.19f}) {
            for (int side = 0; side < 4; ++side) {
                const float out = h + d;
                const Point3 x = side == 0   ? Point3(out, 0, along)
                                 : side == 1 ? Point3(-out, 0, along)
                                 : side == 2 ? Point3(along, 0, out)
                                             : Point3(along, 0, -out);
                const std::optional<Rgb> l = floor_radiance(bake, x);
                ASSERT_TRUE(l.has_value()) << x.transpose();
                const Vec3 up(0, 1, 0);
                // Radiance rho / pi * irradiance, the lamp's exitance being pi * its radiance e.
                const double expected = rho * e * quad_factor(x, up, l0, l1, l2, l3);
                worst = std::max(worst, std::fabs((*l)[1] / expected - 1.0));
                ++checked;
            }
        }
    }
    EXPECT_LT(worst, 0.05) << checked << " points";
    RecordProperty("worst_relative_error", std::to_string(worst));
}

// Lamps near and far: the final gather picks each by power over distance squared, and its
// direct light stays the sum of the closed forms, rho * sum L_e F(x -> lamp), as with the
// power table. A lamp facing away from the floor, which the selection skips, adds nothing.
TEST(Hierarchical, FinalGatherSumsNearAndFarLampsWithoutBias) {
    mesh::Scene scene;
    scene.materials.resize(2);
    const float rho = 0.5f, e = 10.0f;
    scene.materials[0].reflectance = Rgb::Constant(rho);
    scene.materials[1].reflectance = Rgb::Zero();
    scene.materials[1].emission = Rgb::Constant(e);
    scene.meshes.push_back(quad_mesh(  // +y
        "floor", {Point3(-1, 0, -1), Point3(-1, 0, 1), Point3(1, 0, 1), Point3(1, 0, -1)}, 0));
    const std::array<Point3, 4> near{Point3(-0.6f, 0.5f, -0.1f), Point3(-0.4f, 0.5f, -0.1f),
                                     Point3(-0.4f, 0.5f, 0.1f), Point3(-0.6f, 0.5f, 0.1f)};
    const std::array<Point3, 4> far{Point3(2, 3, -0.5f), Point3(3, 3, -0.5f), Point3(3, 3, 0.5f),
                                    Point3(2, 3, 0.5f)};
    scene.meshes.push_back(quad_mesh("near lamp", near, 1));  // -y
    scene.meshes.push_back(quad_mesh("far lamp", far, 1));    // -y
    scene.meshes.push_back(quad_mesh(                         // +y: lights nothing here
        "upward lamp",
        {Point3(0, 2, 0), Point3(0, 2, 0.2f), Point3(0.2f, 2, 0.2f), Point3(0.2f, 2, 0)}, 1));
    BakeOptions options;
    options.method = BakeMethod::hierarchical;
    options.hierarchical.min_edge = 0.05f;
    options.hierarchical.gather_contrast = 0.01f;  // many vertices
    const Bake bake = run_bake(scene, options);

    const VertexRadiance& v = bake.vertices;
    const std::vector<std::uint8_t> gathered = gathered_vertices(v);
    double worst = 0, mean = 0;
    std::size_t checked = 0;
    const Vec3 up(0, 1, 0);
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        const Point3& x = v.positions[i];
        // Away from the rim, where gather points are moved into their leaves.
        if (!gathered[i] || x.y() != 0.0f || x.cwiseAbs().maxCoeff() > 0.95f) continue;
        const double expected = rho * e *
                                (quad_factor(x, up, near[0], near[1], near[2], near[3]) +
                                 quad_factor(x, up, far[0], far[1], far[2], far[3]));
        const double r = v.radiance_front[i][1] / expected - 1.0;
        worst = std::max(worst, std::fabs(r));
        mean += r;
        ++checked;
    }
    EXPECT_GT(checked, 50u);
    mean /= double(checked);
    EXPECT_LT(worst, 0.03) << checked << " points";
    EXPECT_LT(std::fabs(mean), 0.005);
    RecordProperty("worst_relative_error", std::to_string(worst));
    RecordProperty("mean_relative_error", std::to_string(mean));
}

// A sphere lit by a small lamp above it, with nothing else in the scene: the radiance of
// the sphere at normal n is rho * L_e * F(point on the sphere -> lamp), the closed form. The
// bake tessellates the sphere; its final gather must measure the sphere. Gathered at the
// facets' vertices as for a flat surface, the vertices were gathered from inside the solid
// (their patches bend away from the normal) and came out black, and refined leaves inside a
// facet were gathered with the facet's normal (several percent off).
TEST(Hierarchical, ATessellatedSphereIsGatheredAsTheSphere) {
    const float e = 40000.0f, rho = 0.5f;
    const SphereUnderLamp fixture(Point3::Zero(), 1.0f, rho, e, 0.1f, 3.0f);
    BakeOptions options;
    options.method = BakeMethod::hierarchical;
    options.hierarchical.min_edge = 0.05f;
    options.hierarchical.gather_contrast = 0.01f;  // leaves refined inside the facets
    const Bake bake = run_bake(fixture.scene, options);

    const VertexRadiance& vr = bake.vertices;
    std::vector<std::uint8_t> anchored(vr.positions.size(), 0);
    for (const TAnchor& a : vr.anchors) anchored[a.vertex] = 1;
    double worst = 0;
    std::size_t checked = 0, inside_facets = 0;
    for (std::size_t v = 0; v < vr.positions.size(); ++v) {
        const float r = vr.positions[v].norm();
        const Vec3 n = vr.positions[v] / r;
        // Well inside the lamp's horizon (the closed form does not clip the lamp there).
        if (anchored[v] || r < 0.9f || r > 1.0f + 1e-4f || n.y() < 0.4f) continue;
        const double expected = rho * e * fixture.lamp_factor(n, n);  // n: on the sphere
        worst = std::max(worst, std::fabs(vr.radiance_front[v][1] / expected - 1.0));
        ++checked;
        inside_facets += r < 1.0f - 1e-4f;
    }
    EXPECT_GT(checked, 100u);
    EXPECT_GT(inside_facets, 10u);  // refined leaves' vertices, in the facets' planes
    // Nothing emits inside the sphere: the inside is dark, not gathered.
    for (std::size_t v = 0; v < vr.positions.size(); ++v) {
        if (vr.positions[v].norm() < 1.0f + 1e-4f) {
            EXPECT_EQ(vr.radiance_back[v].maxCoeff(), 0.0f);
        }
    }
    EXPECT_LT(worst, 0.02) << checked << " vertices";
    RecordProperty("worst_relative_error", std::to_string(worst));
}

// A white sphere resting on a white floor under a lamp, open to the sky: the power that leaves
// the scene, accounted by the links (emitted - absorbed), matches the power the leaves' rays see
// leave. The floor's planar cluster is much larger than the sphere's leaves near the contact,
// and a link between them estimated from the floor's sample points gave those leaves 60 times
// the floor's radiosity in one link: the red channel (rho 0.9) then fed back on itself and the
// links had absorbed 7 times too much when the solve stopped. Such clusters are split while an
// element is within their sample spacing (links between elements have exact factors).
TEST(Hierarchical, ASphereOnAFloorAbsorbsWhatItsRaysDoNotSeeLeave) {
    mesh::Scene scene;
    scene.materials.resize(2);
    scene.materials[0].reflectance = Rgb(0.9f, 0.7f, 0.5f);
    scene.materials[1].reflectance = Rgb::Zero();
    scene.materials[1].emission = Rgb::Constant(20.0f);
    scene.meshes.push_back(quad_mesh(  // +y
        "floor", {Point3(-3, 0, -3), Point3(-3, 0, 3), Point3(3, 0, 3), Point3(3, 0, -3)}, 0));
    const float s = 0.5f, y = 2.5f;
    scene.meshes.push_back(quad_mesh(  // -y
        "lamp", {Point3(-s, y, -s), Point3(s, y, -s), Point3(s, y, s), Point3(-s, y, s)}, 1));
    scene.spheres.push_back({"ball", Point3(0.8f, 0.6f, 0.3f), 0.6f, 0});
    BakeOptions options;
    options.method = BakeMethod::hierarchical;
    options.hierarchical.gather.rays = 0;  // the balance is the links' and the leaves' rays
    const Bake bake = run_bake(scene, options);
    const EnergyBalance& e = bake.stats.energy;
    double worst = 0;
    for (std::size_t c = 0; c < 3; ++c) {
        EXPECT_GT(e.escaped_rays[c], 0.3 * e.emitted[c]);
        EXPECT_NEAR(e.escaped[c], e.escaped_rays[c], 0.03 * e.emitted[c]) << "channel " << c;
        worst = std::max(worst, std::fabs(e.escaped[c] - e.escaped_rays[c]) / e.emitted[c]);
    }
    RecordProperty("worst_difference_over_emitted", std::to_string(worst));
}

// A lamp inside a sphere lights its inside (the back of its patches): a dome is not dark.
// Direct light at the bottom of the dome: rho L_e F(point -> lamp), the closed form.
TEST(Hierarchical, ALampInsideASphereLightsItsInside) {
    const float e = 10.0f, rho = 0.5f;
    const SphereUnderLamp fixture(Point3::Zero(), 2.0f, rho, e, 0.2f, 1.0f);  // a dome
    BakeOptions options;
    options.method = BakeMethod::hierarchical;
    options.hierarchical.min_edge = 0.2f;
    const Bake bake = run_bake(fixture.scene, options);
    const VertexRadiance& vr = bake.vertices;
    std::size_t checked = 0;
    for (std::size_t v = 0; v < vr.positions.size(); ++v) {
        const Vec3 n = vr.positions[v].normalized();
        if (vr.positions[v].norm() < 1.9f || n.y() > -0.95f) continue;  // the dome's bottom
        const Point3& x = vr.positions[v];
        EXPECT_GT(vr.radiance_back[v][1], rho * e * fixture.lamp_factor(x, -n))  // direct and more
            << x.transpose();
        ++checked;
    }
    EXPECT_GT(checked, 0u);
}

// The patch options' contacts reach the hierarchical bake's roots too (`--no-contacts`).
TEST(Hierarchical, ContactsCanBeSwitchedOff) {
    mesh::Scene scene;
    scene.materials.resize(2);
    scene.materials[0].reflectance = Rgb::Constant(0.5f);
    scene.materials[1].emission = Rgb::Constant(10.0f);
    scene.meshes.push_back(quad_mesh(  // +y
        "floor", {Point3(-1, 0, -1), Point3(-1, 0, 1), Point3(1, 0, 1), Point3(1, 0, -1)}, 0));
    scene.meshes.push_back(quad_mesh(  // +y, 1 cm above the floor
        "plate",
        {Point3(-0.2f, 0.01f, -0.2f), Point3(-0.2f, 0.01f, 0.2f), Point3(0.2f, 0.01f, 0.2f),
         Point3(0.2f, 0.01f, -0.2f)},
        0));
    scene.meshes.push_back(quad_mesh(  // -y
        "lamp", {Point3(-1, 1, -1), Point3(1, 1, -1), Point3(1, 1, 1), Point3(-1, 1, 1)}, 1));
    BakeOptions options;
    options.method = BakeMethod::hierarchical;
    options.hierarchical.min_edge = 0.1f;
    options.hierarchical.gather.rays = 16;
    EXPECT_GT(run_bake(scene, options).stats.repair.contacts.near_pairs, 0u);
    options.patches.contacts.enabled = false;
    EXPECT_EQ(run_bake(scene, options).stats.repair.contacts.near_pairs, 0u);
}

}  // namespace
}  // namespace radbake::radiosity
