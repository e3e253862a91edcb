#include "radiosity/ray_scene.h"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "mesh/random.h"

namespace radbake::radiosity {
namespace {

// A unit square in the plane z = 0, front side +z, plus a unit sphere at (0, 0, 5).
struct Fixture {
    std::vector<Point3> positions{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    std::vector<std::array<std::uint32_t, 3>> triangles{{0, 1, 2}, {0, 2, 3}};
    std::vector<SphereShape> spheres{{Point3(0, 0, 5), 1.0f}};
    RayScene scene{std::vector<TriangleSet>{{positions, triangles}}, spheres};
};

TEST(RayScene, TriangleHitGivesDistanceBarycentricsAndFrontNormal) {
    Fixture f;
    const Hit hit = f.scene.intersect(Ray{Point3(0.5f, -0.5f, -2), Vec3(0, 0, 1)});
    ASSERT_TRUE(hit.valid());
    EXPECT_EQ(hit.geom_id, 0u);
    EXPECT_EQ(hit.prim_id, 0u);
    EXPECT_NEAR(hit.t, 2.0f, 1e-6f);
    // p = (1-u-v) v0 + u v1 + v v2 = (0.5, -0.5, 0)
    const Point3 p =
        (1 - hit.u - hit.v) * f.positions[0] + hit.u * f.positions[1] + hit.v * f.positions[2];
    EXPECT_NEAR((p - Point3(0.5f, -0.5f, 0)).norm(), 0.0f, 1e-6f);
    EXPECT_NEAR(hit.normal.z(), 1.0f, 1e-6f);  // (v1 - v0) x (v2 - v0) is +z
}

TEST(RayScene, RayPlaneMissesOutsideTheSquareAndBehindTheOrigin) {
    Fixture f;
    EXPECT_FALSE(f.scene.intersect(Ray{Point3(1.5f, 0, -2), Vec3(0, 0, 1)}).valid());
    EXPECT_FALSE(f.scene.intersect(Ray{Point3(0.2f, 0.1f, -2), Vec3(0, 0, -1)}).valid());
    EXPECT_FALSE(f.scene.intersect(Ray{Point3(0.2f, 0.1f, -2), Vec3(0, 0, 1), 0, 1.5f}).valid());
}

TEST(RayScene, SphereFromOutsideInsideTangentMissAndBehind) {
    Fixture f;
    const Hit outside = f.scene.intersect(Ray{Point3(0, 0, 10), Vec3(0, 0, -1)});
    ASSERT_TRUE(outside.valid());
    EXPECT_EQ(outside.geom_id, f.scene.sphere_geom_id());
    EXPECT_NEAR(outside.t, 4.0f, 1e-5f);
    EXPECT_NEAR(outside.normal.z(), 1.0f, 1e-5f);  // outward

    const Hit inside = f.scene.intersect(Ray{Point3(0, 0, 5), Vec3(1, 0, 0)});
    ASSERT_TRUE(inside.valid());
    EXPECT_NEAR(inside.t, 1.0f, 1e-5f);
    EXPECT_NEAR(inside.normal.x(), 1.0f, 1e-5f);  // still outward: the ray leaves through it

    const Hit tangent = f.scene.intersect(Ray{Point3(1, -3, 5), Vec3(0, 1, 0)});
    ASSERT_TRUE(tangent.valid());
    EXPECT_NEAR(tangent.t, 3.0f, 1e-3f);

    EXPECT_FALSE(f.scene.intersect(Ray{Point3(1.01f, -3, 5), Vec3(0, 1, 0)}).valid());
    EXPECT_FALSE(f.scene.intersect(Ray{Point3(0, 0, 10), Vec3(0, 0, 1)}).valid());  // behind
}

TEST(RayScene, OccludedMatchesIntersectAndRespectsTFar) {
    Fixture f;
    EXPECT_TRUE(f.scene.occluded(Ray{Point3(0, 0, 10), Vec3(0, 0, -1)}));
    EXPECT_FALSE(f.scene.occluded(Ray{Point3(0, 0, 10), Vec3(0, 0, -1), 0, 3.9f}));
    EXPECT_FALSE(f.scene.occluded(Ray{Point3(3, 0, 10), Vec3(0, 0, -1)}));
}

/// The batched answers for `rays` at packet width `width` against the single-ray queries, ray by
/// ray: the same triangle, the same occlusion (single occluded, and a closest hit, alike), the
/// same distance and normal up to rounding. Returns how many rays hit something.
int expect_batches_match_single_rays(const RayScene& scene, const std::vector<Ray>& rays,
                                     RayScene::PacketWidth width) {
    std::vector<Hit> hits(rays.size());
    std::vector<std::uint8_t> blocked(rays.size());
    scene.intersect(rays, hits, false, width);
    scene.occluded(rays, blocked, false, width);
    int valid = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const Hit one = scene.intersect(rays[i]);
        valid += one.valid() ? 1 : 0;
        EXPECT_EQ(one.geom_id, hits[i].geom_id) << i;
        EXPECT_EQ(one.prim_id, hits[i].prim_id) << i;
        EXPECT_EQ(one.valid(), blocked[i] != 0) << i;
        EXPECT_EQ(scene.occluded(rays[i]), blocked[i] != 0) << i;
        if (one.valid()) {
            EXPECT_NEAR(one.t, hits[i].t, 1e-4f) << i;
            EXPECT_NEAR((one.normal - hits[i].normal).norm(), 0.0f, 1e-6f) << i;
        }
    }
    return valid;
}

TEST(RayScene, PacketQueriesAgreeWithSingleRays) {
    Fixture f;
    std::vector<Ray> rays;
    for (int i = 0; i < 37; ++i) {
        const float x = -1.6f + 0.09f * static_cast<float>(i);
        rays.push_back(Ray{Point3(x, 0.3f, 10), Vec3(0.01f * static_cast<float>(i), 0, -1)});
    }
    // 37 rays: two full 16-wide packets and a partial one, four full 8-wide and a partial one.
    for (const auto width : {RayScene::PacketWidth::eight, RayScene::PacketWidth::sixteen,
                             RayScene::PacketWidth::native}) {
        expect_batches_match_single_rays(f.scene, rays, width);
    }
}

TEST(RayScene, BatchesOfMixedDirectionsAgreeWithSingleRays) {
    // Batched incoherent queries go to Embree grouped by direction octant in chunks (1024 rays);
    // each answer must still land on its own ray. 2500 rays from all around the quad and sphere,
    // in all eight octants, cross two chunk seams.
    Fixture f;
    Rng rng(5);
    std::vector<Ray> rays;
    for (int i = 0; i < 2500; ++i) {
        const Point3 o(4.0f * rng.uniform() - 2.0f, 4.0f * rng.uniform() - 2.0f,
                       8.0f * rng.uniform() - 2.0f);
        const Point3 target(2.0f * rng.uniform() - 1.0f, 2.0f * rng.uniform() - 1.0f,
                            6.0f * rng.uniform() - 0.5f);
        rays.push_back(Ray{o, (target - o).normalized(), 0.0f, i % 3 == 0 ? 2.0f : k_infinity});
    }
    std::array<int, 8> octants{};
    for (const Ray& r : rays) {
        ++octants[(r.direction.x() < 0 ? 1 : 0) | (r.direction.y() < 0 ? 2 : 0) |
                  (r.direction.z() < 0 ? 4 : 0)];
    }
    for (const int n : octants) ASSERT_GT(n, 50);
    for (const auto width : {RayScene::PacketWidth::eight, RayScene::PacketWidth::sixteen}) {
        const int valid = expect_batches_match_single_rays(f.scene, rays, width);
        EXPECT_GT(valid, 500);
        EXPECT_LT(valid, 2000);
    }
}

TEST(RayScene, EveryTriangleOfPairedQuadsReportsItsOwnIndexBarycentricsAndNormal) {
    // RayScene hands Embree neighbouring triangles as quads; a hit must still name the mesh's
    // triangle, its barycentrics in that triangle's own vertex order and its own normal. Side by
    // side in x, each shape in its own unit cell: a quad split along either diagonal with its
    // triangles' vertices listed from every corner, a bent (non-planar) pair, a pair facing -z,
    // two neighbours whose shared edge runs the same way in both (not a quad), and a lone
    // triangle at the end.
    std::vector<Point3> positions;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    const auto cell = [&](float x0, std::array<float, 4> z) {
        const auto first = static_cast<std::uint32_t>(positions.size());
        positions.insert(positions.end(), {Point3(x0, 0, z[0]), Point3(x0 + 1, 0, z[1]),
                                           Point3(x0 + 1, 1, z[2]), Point3(x0, 1, z[3])});
        return first;
    };
    const auto add = [&](std::uint32_t base, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        triangles.push_back({base + a, base + b, base + c});
    };
    std::uint32_t b = cell(0, {0, 0, 0, 0});
    add(b, 0, 1, 2), add(b, 0, 2, 3);  // a fan
    b = cell(2, {0, 0, 0, 0});
    add(b, 1, 2, 0), add(b, 3, 0, 2);  // the same diagonal, other first vertices
    b = cell(4, {0, 0, 0, 0});
    add(b, 3, 1, 2), add(b, 1, 3, 0);  // the other diagonal
    b = cell(6, {0, 0, 0, 0});
    add(b, 2, 3, 1), add(b, 0, 1, 3);
    b = cell(8, {0, 0.4f, 0, 0.1f});
    add(b, 0, 1, 2), add(b, 2, 3, 0);  // bent along its diagonal
    b = cell(10, {0, 0, 0, 0});
    add(b, 0, 2, 1), add(b, 0, 3, 2);  // facing -z
    b = cell(12, {0, 0, 0, 0});
    add(b, 0, 1, 2), add(b, 2, 0, 3);  // edge 0-2 the same way in both: they cannot pair
    b = cell(14, {0, 0, 0, 0});
    add(b, 0, 1, 2);  // alone
    RayScene scene(std::vector<TriangleSet>{{positions, triangles}}, {});

    Rng rng(11);
    std::vector<Ray> rays;
    struct Expected {
        std::uint32_t triangle;
        float u, v;
    };
    std::vector<Expected> expected;
    for (std::uint32_t t = 0; t < triangles.size(); ++t) {
        for (int k = 0; k < 40; ++k) {
            // A point well inside triangle t, then a ray straight down onto it.
            float u, v;
            do {
                u = 0.05f + 0.9f * rng.uniform();
                v = 0.05f + 0.9f * rng.uniform();
            } while (u + v > 0.95f);
            const auto& tri = triangles[t];
            const Point3 p =
                (1 - u - v) * positions[tri[0]] + u * positions[tri[1]] + v * positions[tri[2]];
            rays.push_back(Ray{p + Vec3(0, 0, 3), Vec3(0, 0, -1)});
            expected.push_back({t, u, v});
        }
    }
    std::vector<Hit> hits(rays.size());
    scene.intersect(rays, hits);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const Expected& e = expected[i];
        const auto& tri = triangles[e.triangle];
        const Vec3 normal = (positions[tri[1]] - positions[tri[0]])
                                .cross(positions[tri[2]] - positions[tri[0]])
                                .normalized();
        for (const Hit& hit : {scene.intersect(rays[i]), hits[i]}) {
            ASSERT_TRUE(hit.valid()) << i;
            EXPECT_EQ(hit.prim_id, e.triangle) << i;
            EXPECT_NEAR(hit.u, e.u, 1e-5f) << i;
            EXPECT_NEAR(hit.v, e.v, 1e-5f) << i;
            EXPECT_NEAR((hit.normal - normal).norm(), 0.0f, 1e-5f) << i;
        }
    }
}

TEST(RayScene, NativePacketWidthIsSixteenOnlyWithAvx512) {
    Fixture f;
    // Embree's 16-wide kernels need its AVX512 target (F, CD, DQ, BW and VL), which Debian 12's
    // Embree 3.13 is built with; on any other CPU its widest native packet is 8.
    const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
                        __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
                        __builtin_cpu_supports("avx512vl");
    EXPECT_EQ(f.scene.native_packet_width(),
              avx512 ? RayScene::PacketWidth::sixteen : RayScene::PacketWidth::eight);
}

TEST(RayScene, OffsetOriginLeavesTheSurface) {
    Fixture f;
    const Point3 p(0.3f, 0.2f, 0.0f);
    const Point3 above = offset_ray_origin(p, Vec3(0, 0, 1));
    EXPECT_GT(above.z(), 0.0f);
    // A grazing ray from the offset point must not hit the square it leaves.
    const Hit grazing = f.scene.intersect(Ray{above, Vec3(1, 0.2f, 1e-3f)});
    EXPECT_FALSE(grazing.valid() && grazing.geom_id == 0);
    const Point3 far_point(500.0f, 300.0f, 0.0f);
    const Point3 moved = offset_ray_origin(far_point, Vec3(0, 0, -1));
    EXPECT_LT(moved.z(), 0.0f);
    EXPECT_LT((moved - far_point).norm(), 0.05f);
}

}  // namespace
}  // namespace radbake::radiosity
