#include "whitted/path_tracer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "sanitized.h"
#include "scratch.h"
#include "tests/whitted/scene_fixtures.h"

namespace radbake::whitted {
namespace {

mesh::Material diffuse(Rgb rho, Rgb le = Rgb::Zero()) {
    mesh::Material m;
    m.reflectance = rho;
    m.emission = le;
    return m;
}

// A large diffuse floor (z = 0, front +z, reflectance rho) and a camera looking at the point
// (0, 0, 0) from the side through a very narrow field of view, so the pixels see about one point.
mesh::Scene floor_scene(float rho) {
    mesh::Scene scene;
    scene.materials = {diffuse(Rgb::Constant(rho))};
    mesh::TriangleMesh floor;
    test::add_quad(floor, Point3(-1000, -1000, 0), Point3(1000, -1000, 0), Point3(1000, 1000, 0),
                   Point3(-1000, 1000, 0), 0);
    scene.meshes.push_back(floor);
    scene.camera.position = Point3(30, 0, 20);
    scene.camera.look_at = Point3(0, 0, 0);
    scene.camera.up = Vec3(0, 0, 1);
    scene.camera.fov_y_degrees = 0.05f;
    scene.camera.width = 4;
    scene.camera.height = 4;
    return scene;
}

Eigen::Array3d image_mean(const Image& image) {
    Eigen::Array3d sum = Eigen::Array3d::Zero();
    for (const Rgb& p : image.pixels) sum += p.cast<double>();
    return sum / static_cast<double>(image.pixels.size());
}

TEST(PathTracer, FurnaceGivesEmissionOverOneMinusRho) {
    RADBAKE_SKIP_WHEN_SANITIZED();
    // Closed enclosure, rho = 0.5 and L_e = 1 everywhere: L = L_e / (1 - rho) = 2 at every pixel
    // (design.md, "Furnace").
    // 64 pixels in two tiles; at 16384 spp a pixel's standard error is about 0.003.
    const mesh::Scene scene = test::furnace(0.5f, 1.0f, 32, 2);
    RenderOptions options;
    options.samples_per_pixel = 16384;
    const Image image = path_trace(scene, options);
    for (const Rgb& p : image.pixels) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], 2.0f, 0.02f);
    }
    EXPECT_NEAR(image_mean(image)[0], 2.0, 0.005);
}

TEST(PathTracer, DirectLightFromASphereMatchesTheClosedForm) {
    // A sphere light of radius r whose centre is at distance d above a floor point gives it
    // irradiance E = pi L_e (r / d)^2, so the floor's radiance is rho L_e (r / d)^2.
    mesh::Scene scene = floor_scene(0.6f);
    scene.materials.push_back(diffuse(Rgb::Constant(0.0f), Rgb(10.0f, 5.0f, 2.0f)));
    scene.spheres.push_back(mesh::Sphere{"lamp", Point3(0, 0, 8), 2.0f, 1});
    RenderOptions options;
    options.samples_per_pixel = 4096;
    options.max_depth = 1;
    const Eigen::Array3d mean = image_mean(path_trace(scene, options));
    const double k = 0.6 * (2.0 / 8.0) * (2.0 / 8.0);
    EXPECT_NEAR(mean[0] / (10.0 * k), 1.0, 0.01);
    EXPECT_NEAR(mean[1] / (5.0 * k), 1.0, 0.01);
    EXPECT_NEAR(mean[2] / (2.0 * k), 1.0, 0.01);
}

// Irradiance at the origin (normal +z) from a polygon of radiance L: E = (L / 2) sum over edges
// of the angle they subtend times n . (unit normal of the edge's plane through the origin)
// (Lambert 1760; Arvo 1995, "Applications of irradiance tensors").
double polygon_irradiance(const std::vector<Eigen::Vector3d>& polygon, double radiance) {
    double sum = 0.0;
    for (std::size_t i = 0; i < polygon.size(); ++i) {
        const Eigen::Vector3d a = polygon[i].normalized();
        const Eigen::Vector3d b = polygon[(i + 1) % polygon.size()].normalized();
        const double angle = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
        sum += angle * a.cross(b).normalized().z();
    }
    return 0.5 * radiance * std::fabs(sum);
}

