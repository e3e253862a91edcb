// Textures in the renderers (whitted/scene_geometry.cpp, path_tracer.cpp, ray_differential.cpp):
// a textured emitter's power is the integral of its texture (against a brute-force quadrature),
// light sampling in proportion to that power stays unbiased (irradiance against quadrature), an
// orthographic view of a textured emitter shows the texels where the UV convention puts them, and
// ray differentials give the footprint of a pinhole pixel on a plane.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "mesh/scene.h"
#include "mesh/texture.h"
#include "sanitized.h"
#include "scene_fixtures.h"
#include "whitted/camera.h"
#include "whitted/path_tracer.h"
#include "whitted/ray_differential.h"
#include "whitted/scene_geometry.h"

namespace radbake::whitted {
namespace {

// 4 x 2 texels (top row first), linear values chosen so that no two quarters agree.
std::shared_ptr<const mesh::Texture> emission_texture() {
    Image image(4, 2);
    const float values[2][4] = {{1, 2, 3, 4}, {8, 6, 0.5f, 0}};
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 4; ++x) {
            image.at(x, y) = Rgb(values[y][x], 0.5f * values[y][x], 1.0f);
        }
    }
    return std::make_shared<const mesh::Texture>(image);
}

// A 2 x 1 quad in z = 0 facing +z (corners (0,0) (2,0) (2,1) (0,1), u = x / 2, v = y) whose
// material emits the texture times `scale`.
mesh::Scene textured_emitter_scene(mesh::TextureFilter filter = mesh::TextureFilter::bilinear) {
    mesh::Scene scene;
    mesh::Material m;
    m.name = "glow";
    m.emission_map.texture = emission_texture();
    m.emission_map.scale = Rgb(2, 2, 2);
    m.emission_map.filter = filter;
    EXPECT_EQ(mesh::settle_texture_maps(m), "");
    scene.materials.push_back(m);
    mesh::TriangleMesh quad;
    quad.name = "quad";
    test::add_quad(quad, Point3(0, 0, 0), Point3(2, 0, 0), Point3(2, 1, 0), Point3(0, 1, 0), 0);
    quad.uvs = {{Vec2(0, 0), Vec2(1, 0), Vec2(1, 1)}, {Vec2(0, 0), Vec2(1, 1), Vec2(0, 1)}};
    scene.meshes.push_back(quad);
    return scene;
}

// Midpoint quadrature of f(x, y) (the quad's point) over the part of the 2 x 1 quad where
// `inside` holds, n x n cells per unit.
template <class F, class Inside>
Eigen::Array3d quadrature(const F& f, const Inside& inside, int n = 800) {
    Eigen::Array3d sum = Eigen::Array3d::Zero();
    const double cell = 1.0 / n;
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < 2 * n; ++i) {
            const double x = (i + 0.5) * cell, y = (j + 0.5) * cell;
            if (inside(x, y)) sum += f(x, y) * cell * cell;
        }
    }
    return sum;
}

TEST(TextureRender, TexturedEmitterPowerIsTheTextureIntegral) {
    const mesh::Scene scene = textured_emitter_scene();
    const SceneGeometry geometry(scene);
    ASSERT_EQ(geometry.emitters().size(), 2u);
    const mesh::TextureMap& map = scene.materials[0].emission_map;
    auto radiance = [&](double x, double y) {
        mesh::UvFootprint f;
        f.uv = Vec2(static_cast<float>(x / 2), static_cast<float>(y));
        return map.value(f).cast<double>().eval();
    };
    // The full quad: over whole periods the bilinear reconstruction (repeat) integrates to the
    // texel mean, so the power integral is area * scale * mean = 2 * 2 * mean.
    const Eigen::Array3d mean = emission_texture()->mean().cast<double>();
    Eigen::Array3d total = Eigen::Array3d::Zero();
    for (const Emitter& e : geometry.emitters()) total += e.area * e.radiance.cast<double>();
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(total[c], 4.0 * mean[c], 1e-3 * 4.0 * mean[c]);
    // Each triangle's own integral (lower right: y < x / 2) against brute-force quadrature.
    const Eigen::Array3d lower = quadrature(radiance, [](double x, double y) { return y < x / 2; });
    const Eigen::Array3d upper =
        quadrature(radiance, [](double x, double y) { return y >= x / 2; });
    const Emitter& e0 = geometry.emitters()[0];
    const Emitter& e1 = geometry.emitters()[1];
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(e0.area * e0.radiance[c], lower[c], 2e-3 * lower[c]) << c;
        EXPECT_NEAR(e1.area * e1.radiance[c], upper[c], 2e-3 * upper[c]) << c;
    }
    // Selection in proportion to power: the triangles differ, so by-area selection would fail.
    const double p0 = luminance(lower.cast<float>()) /
                      (luminance(lower.cast<float>()) + luminance(upper.cast<float>()));
    EXPECT_NEAR(geometry.selection_probability(0), p0, 2e-3);
    EXPECT_GT(std::fabs(p0 - 0.5), 0.05);
}

