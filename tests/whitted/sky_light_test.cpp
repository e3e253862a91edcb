// The sky as a light: the map's importance sampling against its density (chi-square, pbrt and
// Mitsuba style), the density's integral over each pixel, and a furnace-like scene where a
// diffuse sphere alone under a uniform sky must show rho L everywhere.
#include "whitted/sky_light.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "mesh/random.h"
#include "mesh/scene.h"
#include "tests/whitted/chi_square.h"
#include "whitted/path_tracer.h"

namespace radbake::whitted {
namespace {

constexpr int k_width = 16, k_height = 8;

/// A 16 x 8 map with uneven rows and columns and one bright "sun" pixel, turned by 45 degrees
/// (two pixel widths, so pixel edges stay on the test's bins).
mesh::Sky uneven_sky() {
    mesh::Sky sky;
    sky.kind = mesh::Sky::Kind::map;
    sky.map = Image(k_width, k_height);
    for (int y = 0; y < k_height; ++y) {
        for (int x = 0; x < k_width; ++x) {
            sky.map.at(x, y) =
                Rgb(1.0f + x % 3, 0.5f + y, 2.0f) * (x == 5 && y == 2 ? 50.0f : 1.0f);
        }
    }
    sky.map.at(9, 6) = Rgb::Zero();  // a black pixel must get no samples
    sky.rotate_y_degrees = 45.0f;
    sky.scale = 3.0f;
    return sky;
}

/// World direction of texture coordinates (u, v) measured from the world's -z axis, written
/// out independently of the code under test: theta = pi v, phi = 2 pi u.
Vec3 world_direction(double u, double v) {
    const double theta = M_PI * v, phi = 2 * M_PI * u;
    return Vec3(float(std::sin(phi) * std::sin(theta)), float(std::cos(theta)),
                float(-std::cos(phi) * std::sin(theta)));
}

TEST(SkyLight, MapSamplesFollowTheirDensity) {
    const mesh::Sky sky = uneven_sky();
    const SkyLight light(sky);
    ASSERT_TRUE(light.can_sample());
    // Bins: 2 x 2 per pixel in world (u, v); the 45-degree turn shifts u by exactly 2 pixels.
    constexpr int ub = 2 * k_width, vb = 2 * k_height, n = 400000;
    std::vector<double> observed(ub * vb, 0.0), expected(ub * vb, 0.0), wrong(ub * vb, 0.0);
    Rng rng(31);
    int disagree = 0;
    for (int i = 0; i < n; ++i) {
        const Vec2 u(rng.uniform(), rng.uniform());
        const auto s = light.sample(u);
        ASSERT_TRUE(s.has_value());
        ASSERT_NEAR(s->direction.norm(), 1.0f, 1e-5f);
        // Samples within rounding of a pixel edge may be looked up in the neighbour.
        if (std::fabs(s->pdf - light.pdf(s->direction)) > 1e-4f * s->pdf ||
            !(s->radiance == light.radiance(s->direction)).all()) {
            ++disagree;
        }
        const Vec3& d = s->direction;
        double uw = std::atan2(double(d.x()), -double(d.z())) / (2 * M_PI);
        if (uw < 0) uw += 1;
        const double v = std::acos(std::clamp(double(d.y()), -1.0, 1.0)) / M_PI;
        const int bu = std::clamp(int(uw * ub), 0, ub - 1), bv = std::clamp(int(v * vb), 0, vb - 1);
        observed[bv * ub + bu] += 1;
    }
    // Expected counts: n times the integral of pdf over the bin, d omega = 2 pi^2 sin(theta)
    // du dv, midpoint rule on a 4 x 4 sub-grid.
    constexpr int sub = 4;
    for (int bv = 0; bv < vb; ++bv) {
        for (int bu = 0; bu < ub; ++bu) {
            double integral = 0;
            for (int j = 0; j < sub; ++j) {
                for (int i = 0; i < sub; ++i) {
                    const double u = (bu + (i + 0.5) / sub) / ub, v = (bv + (j + 0.5) / sub) / vb;
                    integral += light.pdf(world_direction(u, v)) * 2 * M_PI * M_PI *
                                std::sin(M_PI * v) / (double(ub) * vb * sub * sub);
                }
            }
            expected[bv * ub + bu] = n * integral;
        }
    }
    // Each pixel's probability is its luminance x solid angle (sin theta at the row's centre is
    // proportional to it) over the map's total, computed here from the pixels alone.
    double total = 0;
    for (int y = 0; y < k_height; ++y) {
        for (int x = 0; x < k_width; ++x) {
            total += luminance(sky.map.at(x, y)) * std::sin(M_PI * (y + 0.5) / k_height);
        }
    }
    double lum_total = 0;
    for (const Rgb& p : sky.map.pixels) lum_total += luminance(p);
    for (int y = 0; y < k_height; ++y) {
        for (int x = 0; x < k_width; ++x) {
            const double p = luminance(sky.map.at(x, y)) * std::sin(M_PI * (y + 0.5) / k_height);
            // R_y(45) turns -z towards -x, against growing u: local column x is world column
            // x - 2.
            const int bu = 2 * ((x + k_width - 2) % k_width), bv = 2 * y;
            const double got = expected[bv * ub + bu] + expected[bv * ub + bu + 1] +
                               expected[(bv + 1) * ub + bu] + expected[(bv + 1) * ub + bu + 1];
            EXPECT_NEAR(got / n, p / total, 1e-4 * p / total + 1e-9) << x << ", " << y;
            for (int k : {0, 1, ub, ub + 1}) {
                wrong[bv * ub + bu + k] = n * luminance(sky.map.at(x, y)) / lum_total / 4;
            }
        }
    }
    std::printf("%d of %d samples disagree\n", disagree, n);
    EXPECT_LE(disagree, n / 10000) << "samples whose pdf or radiance differ from a lookup";
    const auto r = test::chi_square(observed, expected);
    std::printf("chi-square p = %.3g (dof %d); without sin(theta) p = %.3g\n", r.p_value,
                r.degrees_of_freedom, test::chi_square(observed, wrong).p_value);
    EXPECT_GT(r.p_value, 0.01) << "chi2 " << r.statistic << " dof " << r.degrees_of_freedom;
    EXPECT_EQ(r.impossible, 0.0);
    // The test can tell: a table without the sin(theta) factor is rejected.
    const auto w = test::chi_square(observed, wrong);
    EXPECT_LT(w.p_value, 1e-6) << "chi2 " << w.statistic;
}

TEST(SkyLight, BlackOrAbsentSkiesAreNotSampled) {
    mesh::Sky none;
    EXPECT_FALSE(SkyLight(none).can_sample());
    mesh::Sky black;
    black.kind = mesh::Sky::Kind::map;
    black.map = Image(4, 2);
    const SkyLight light(black);
    EXPECT_FALSE(light.can_sample());
    EXPECT_FALSE(light.sample(Vec2(0.3f, 0.6f)).has_value());
    EXPECT_EQ(light.pdf(Vec3(0, 0, 1)), 0.0f);
    mesh::Sky constant;
    constant.kind = mesh::Sky::Kind::constant;
    constant.radiance = Rgb(1, 1, 1);
    EXPECT_FLOAT_EQ(SkyLight(constant).pdf(Vec3(1, 0, 0)), 1.0f / (4.0f * k_pi));
}

/// A diffuse unit sphere of reflectance rho at the origin, alone under `sky`, filling a 16 x 16
/// image from (0, 0, 3).
mesh::Scene lone_sphere(const Rgb& rho, const mesh::Sky& sky) {
    mesh::Scene scene;
    scene.source = "lone sphere (in code)";
    mesh::Material m;
    m.name = "white";
    m.reflectance = rho;
    scene.materials.push_back(m);
    scene.spheres.push_back(mesh::Sphere{"sphere", Point3::Zero(), 1.0f, 0});
    scene.camera.position = Point3(0.3f, 0.4f, 3);
    scene.camera.look_at = Point3(0, 0, 0);
    // Half the diagonal of a 20-degree square view is 14.1 degrees; the sphere subtends 19.5.
    scene.camera.fov_y_degrees = 20.0f;
    scene.camera.width = scene.camera.height = 16;
    scene.sky = sky;
    return scene;
}

/// Every pixel and the image mean against rho L. Each path's estimate lies in [0, 1.5 rho L]:
/// the BSDF-sampled ray leaves the convex sphere and brings at most rho L (MIS weight <= 1);
/// the sky sample brings (rho / pi) cos L p_l / (p_l^2 + p_b^2) <= (rho / pi) cos L / (2 p_b)
/// = rho L / 2 with p_b = cos / pi. Independent samples, so Hoeffding's bound: the mean of N
/// is within 1.5 rho L sqrt(ln(2 / delta) / 2N) of rho L with probability 1 - delta.
void expect_furnace(const mesh::Scene& scene, const Rgb& expected) {
    RenderOptions options;
    options.samples_per_pixel = 1024;
    options.sampler = SamplerKind::independent;
    options.seed = 7;
    const Image image = path_trace(scene, options);
    const double pixels = double(image.pixels.size());
    const double per_pixel = 1.5 * std::sqrt(std::log(2.0 / (1e-9 / pixels)) / (2.0 * 1024));
    const double overall = 1.5 * std::sqrt(std::log(2.0 / 1e-9) / (2.0 * 1024 * pixels));
    Eigen::Array3d mean = Eigen::Array3d::Zero();
    for (const Rgb& p : image.pixels) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], expected[c], per_pixel * expected[c]);
        mean += p.cast<double>() / pixels;
    }
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(mean[c], expected[c], overall * expected[c]) << "channel " << c;
    }
}

TEST(SkyLight, ADiffuseSphereUnderAConstantSkyReflectsRhoL) {
    mesh::Sky sky;
    sky.kind = mesh::Sky::Kind::constant;
    sky.radiance = Rgb(1.0f, 2.0f, 4.0f);
    sky.scale = 1.5f;
    const Rgb rho(0.8f, 0.5f, 0.25f);
    expect_furnace(lone_sphere(rho, sky), rho * Rgb(1.5f, 3.0f, 6.0f));
}

TEST(SkyLight, ADiffuseSphereUnderAUniformMapReflectsRhoL) {
    mesh::Sky sky;
    sky.kind = mesh::Sky::Kind::map;
    sky.map = Image(32, 16);
    for (Rgb& p : sky.map.pixels) p = Rgb(2.0f, 1.0f, 0.5f);
    sky.rotate_y_degrees = 33.0f;
    const Rgb rho(0.6f, 0.9f, 0.3f);
    expect_furnace(lone_sphere(rho, sky), rho * Rgb(2.0f, 1.0f, 0.5f));
}

}  // namespace
}  // namespace radbake::whitted