TEST(PathTracer, DirectLightFromAQuadMatchesLambertsFormula) {
    mesh::Scene scene = floor_scene(0.5f);
    scene.materials.push_back(diffuse(Rgb::Constant(0.3f), Rgb::Constant(7.0f)));
    // A tilted planar quad (z = 6 + 0.2 x + 0.1 y) above the origin, front side facing down.
    const std::vector<Eigen::Vector3d> quad{{-2, -1, 5.5}, {-1, 3, 6.1}, {3, 2, 6.8}, {2, -2, 6.2}};
    mesh::TriangleMesh lamp;
    test::add_quad(lamp, quad[0].cast<float>(), quad[1].cast<float>(), quad[2].cast<float>(),
                   quad[3].cast<float>(), 1);
    ASSERT_LT(((quad[1] - quad[0]).cross(quad[2] - quad[0])).z(), 0.0) << "faces down";
    scene.meshes.push_back(lamp);
    RenderOptions options;
    options.samples_per_pixel = 4096;
    options.max_depth = 1;
    const Eigen::Array3d mean = image_mean(path_trace(scene, options));
    const double expected = 0.5 / M_PI * polygon_irradiance(quad, 7.0);
    EXPECT_NEAR(mean[0] / expected, 1.0, 0.01);
}

TEST(PathTracer, MaxDepthZeroShowsOnlyEmitters) {
    const mesh::Scene scene = test::cornell_box(32, 32);
    RenderOptions options;
    options.samples_per_pixel = 4;
    options.max_depth = 0;
    const Image image = path_trace(scene, options);
    // Without bounces a camera path sees emission only: each of a pixel's 4 paths (box filter:
    // their mean) carries the lamp's L_e or exactly 0, so every pixel is k/4 L_e, k in 0..4, the
    // same k in every channel.
    const Rgb le(18.387f, 13.9873f, 6.75357f);
    int inside = 0, edge = 0, dark = 0;
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        const Rgb& p = image.pixels[i];
        const float k = std::round(p[0] / le[0] * 4.0f);
        ASSERT_GE(k, 0.0f);
        ASSERT_LE(k, 4.0f);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(p[c], k / 4.0f * le[c], 1e-5f * le[c]) << "pixel " << i << " channel " << c;
        }
        (k == 4.0f ? inside : k == 0.0f ? dark : edge) += 1;
        if (k == 0.0f) {
            EXPECT_EQ(p.maxCoeff(), 0.0f) << "pixel " << i;
        }
    }
    // The lamp (130 x 105 mm, 0.1 mm below the ceiling) is seen nearly edge-on from the camera
    // 275 mm below it: a thin band near the top of the image, some pixels wholly on it.
    EXPECT_GT(inside, 0);
    EXPECT_GT(dark, 32 * 32 * 9 / 10);
    for (int y = 16; y < 32; ++y) {
        for (int x = 0; x < 32; ++x) {
            EXPECT_EQ(image.pixels[static_cast<std::size_t>(y * 32 + x)].maxCoeff(), 0.0f)
                << "lower half, pixel " << x << ", " << y;
        }
    }
    RecordProperty("lamp_pixels",
                   std::to_string(inside) + " inside, " + std::to_string(edge) + " on its edge");
}

std::string file_bytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(PathTracer, OneAndTwoThreadsGiveIdenticalExrBytes) {
    const mesh::Scene scene = test::cornell_box(40, 24);  // partial tiles on both axes
    const SceneGeometry geometry(scene);
    const std::filesystem::path dir = radbake_test::scratch_dir() / "threads";
    std::filesystem::create_directories(dir);
    for (SamplerKind kind : {SamplerKind::sobol, SamplerKind::independent}) {
        RenderOptions options;
        options.samples_per_pixel = 40;  // does not divide into the 64 passes evenly
        options.seed = 7;
        options.sampler = kind;
        Image one, two;
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
            one = path_trace_with_stats(geometry, options).image;
        }
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
            two = path_trace_with_stats(geometry, options).image;
        }
        write_exr(one, dir / "one.exr");
        write_exr(two, dir / "two.exr");
        EXPECT_EQ(file_bytes(dir / "one.exr"), file_bytes(dir / "two.exr"));
        EXPECT_FALSE(file_bytes(dir / "one.exr").empty());
        // A different seed is a different image.
        options.seed = 8;
        const Image other = path_trace_with_stats(geometry, options).image;
        EXPECT_NE(other.pixels[100][0], one.pixels[100][0]);
    }
}

