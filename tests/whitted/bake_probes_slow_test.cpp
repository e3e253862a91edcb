// The bake against the reference path tracer on the Cornell box: the interpolated radiance at 20
// fixed surface points, and each wall's mean radiance (paired at the same random points).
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

const mesh::Scene& cornell_box() {
    static const mesh::Scene scene = mesh::load_scene(RADBAKE_DATA_DIR "/cornell-box/scene.json");
    return scene;
}

/// The default bake (about 10,000 patches), once for all tests.
const radiosity::Bake& default_bake() {
    static const radiosity::Bake bake =
        radiosity::run_bake(cornell_box(), radiosity::BakeOptions{});
    return bake;
}

using probes::PatchLocator;
using probes::SurfacePoint;

// The path tracer's camera sits this far off the surface (mm), seeing about 1 mm.
constexpr float k_distance = 5.0f;

Rgb path_traced_radiance(const Point3& p, const Vec3& n, int spp, std::uint64_t seed) {
    return probes::path_traced_radiance(cornell_box(), p, n, k_distance, 1.0f, spp, seed);
}

Rgb baked_radiance(const SurfacePoint& s) {
    return radiosity::interpolate_radiance(default_bake().vertices, s.patch, 0, s.b1, s.b2);
}

TEST(BakeProbes, RadianceAtTwentyPointsMatchesThePathTracerWithinThreePercent) {
    const radiosity::Bake& bake = default_bake();
    const PatchLocator locator(bake.patches);
    // Each probe is a ray from inside the room to the surface point; all points are at least
    // ~50 mm from edges and shadow boundaries are avoided where possible.
    const std::vector<probes::Probe> probes = {
        {"floor, front right", {420, 100, 90}, {0, -1, 0}},
        {"floor, back left", {180, 100, 470}, {0, -1, 0}},
        {"floor, between the blocks", {120, 100, 380}, {0, -1, 0}},
        {"floor, front", {300, 100, 30}, {0, -1, 0}},
        {"ceiling, front right", {100, 400, 100}, {0, 1, 0}},
        {"ceiling, back left", {450, 400, 450}, {0, 1, 0}},
        {"ceiling, back right", {120, 400, 440}, {0, 1, 0}},
        {"back wall, low right", {100, 100, 400}, {0, 0, 1}},
        {"back wall, high left", {450, 450, 400}, {0, 0, 1}},
        {"back wall, middle", {280, 300, 400}, {0, 0, 1}},
        {"green wall, low back", {200, 100, 450}, {-1, 0, 0}},
        {"green wall, middle front", {200, 300, 150}, {-1, 0, 0}},
        {"green wall, high", {200, 450, 400}, {-1, 0, 0}},
        {"red wall, low front", {450, 100, 100}, {1, 0, 0}},
        {"red wall, middle back", {450, 300, 450}, {1, 0, 0}},
        {"red wall, high", {450, 450, 200}, {1, 0, 0}},
        {"short block, top", {185, 300, 170}, {0, -1, 0}},
        {"tall block, top", {370, 450, 350}, {0, -1, 0}},
        {"tall block, side facing the red wall", {520, 150, 330}, {-1, 0, 0}},
        {"short block, front side", {210, 80, 20}, {0, 0, 1}},
    };
    ASSERT_EQ(probes.size(), 20u);
    const std::vector<SurfacePoint> points = radbake::probes::locate_all(locator, probes);
    ASSERT_EQ(points.size(), probes.size());
    constexpr int k_spp = 1 << 16;
    std::vector<Rgb> reference(points.size());
    tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
        reference[i] = path_traced_radiance(points[i].position, points[i].normal, k_spp, 11 + i);
    });
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Rgb baked = baked_radiance(points[i]);
        const float rel = luminance(baked) / luminance(reference[i]) - 1.0f;
        std::printf("%-40s bake %.4f %.4f %.4f  path %.4f %.4f %.4f  luminance %+.2f%%\n",
                    probes[i].where.c_str(), baked[0], baked[1], baked[2], reference[i][0],
                    reference[i][1], reference[i][2], 100.0f * rel);
        EXPECT_LT(std::fabs(rel), 0.03f) << probes[i].where;
        // Each channel too, where it carries at least a tenth of the luminance (the red wall
        // reflects almost no blue).
        for (int c = 0; c < 3; ++c) {
            if (reference[i][c] < 0.1f * luminance(reference[i])) continue;
            EXPECT_NEAR(baked[c], reference[i][c], 0.03f * reference[i][c])
                << probes[i].where << ", channel " << c;
        }
    }
}

