// The Whitted renderer through mirrors and glass on real bakes, against the path tracer: a mirror
// in the Cornell box shows the walls as the path tracer does; under a glass sphere the floor is
// lit through the glass only when the bake follows specular paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>

#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "whitted/camera.h"
#include "whitted/compare.h"
#include "whitted/path_tracer.h"
#include "whitted/scene_geometry.h"
#include "whitted/whitted_renderer.h"

namespace radbake::whitted {
namespace {

const std::filesystem::path k_data = RADBAKE_DATA_DIR;
constexpr int k_size = 96;

/// Pixels whose centre ray and the centre rays of its 4 neighbours meet `type` first.
std::vector<bool> material_mask(const mesh::Scene& scene, mesh::MaterialType type) {
    const SceneGeometry geometry(scene);
    const Camera camera(scene.camera);
    std::vector<bool> hits(k_size * k_size), mask(k_size * k_size);
    for (int y = 0; y < k_size; ++y) {
        for (int x = 0; x < k_size; ++x) {
            const auto hit = geometry.intersect(camera.generate_ray(x + 0.5f, y + 0.5f));
            hits[y * k_size + x] = hit && scene.materials[hit->material].type == type;
        }
    }
    for (int y = 1; y + 1 < k_size; ++y) {
        for (int x = 1; x + 1 < k_size; ++x) {
            mask[y * k_size + x] = hits[y * k_size + x] && hits[y * k_size + x - 1] &&
                                   hits[y * k_size + x + 1] && hits[(y - 1) * k_size + x] &&
                                   hits[(y + 1) * k_size + x];
        }
    }
    return mask;
}

std::array<double, 3> masked_mean(const Image& image, const std::vector<bool>& mask) {
    std::array<double, 3> sum{};
    double n = 0;
    for (std::size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i]) continue;
        for (int c = 0; c < 3; ++c) sum[c] += image.pixels[i][c];
        n += 1;
    }
    for (double& s : sum) s /= n;
    return sum;
}

double masked_relmse(const Image& test, const Image& reference, const std::vector<bool>& mask) {
    double sum = 0, n = 0;
    for (std::size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i]) continue;
        for (int c = 0; c < 3; ++c) {
            const double d = test.pixels[i][c] - reference.pixels[i][c];
            sum += d * d / (reference.pixels[i][c] * reference.pixels[i][c] + 0.01);
            n += 1;
        }
    }
    return sum / n;
}

/// Pixels whose centre ray meets the diffuse floor (y = 0) first, within `radius` of the point
/// under the sphere's centre (x = z = 0).
std::vector<bool> floor_mask(const mesh::Scene& scene, float radius) {
    const SceneGeometry geometry(scene);
    const Camera camera(scene.camera);
    std::vector<bool> mask(k_size * k_size);
    for (int y = 0; y < k_size; ++y) {
        for (int x = 0; x < k_size; ++x) {
            const auto hit = geometry.intersect(camera.generate_ray(x + 0.5f, y + 0.5f));
            if (!hit || scene.materials[hit->material].type != mesh::MaterialType::diffuse)
                continue;
            const Point3& p = hit->position;
            mask[y * k_size + x] =
                std::abs(p.y()) < 1 && p.x() * p.x() + p.z() * p.z() < radius * radius;
        }
    }
    return mask;
}

mesh::Scene load(const char* name) {
    mesh::LoadOptions load;
    load.width = load.height = k_size;
    return mesh::load_scene(k_data / "scenes" / name, load);
}

Image reference_render(const mesh::Scene& scene, int spp) {
    RenderOptions options;
    options.samples_per_pixel = spp;
    options.seed = 3;
    return path_trace(scene, options);
}

TEST(WhittedSpecular, MirrorShowsTheWallsAsThePathTracerDoes) {
    const mesh::Scene scene = load("cornell-mirror.json");
    const std::vector<bool> mask = material_mask(scene, mesh::MaterialType::mirror);
    ASSERT_GT(std::count(mask.begin(), mask.end(), true), 300);
    const radiosity::Bake bake = radiosity::run_bake(scene, radiosity::BakeOptions{});
    const Image whitted = render_whitted(scene, bake, WhittedOptions{});
    const Image reference = reference_render(scene, 512);
    const auto w = masked_mean(whitted, mask), r = masked_mean(reference, mask);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(w[c], r[c], 0.03 * r[c]) << c;
    EXPECT_LE(masked_relmse(whitted, reference, mask), 0.02);
    // Without specular bounces at render time the mirror would be black.
    WhittedOptions no_bounce;
    no_bounce.max_depth = 0;
    EXPECT_LT(masked_mean(render_whitted(scene, bake, no_bounce), mask)[0], 1e-6);
}

