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
