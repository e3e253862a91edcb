// A room lit only by the sky through a window (data/scenes/window-room): the flat bake's
// radiance at fixed surface points and each wall's mean against the path tracer, within 3%.
// Checks that escaping gathering rays collect sky radiance (form_factors.h, sky_irradiance)
// and that the solver carries it on as B = E + rho (S + F B).
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "mesh/random.h"
#include "mesh/sampling.h"
#include "mesh/scene_loader.h"
#include "probes.h"
#include "radiosity/bake.h"
#include "radiosity/ray_scene.h"
#include "radiosity/vertex_radiance.h"
#include "whitted/path_tracer.h"

namespace radbake {
namespace {

const mesh::Scene& window_room() {
    static const mesh::Scene scene =
        mesh::load_scene(RADBAKE_DATA_DIR "/scenes/window-room/scene.json");
    return scene;
}

/// Gathering rays per patch side: the window is a small part of most hemispheres, and
/// stratified rays count it to about the stratum size along its outline.
constexpr int k_rays_per_patch = 2304;

const radiosity::Bake& room_bake() {
    static const radiosity::Bake bake = [] {
        radiosity::BakeOptions options;
        options.form_factors.rays_per_patch = k_rays_per_patch;
        return radiosity::run_bake(window_room(), options);
    }();
    return bake;
}

// The path tracer's 1-pixel camera sits this far off the surface (m), seeing about 1 cm.
constexpr float k_distance = 0.05f;

using probes::SurfacePoint;

Rgb path_traced_radiance(const Point3& p, const Vec3& n, int spp, std::uint64_t seed) {
    return probes::path_traced_radiance(window_room(), p, n, k_distance, 0.01f, spp, seed);
}

Rgb baked_radiance(const SurfacePoint& s) {
    return radiosity::interpolate_radiance(room_bake().vertices, s.patch, 0, s.b1, s.b2);
}

TEST(SkyBakeProbes, TheSkyPowerIsReportedAndBalanced) {
    const radiosity::BakeStats& stats = room_bake().stats;
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(stats.energy.emitted[c], 0.0);
        EXPECT_GT(stats.energy.sky_received[c], 0.0);
        const double in = stats.energy.sky_received[c];
        EXPECT_NEAR(stats.energy.absorbed[c] + stats.energy.escaped[c], in, 1e-3 * in);
    }
}

TEST(SkyBakeProbes, RadianceAtFixedPointsMatchesThePathTracerWithinThreePercent) {
    const radiosity::Bake& bake = room_bake();
    const probes::PatchLocator locator(bake.patches);
    // Rays from inside the room to points at least 0.3 m from edges and the window's outline.
    const std::vector<probes::Probe> probes = {
        {"floor, near the window", {2.0f, 1, 0.8f}, {0, -1, 0}},
        {"floor, middle", {2.2f, 1, 1.6f}, {0, -1, 0}},
        {"floor, back left", {0.6f, 1, 2.5f}, {0, -1, 0}},
        {"floor, back right", {3.4f, 1, 2.4f}, {0, -1, 0}},
        {"ceiling, middle", {2.0f, 1, 1.5f}, {0, 1, 0}},
        {"ceiling, back", {1.0f, 1, 2.5f}, {0, 1, 0}},
        {"back wall, middle", {2.0f, 1.2f, 1}, {0, 0, 1}},
        {"back wall, low left", {0.7f, 0.4f, 1}, {0, 0, 1}},
        {"left wall, near the window", {1, 1.3f, 0.6f}, {-1, 0, 0}},
        {"left wall, back", {1, 1.0f, 2.4f}, {-1, 0, 0}},
        {"right wall, middle", {3, 1.5f, 1.5f}, {1, 0, 0}},
        {"window wall, under the window", {1.93f, 0.37f, 1}, {0, 0, -1}},
        {"window wall, above the window", {1.5f, 2.3f, 1}, {0, 0, -1}},
    };
    const std::vector<SurfacePoint> points = radbake::probes::locate_all(locator, probes);
    ASSERT_EQ(points.size(), probes.size());
    constexpr int k_spp = 1 << 14;
    std::vector<Rgb> reference(points.size());
    tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
        reference[i] = path_traced_radiance(points[i].position, points[i].normal, k_spp, 3 + i);
    });
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Rgb baked = baked_radiance(points[i]);
        const float rel = luminance(baked) / luminance(reference[i]) - 1.0f;
        std::printf("%-32s bake %.4f %.4f %.4f  path %.4f %.4f %.4f  luminance %+.2f%%\n",
                    probes[i].where.c_str(), baked[0], baked[1], baked[2], reference[i][0],
                    reference[i][1], reference[i][2], 100.0f * rel);
        EXPECT_GT(luminance(reference[i]), 0.0f) << probes[i].where;
        EXPECT_LT(std::fabs(rel), 0.03f) << probes[i].where;
    }
}

TEST(SkyBakeProbes, EachWallsMeanRadianceMatchesThePathTracerWithinThreePercent) {
    const radiosity::Bake& bake = room_bake();
    const mesh::Scene& scene = window_room();
    constexpr int k_points = 128, k_spp = 2048;
    for (std::size_t object = 0; object < scene.meshes.size(); ++object) {
        std::vector<std::size_t> patches;
        std::vector<double> cdf;
        double area = 0;
        for (std::size_t p = 0; p < bake.patches.patches.size(); ++p) {
            if (bake.patches.patches[p].object != object) continue;
            patches.push_back(p);
            area += bake.patches.patches[p].area;
            cdf.push_back(area);
        }
        ASSERT_FALSE(patches.empty());
        std::vector<SurfacePoint> points;
        Rng rng(9, object);
        for (int k = 0; k < k_points; ++k) {
            const double u = (k + rng.uniform_double()) / k_points * area;
            const std::size_t i =
                std::size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
            const std::size_t p = patches[std::min(i, patches.size() - 1)];
            const auto b = sample_triangle(Vec2(rng.uniform(), rng.uniform()));
            const mesh::Patch& patch = bake.patches.patches[p];
            const Point3 x = b[0] * bake.patches.positions[patch.vertices[0]] +
                             b[1] * bake.patches.positions[patch.vertices[1]] +
                             b[2] * bake.patches.positions[patch.vertices[2]];
            points.push_back({x, patch.normal, p, b[1], b[2]});
        }
        std::vector<Rgb> traced(points.size());
        tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
            traced[i] = path_traced_radiance(points[i].position, points[i].normal, k_spp,
                                             1000 * (object + 1) + i);
        });
        double lum_traced = 0, lum_baked = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            lum_traced += luminance(traced[i]) / double(points.size());
            lum_baked += luminance(baked_radiance(points[i])) / double(points.size());
        }
        std::printf("%-18s bake %.4f  path %.4f  %+.2f%%\n", scene.meshes[object].name.c_str(),
                    lum_baked, lum_traced, 100.0 * (lum_baked / lum_traced - 1.0));
        EXPECT_NEAR(lum_baked, lum_traced, 0.03 * lum_traced) << scene.meshes[object].name;
    }
}

}  // namespace
}  // namespace radbake