// The wave's batch draws (scrambled_sobol_2d_grid) and its diffuse lanes must change no bit:
// the same image as each path drawing its own numbers and shading in scatter. A mirror and a
// glass sphere add bounces that scatter takes on beside the lanes, and a sky makes every
// bounce a scalar one with a third pair to draw.
TEST(PathTracer, BatchedWavesGiveTheSameBytesAsOnePathAtATime) {
    mesh::Scene scene = test::cornell_box(40, 24);
    mesh::Material mirror, glass;
    mirror.type = mesh::MaterialType::mirror;
    mirror.reflectance = Rgb(0.9f, 0.9f, 0.9f);
    glass.type = mesh::MaterialType::dielectric;
    glass.reflectance = Rgb(1.0f, 1.0f, 1.0f);
    glass.ior = 1.5f;
    scene.materials.push_back(mirror);
    scene.materials.push_back(glass);
    const auto material_count = static_cast<std::uint32_t>(scene.materials.size());
    scene.spheres.push_back({"mirror", Point3(150, 100, 200), 80, material_count - 2});
    scene.spheres.push_back({"glass", Point3(400, 100, 150), 80, material_count - 1});
    for (const bool with_sky : {false, true}) {
        if (with_sky) {
            scene.sky.kind = mesh::Sky::Kind::constant;
            scene.sky.radiance = Rgb(0.5f, 0.6f, 0.8f);
        }
        const SceneGeometry geometry(scene);
        for (SamplerKind kind : {SamplerKind::sobol, SamplerKind::independent}) {
            RenderOptions options;
            options.samples_per_pixel = 24;  // waves of 4 samples; roulette ends paths early
            options.seed = 5;
            options.sampler = kind;
            const Image batched = path_trace_with_stats(geometry, options).image;
            options.batch_waves = false;
            const Image alone = path_trace_with_stats(geometry, options).image;
            ASSERT_EQ(batched.pixels.size(), alone.pixels.size());
            EXPECT_EQ(0, std::memcmp(batched.pixels.data(), alone.pixels.data(),
                                     batched.pixels.size() * sizeof(Rgb)))
                << "sky " << with_sky << ", sampler " << int(kind);
            double sum = 0.0;
            for (const Rgb& p : batched.pixels) sum += p.sum();
            EXPECT_GT(sum, 0.0);
        }
    }
}

TEST(PathTracer, EveryPixelFilterAndCameraGivesTheSameBytesForAnyThreadCount) {
    // Filters splat across tile edges; the tiles must still add up in one order.
    mesh::Scene scene = test::cornell_box(40, 24);
    for (const mesh::CameraType type :
         {mesh::CameraType::pinhole, mesh::CameraType::thin_lens, mesh::CameraType::orthographic}) {
        scene.camera.type = type;
        scene.camera.aperture_radius = 20.0f;
        scene.camera.focus_distance = 1000.0f;
        scene.camera.view_height = 560.0f;
        scene.camera.position =
            type == mesh::CameraType::orthographic ? Point3(278, 273, -1) : Point3(278, 273, -800);
        const SceneGeometry geometry(scene);
        for (PixelFilterKind filter : {PixelFilterKind::box, PixelFilterKind::tent,
                                       PixelFilterKind::gaussian, PixelFilterKind::mitchell}) {
            RenderOptions options;
            options.samples_per_pixel = 6;
            options.pixel_filter = filter;
            Image one, two;
            {
                tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
                one = path_trace_with_stats(geometry, options).image;
            }
            {
                tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
                two = path_trace_with_stats(geometry, options).image;
            }
            ASSERT_EQ(one.pixels.size(), two.pixels.size());
            EXPECT_EQ(0, std::memcmp(one.pixels.data(), two.pixels.data(),
                                     one.pixels.size() * sizeof(Rgb)))
                << "camera " << int(type) << ", filter " << int(filter);
        }
    }
}

TEST(PathTracer, AConstantImageStaysConstantUnderEveryFilter) {
    // Inside the furnace with no bounce every camera ray sees L_e = 1; a filter's weighted mean
    // of ones is one, at the image's borders too.
    const mesh::Scene scene = test::furnace(0.5f, 1.0f, 20, 18);
    for (PixelFilterKind filter : {PixelFilterKind::box, PixelFilterKind::tent,
                                   PixelFilterKind::gaussian, PixelFilterKind::mitchell}) {
        RenderOptions options;
        options.samples_per_pixel = 3;
        options.max_depth = 0;
        options.pixel_filter = filter;
        const Image image = path_trace(scene, options);
        for (const Rgb& p : image.pixels) {
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], 1.0f, 1e-6f) << int(filter);
        }
    }
}