TEST(BakeProbes, EachWallsMeanRadianceMatchesThePathTracerWithinTwoPercent) {
    const radiosity::Bake& bake = default_bake();
    const mesh::Scene& scene = cornell_box();
    const PatchLocator locator(bake.patches);
    constexpr int k_points = 256, k_spp = 4096;
    for (std::size_t object = 0; object < scene.meshes.size(); ++object) {
        std::vector<std::size_t> patches;
        std::vector<double> cdf;
        double area = 0;
        Eigen::Array3d exact = Eigen::Array3d::Zero();
        for (std::size_t p = 0; p < bake.patches.patches.size(); ++p) {
            const mesh::Patch& patch = bake.patches.patches[p];
            if (patch.object != object) continue;
            patches.push_back(p);
            area += patch.area;
            cdf.push_back(area);
            exact += double(patch.area) * (bake.radiosity[2 * p] * k_inv_pi).cast<double>();
        }
        ASSERT_FALSE(patches.empty());
        if (bake.patches.patches[patches[0]].emittance.maxCoeff() > 0) continue;
        exact /= area;
        // Points uniform over the wall's area, stratified in the patch choice.
        std::vector<SurfacePoint> points;
        int hidden = 0;
        Rng rng(5, object);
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
            // The camera must see the point: not from above the lamp (0.1 mm under the
            // ceiling) or from inside a block standing on the floor.
            const Point3 eye = x + k_distance * patch.normal;
            const auto seen = locator.locate(eye, x - eye);
            if (!seen || seen->patch != p) {
                ++hidden;
                --k;
                continue;
            }
            points.push_back({x, patch.normal, p, b[1], b[2]});
        }
        std::vector<Rgb> traced(points.size());
        tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
            traced[i] = path_traced_radiance(points[i].position, points[i].normal, k_spp,
                                             1000 * (object + 1) + i);
        });
        Eigen::Array3d mean_traced = Eigen::Array3d::Zero(), mean_baked = Eigen::Array3d::Zero();
        for (std::size_t i = 0; i < points.size(); ++i) {
            mean_traced += traced[i].cast<double>() / double(points.size());
            mean_baked += baked_radiance(points[i]).cast<double>() / double(points.size());
        }
        const double lum_traced =
            0.2126 * mean_traced[0] + 0.7152 * mean_traced[1] + 0.0722 * mean_traced[2];
        const double lum_baked =
            0.2126 * mean_baked[0] + 0.7152 * mean_baked[1] + 0.0722 * mean_baked[2];
        std::printf(
            "%-18s bake %.4f %.4f %.4f (area mean %.4f %.4f %.4f)  path %.4f %.4f %.4f  "
            "%+.2f%% (%d hidden points redrawn)\n",
            scene.meshes[object].name.c_str(), mean_baked[0], mean_baked[1], mean_baked[2],
            exact[0], exact[1], exact[2], mean_traced[0], mean_traced[1], mean_traced[2],
            100.0 * (lum_baked / lum_traced - 1.0), hidden);
        EXPECT_NEAR(lum_baked, lum_traced, 0.02 * lum_traced) << scene.meshes[object].name;
    }
}

}  // namespace
}  // namespace radbake
