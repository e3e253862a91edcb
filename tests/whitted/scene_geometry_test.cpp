#include "whitted/scene_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mesh/random.h"
#include "tests/whitted/chi_square.h"
#include "tests/whitted/scene_fixtures.h"

namespace radbake::whitted {
namespace {

Vec2 next_pair(Rng& rng) {
    const float a = rng.uniform();
    return Vec2(a, rng.uniform());
}

mesh::Material emitter_material(Rgb le) {
    mesh::Material m;
    m.reflectance = Rgb::Constant(0.5f);
    m.emission = le;
    return m;
}

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom and Strackee 1983).
double triangle_solid_angle(Eigen::Vector3d a, Eigen::Vector3d b, Eigen::Vector3d c) {
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = std::fabs(a.dot(b.cross(c)));
    const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    double omega = 2.0 * std::atan2(numerator, denominator);
    if (omega < 0) omega += 2.0 * M_PI;
    return omega;
}

TEST(SceneGeometry, CornellBoxHitsCarryMaterialSideAndEmitter) {
    const mesh::Scene scene = test::cornell_box();
    const SceneGeometry g(scene);
    ASSERT_EQ(g.emitters().size(), 2u);  // the lamp quad's two triangles
    EXPECT_NEAR(g.emitters()[0].area + g.emitters()[1].area, 130.0f * 105.0f, 1e-2f);
    EXPECT_FLOAT_EQ(g.selection_probability(0), 0.5f);

    const auto up = g.intersect(radiosity::Ray{Point3(278, 400, 280), Vec3(0, 1, 0)});
    ASSERT_TRUE(up.has_value());
    EXPECT_EQ(up->material, test::k_lamp);
    EXPECT_TRUE(up->front);  // the lamp faces down
    EXPECT_NE(up->emitter, k_not_emitter);
    EXPECT_NEAR(up->position.y(), 548.7f, 1e-3f);
    EXPECT_NEAR(up->normal.y(), -1.0f, 1e-6f);

    const auto left = g.intersect(radiosity::Ray{Point3(278, 400, 280), Vec3(1, 0, 0)});
    ASSERT_TRUE(left.has_value());
    EXPECT_EQ(left->material, test::k_red);
    EXPECT_TRUE(left->front);
    EXPECT_EQ(left->emitter, k_not_emitter);

    // The floor seen from below is its back side.
    const auto below = g.intersect(radiosity::Ray{Point3(278, -10, 280), Vec3(0, 1, 0)});
    ASSERT_TRUE(below.has_value());
    EXPECT_FALSE(below->front);
    EXPECT_EQ(below->material, test::k_white);
}

TEST(SceneGeometry, LightsAreChosenInProportionToPower) {
    // Two triangles: area 2 with luminance 1, area 0.5 with luminance 2 -> probabilities 2/3, 1/3.
    mesh::Scene scene;
    scene.materials = {emitter_material(Rgb::Constant(1.0f)),
                       emitter_material(Rgb::Constant(2.0f))};
    mesh::TriangleMesh m;
    m.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}};
    m.triangles = {{0, 1, 2}, {3, 4, 5}};
    m.face_material = {0, 1};
    scene.meshes.push_back(m);
    const SceneGeometry g(scene);
    ASSERT_EQ(g.emitters().size(), 2u);
    EXPECT_NEAR(g.selection_probability(0), 2.0f / 3.0f, 1e-6f);
    EXPECT_NEAR(g.selection_probability(1), 1.0f / 3.0f, 1e-6f);
    Rng rng(21);
    int first = 0;
    constexpr int n = 30000;
    for (int i = 0; i < n; ++i) {
        const auto ls = g.sample_light(Point3(1, 1, 3), rng.uniform(), next_pair(rng));
        ASSERT_TRUE(ls.has_value());
        if (ls->emitter == 0) ++first;
    }
    // Binomial: standard deviation sqrt(n p q) ~ 82; 5 sigma.
    EXPECT_NEAR(first, n * 2.0 / 3.0, 5 * std::sqrt(n * 2.0 / 9.0));
    // The one-pair form picks with u.x() and reuses it, stretched, on the chosen light: the
    // choice frequencies and the point distribution (uniform in area) stay right.
    first = 0;
    double mean_x_on_first = 0.0;
    for (int i = 0; i < n; ++i) {
        const auto ls = g.sample_light(Point3(1, 1, 3), next_pair(rng));
        ASSERT_TRUE(ls.has_value());
        if (ls->emitter == 0) {
            ++first;
            mean_x_on_first += ls->position.x();
        }
    }
    EXPECT_NEAR(first, n * 2.0 / 3.0, 5 * std::sqrt(n * 2.0 / 9.0));
    // The centroid of triangle (0,0), (2,0), (0,2) has x = 2/3; x has variance 2/9 there.
    EXPECT_NEAR(mean_x_on_first / first, 2.0 / 3.0, 5 * std::sqrt(2.0 / 9.0 / first));
}