TEST(TextureRender, LightSamplingOfATexturedEmitterIsUnbiased) {
    RADBAKE_SKIP_WHEN_SANITIZED();
    const mesh::Scene scene = textured_emitter_scene();
    const SceneGeometry geometry(scene);
    const mesh::TextureMap& map = scene.materials[0].emission_map;
    const Point3 x(0.6f, 0.3f, 0.8f);  // in front of the quad, facing it (normal -z)
    // Irradiance at x from the quad: E = int L_e(y) cos_x cos_y / r^2 dA.
    auto integrand = [&](double px, double py) {
        mesh::UvFootprint f;
        f.uv = Vec2(static_cast<float>(px / 2), static_cast<float>(py));
        const Eigen::Vector3d d = Eigen::Vector3d(px, py, 0) - x.cast<double>();
        const double r2 = d.squaredNorm();
        const double cos_x = -d.z() / std::sqrt(r2), cos_y = cos_x;
        return (map.value(f).cast<double>() * (cos_x * cos_y / r2)).eval();
    };
    const Eigen::Array3d reference = quadrature(integrand, [](double, double) { return true; });
    Eigen::Array3d estimate = Eigen::Array3d::Zero();
    constexpr int k_n = 256;
    for (int j = 0; j < k_n; ++j) {
        for (int i = 0; i < k_n; ++i) {
            const Vec2 u((i + 0.5f) / k_n, (j + 0.5f) / k_n);
            const auto ls = geometry.sample_light(x, u);
            if (!ls) continue;
            const double cos_x = -ls->direction.z();
            estimate += ls->radiance.cast<double>() * (cos_x / ls->pdf);
        }
    }
    estimate /= double(k_n) * k_n;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(estimate[c], reference[c], 5e-3 * reference[c]) << c;
}

TEST(TextureRender, OrthographicViewShowsTexelsWhereTheUvConventionPutsThem) {
    mesh::Scene scene = textured_emitter_scene(mesh::TextureFilter::nearest);
    // Looking at the quad's front (-z direction) from +z: right = forward x up = -z x y = +x.
    scene.camera.type = mesh::CameraType::orthographic;
    scene.camera.position = Point3(1, 0.5f, 5);
    scene.camera.look_at = Point3(1, 0.5f, 0);
    scene.camera.view_height = 1.0f;
    scene.camera.width = 8;
    scene.camera.height = 4;
    RenderOptions options;
    options.samples_per_pixel = 1;
    options.max_depth = 0;
    const Image image = path_trace(scene, options);
    // Pixel (x, y) (row 0 on top) sees texel (x / 2, y / 2): texture row 0 is the quad's top.
    const auto texture = emission_texture();
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 8; ++x) {
            const Rgb expected = 2.0f * texture->level(0).at(x / 2, y / 2);
            EXPECT_LT((image.at(x, y) - expected).abs().maxCoeff(), 1e-5f)
                << "pixel " << x << ", " << y;
        }
    }
}

TEST(TextureRender, CameraDifferentialsGiveThePixelFootprintOnAPlane) {
    mesh::Camera record;
    record.position = Point3(0, 0, 0);
    record.look_at = Point3(0, 0, 1);
    record.fov_y_degrees = 90.0f;
    record.width = 100;
    record.height = 100;
    const Camera camera(record);
    // The plane z = 10 facing the camera: a pixel spans 2 tan(45 deg) * 10 / 100 = 0.2 units.
    const float px = 50.0f, py = 50.0f;
    const radiosity::Ray ray = camera.generate_ray(px, py);
    const RayDifferential d = camera_differential(camera, px, py, Vec2(0.5f, 0.5f));
    const float t = 10.0f / ray.direction.z();
    const Point3 p = ray.origin + t * ray.direction;
    const auto points = offset_points(d, p, Vec3(0, 0, -1));
    ASSERT_TRUE(points);
    // right = forward x up = z x y = -x; down on the film is -y.
    EXPECT_NEAR((points->x - p).x(), -0.2f, 1e-4f);
    EXPECT_NEAR((points->x - p).y(), 0.0f, 1e-4f);
    EXPECT_NEAR((points->y - p).y(), -0.2f, 1e-4f);
    // A flat mirror keeps the footprint's growth: after reflecting at z = 10 back toward the
    // camera plane z = 0, the offset points are two pixels' width apart (20 units of travel).
    const RayDifferential r = reflect_differential(d, p, Vec3(0, 0, -1));
    ASSERT_TRUE(r.valid);
    const auto back = offset_points(r, Point3(0, 0, 0), Vec3(0, 0, 1));
    ASSERT_TRUE(back);
    EXPECT_NEAR(std::fabs(back->x.x()), 0.4f, 1e-3f);
}

}  // namespace
}  // namespace radbake::whitted