TEST(PathTracer, WiderFiltersBlurAnEdge) {
    // A step from an emitter to nothing: the box keeps the step within one pixel's width, the
    // others spread it over their radius (Mitchell with a dark undershoot beside it).
    mesh::Scene scene;
    scene.materials = {diffuse(Rgb::Constant(0.5f), Rgb::Constant(1.0f))};
    mesh::TriangleMesh half;
    test::add_quad(half, Point3(0, -10, 5), Point3(0, 10, 5), Point3(10, 10, 5), Point3(10, -10, 5),
                   0);  // x >= 0, facing -z
    scene.meshes.push_back(half);
    scene.camera.type = mesh::CameraType::orthographic;
    scene.camera.position = Point3(0, 0, 0);
    scene.camera.look_at = Point3(0, 0, 1);
    scene.camera.view_height = 16.0f;  // one unit per pixel, the edge between columns 7 and 8
    scene.camera.width = scene.camera.height = 16;
    RenderOptions options;
    options.samples_per_pixel = 64;
    options.max_depth = 0;
    // right = forward x up = -x: x >= 0 is the image's left half, columns 0 to 7.
    auto row = [&](PixelFilterKind filter) {
        options.pixel_filter = filter;
        const Image image = path_trace(scene, options);
        std::vector<float> r;
        for (int x = 0; x < 16; ++x) r.push_back(image.at(x, 8)[0]);
        return r;
    };
    const std::vector<float> box = row(PixelFilterKind::box);
    EXPECT_EQ(box[7], 1.0f);
    EXPECT_EQ(box[8], 0.0f);
    const std::vector<float> tent = row(PixelFilterKind::tent);
    // The tent about pixel 7's centre has 7/8 of its area on the lit side of the edge 0.5 away.
    EXPECT_NEAR(tent[7], 7.0f / 8.0f, 0.01f);
    EXPECT_NEAR(tent[8], 1.0f / 8.0f, 0.01f);
    EXPECT_EQ(tent[6], 1.0f);
    EXPECT_EQ(tent[9], 0.0f);
    const std::vector<float> mitchell = row(PixelFilterKind::mitchell);
    EXPECT_LT(mitchell[9], 0.0f);  // ringing beside the edge
    EXPECT_GT(mitchell[6], 1.0f);
    EXPECT_EQ(mitchell[4], 1.0f);
    EXPECT_EQ(mitchell[11], 0.0f);
}

TEST(PathTracer, CountsRaysAndReportsProgress) {
    const mesh::Scene scene = test::cornell_box(16, 16);
    const SceneGeometry geometry(scene);
    RenderOptions options;
    options.samples_per_pixel = 8;
    std::uint64_t last = 0, calls = 0, total_seen = 0;
    bool ordered = true;
    const PathTraceResult r = path_trace_with_stats(
        geometry, options, [&](std::string_view phase, std::uint64_t done, std::uint64_t total) {
            EXPECT_EQ(phase, "path tracing");
            ordered = ordered && done >= last;
            last = done;
            total_seen = total;
            ++calls;
        });
    EXPECT_TRUE(ordered);
    EXPECT_EQ(last, 16u * 16u * 8u);
    EXPECT_EQ(total_seen, last);
    EXPECT_GE(calls, 2u);
    EXPECT_EQ(r.stats.samples, last);
    EXPECT_GE(r.stats.closest_rays, r.stats.samples);  // at least the camera rays
    EXPECT_GT(r.stats.shadow_rays, 0u);
}

TEST(PathTracer, BadOptionsAreInputErrors) {
    const mesh::Scene scene = test::cornell_box(8, 8);
    RenderOptions options;
    options.samples_per_pixel = 0;
    EXPECT_THROW(path_trace(scene, options), InputError);
    options.samples_per_pixel = 1;
    options.max_depth = -2;
    EXPECT_THROW(path_trace(scene, options), InputError);
    options.max_depth = k_unlimited_depth;
    options.width = -3;
    EXPECT_THROW(path_trace(scene, options), InputError);
}

TEST(PathTracer, SizeOverrideKeepsTheCamera) {
    const mesh::Scene scene = test::cornell_box(8, 8);
    RenderOptions options;
    options.samples_per_pixel = 1;
    options.width = 20;
    options.height = 10;
    const Image image = path_trace(scene, options);
    EXPECT_EQ(image.width, 20);
    EXPECT_EQ(image.height, 10);
}

}  // namespace
}  // namespace radbake::whitted