TEST(SceneGeometry, TriangleLightDensityIntegratesToItsSolidAngle) {
    // E[1 / pdf] over light samples is the solid angle the light subtends, and light_pdf()
    // agrees with the density the sample reported.
    mesh::Scene scene;
    scene.materials = {emitter_material(Rgb(1.0f, 2.0f, 3.0f))};
    mesh::TriangleMesh m;
    m.positions = {{-1, 2, 3}, {2, 1, 3}, {0, -1.5f, 3.5f}};
    m.triangles = {{0, 1, 2}};  // front faces -z (toward the origin)
    m.face_material = {0};
    scene.meshes.push_back(m);
    const SceneGeometry g(scene);
    ASSERT_EQ(g.emitters().size(), 1u);
    ASSERT_LT(g.emitters()[0].normal.z(), 0.0f);
    Rng rng(22);
    double sum = 0.0;
    constexpr int n = 100000;
    for (int i = 0; i < n; ++i) {
        const auto ls = g.sample_light(Point3::Zero(), rng.uniform(), next_pair(rng));
        ASSERT_TRUE(ls.has_value());
        EXPECT_TRUE(ls->radiance.isApprox(Rgb(1.0f, 2.0f, 3.0f)));
        sum += 1.0 / ls->pdf;
        if (i % 1000 == 0) {
            const auto hit = g.intersect(radiosity::Ray{Point3::Zero(), ls->direction});
            ASSERT_TRUE(hit.has_value());
            EXPECT_NEAR(hit->t, ls->distance, 1e-4f * ls->distance);
            EXPECT_NEAR(g.light_pdf(Point3::Zero(), *hit) / ls->pdf, 1.0f, 1e-3f);
        }
    }
    const double expected =
        triangle_solid_angle(m.positions[0].cast<double>(), m.positions[1].cast<double>(),
                             m.positions[2].cast<double>());
    EXPECT_NEAR(sum / n / expected, 1.0, 0.01);
    // From behind, the light's back side gives nothing.
    EXPECT_FALSE(g.sample_light(Point3(0, 0, 10), 0.5f, Vec2(0.3f, 0.3f)).has_value());
}

TEST(SceneGeometry, SphereLightSamplesTheVisibleCapByItsDensity) {
    // Unit sphere at the origin seen from (0, 0, 3): the visible cap is z > 1/3. Points are
    // binned on the sphere by (z, phi); each bin expects n times the integral over it of the
    // area density pdf_solid_angle * cos_light / d^2 (midpoint rule on a fine sub-grid).
    mesh::Scene scene;
    scene.materials = {emitter_material(Rgb::Constant(4.0f))};
    scene.spheres.push_back(mesh::Sphere{"light", Point3::Zero(), 1.0f, 0});
    const SceneGeometry g(scene);
    ASSERT_EQ(g.emitters().size(), 1u);
    const Point3 ref(0, 0, 3);
    constexpr int zb = 24, pb = 24, n = 200000;
    std::vector<double> observed(zb * pb, 0.0), expected(zb * pb, 0.0);
    Rng rng(23);
    const float cone_pdf = uniform_cone_pdf(std::sqrt(1.0f - 1.0f / 9.0f));
    for (int i = 0; i < n; ++i) {
        const auto ls = g.sample_light(ref, rng.uniform(), next_pair(rng));
        ASSERT_TRUE(ls.has_value());
        ASSERT_NEAR(ls->position.norm(), 1.0f, 1e-4f);
        ASSERT_NEAR((ls->position - ref).norm(), ls->distance, 1e-3f);
        ASSERT_NEAR(ls->pdf, cone_pdf, 1e-3f * cone_pdf);
        const Point3& p = ls->position;
        const int zi = std::clamp(static_cast<int>((p.z() + 1.0f) / 2.0f * zb), 0, zb - 1);
        const float phi = std::atan2(p.y(), p.x()) + k_pi;
        const int pi = std::clamp(static_cast<int>(phi / (2 * k_pi) * pb), 0, pb - 1);
        observed[static_cast<std::size_t>(zi * pb + pi)] += 1.0;
    }
    constexpr int sub = 16;
    for (int zi = 0; zi < zb; ++zi) {
        double band = 0.0;  // the density does not depend on phi: integrate one band
        for (int k = 0; k < sub; ++k) {
            const double z = -1.0 + 2.0 * (zi + (k + 0.5) / sub) / zb;
            const double d2 = 1.0 + 9.0 - 6.0 * z;  // |p - ref|^2 on the unit sphere
            const double cos_light = (3.0 * z - 1.0) / std::sqrt(d2);  // n . (ref - p) / d
            if (cos_light > 0.0) band += cone_pdf * cos_light / d2 * (2.0 / zb / sub) * 2 * M_PI;
        }
        for (int pi = 0; pi < pb; ++pi)
            expected[static_cast<std::size_t>(zi * pb + pi)] = n * band / pb;
    }
    const auto r = test::chi_square(observed, expected);
    EXPECT_GT(r.p_value, 0.01) << "chi2 " << r.statistic << " dof " << r.degrees_of_freedom;
    EXPECT_EQ(r.impossible, 0.0);

    // light_pdf on a BSDF-found hit agrees; from inside the sphere nothing can be sampled.
    const auto hit = g.intersect(radiosity::Ray{ref, Vec3(0.1f, 0.2f, -1.0f).normalized()});
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(g.light_pdf(ref, *hit), cone_pdf, 1e-3f * cone_pdf);
    EXPECT_FALSE(g.sample_light(Point3(0.1f, 0, 0), 0.5f, Vec2(0.5f, 0.5f)).has_value());
}

}  // namespace
}  // namespace radbake::whitted