TEST(WhittedSpecular, FloorUnderGlassIsLitOnlyWithSpecularPaths) {
    mesh::Scene scene = load("glass-sphere.json");
    // The sphere's bottom is 20 mm above the floor: a camera low on the floor looks under it at
    // the spot the glass focuses light on.
    scene.camera.position = Point3(0, 10, -500);
    scene.camera.look_at = Point3(0, 0, 0);
    scene.camera.fov_y_degrees = 12;
    const std::vector<bool> mask = floor_mask(scene, 50.0f);
    ASSERT_GT(std::count(mask.begin(), mask.end(), true), 100);
    radiosity::BakeOptions options;
    const radiosity::Bake with = radiosity::run_bake(scene, options);
    options.form_factors.specular_paths = false;
    const radiosity::Bake without = radiosity::run_bake(scene, options);

    // In the bake: floor patches right under the sphere (centre x = z = 0, radius 100).
    auto floor_under_sphere = [](const radiosity::Bake& bake) {
        double sum = 0, area = 0;
        for (std::size_t i = 0; i < bake.patches.patches.size(); ++i) {
            const mesh::Patch& p = bake.patches.patches[i];
            if (std::abs(p.centroid.y()) > 1 ||
                p.centroid.x() * p.centroid.x() + p.centroid.z() * p.centroid.z() > 50 * 50) {
                continue;
            }
            sum += luminance(bake.radiosity[2 * i]) * p.area;
            area += p.area;
        }
        return sum / area;
    };
    EXPECT_GT(floor_under_sphere(with), 1.2 * floor_under_sphere(without));

    // In the pictures: the floor under the sphere.
    const Image on = render_whitted(scene, with, WhittedOptions{});
    const Image off = render_whitted(scene, without, WhittedOptions{});
    const Image reference = reference_render(scene, 512);
    const auto a = masked_mean(on, mask), b = masked_mean(off, mask),
               r = masked_mean(reference, mask);
    const double lum_on = 0.2126 * a[0] + 0.7152 * a[1] + 0.0722 * a[2];
    const double lum_off = 0.2126 * b[0] + 0.7152 * b[1] + 0.0722 * b[2];
    const double lum_ref = 0.2126 * r[0] + 0.7152 * r[1] + 0.0722 * r[2];
    // Values, not only an ordering: under the sphere the floor is lit only through the glass,
    // so without specular paths it is black (measured 1e-4 of the reference), and with them it
    // has the path tracer's luminance within 15% (measured 2.98 against 3.30, 10% low).
    EXPECT_LT(lum_off, 0.01 * lum_ref);
    EXPECT_NEAR(lum_on, lum_ref, 0.15 * lum_ref);
    EXPECT_LT(masked_relmse(on, reference, mask), masked_relmse(off, reference, mask));
    RecordProperty("glass_luminance_on", std::to_string(lum_on));
    RecordProperty("glass_luminance_off", std::to_string(lum_off));
    RecordProperty("glass_luminance_reference", std::to_string(lum_ref));
    std::printf(
        "floor under the sphere: luminance with specular paths %.4f, without %.4f, path tracer "
        "%.4f\n",
        lum_on, lum_off, lum_ref);
}

TEST(WhittedSpecular, MirrorAndGlassBoxMatchesTheReference) {
    // data/reference/cornell-mirror-glass-128.exr: 4096-spp path tracing (README there).
    mesh::LoadOptions load;
    load.width = load.height = 128;
    const mesh::Scene scene = mesh::load_scene(k_data / "scenes/cornell-mirror-glass.json", load);
    const Image reference = read_exr(k_data / "reference/cornell-mirror-glass-128.exr");
    const radiosity::Bake bake = radiosity::run_bake(scene, radiosity::BakeOptions{});
    const ImageMetrics m = compare_images(render_whitted(scene, bake, WhittedOptions{}), reference);
    EXPECT_LE(m.relmse, 0.05);
    for (int c = 0; c < 3; ++c) EXPECT_LE(std::fabs(m.mean_relative_difference[c]), 0.03) << c;
    std::printf("mirror and glass box: relMSE %.4f, SSIM %.3f\n", m.relmse, m.ssim);
}

}  // namespace
}  // namespace radbake::whitted
