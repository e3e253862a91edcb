#include "whitted/bsdf.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mesh/random.h"
#include "mesh/sampling.h"

namespace radbake::whitted {
namespace {

mesh::Material make(mesh::MaterialType type, Rgb rho = Rgb::Constant(0.5f), float ior = 1.5f) {
    mesh::Material m;
    m.type = type;
    m.reflectance = rho;
    m.ior = ior;
    return m;
}

Vec3 direction_at(float theta) { return Vec3(std::sin(theta), 0.0f, std::cos(theta)); }

TEST(Fresnel, TotalInternalReflectionPastTheCriticalAngle) {
    const float eta = 1.0f / 1.5f;  // from glass into air
    const float critical = std::asin(eta);
    EXPECT_EQ(fresnel_dielectric(std::cos(critical + 0.01f), eta), 1.0f);
    EXPECT_LT(fresnel_dielectric(std::cos(critical - 0.01f), eta), 1.0f);
    EXPECT_EQ(fresnel_schlick(std::cos(critical + 0.01f), eta), 1.0f);
    const Vec3 n(0, 0, 1);
    EXPECT_FALSE(refract(direction_at(critical + 0.01f), n, eta).has_value());
    EXPECT_TRUE(refract(direction_at(critical - 0.01f), n, eta).has_value());
    // Sampling past the critical angle always reflects, whatever the lobe number.
    const mesh::Material glass = make(mesh::MaterialType::dielectric);
    const Vec3 wo = -direction_at(critical + 0.05f);  // inside: below the outward normal
    for (float u : {0.0f, 0.5f, 0.999f}) {
        const auto s = sample_bsdf(glass, wo, n, Vec2(0.5f, 0.5f), u);
        ASSERT_TRUE(s.has_value());
        EXPECT_LT(s->wi.z(), 0.0f);
        EXPECT_NEAR(s->wi.x(), -wo.x(), 1e-6f);
    }
}

TEST(Fresnel, SchlickIsCloseToExactForGlass) {
    for (int i = 0; i < 90; ++i) {
        const float cos_i = std::cos(static_cast<float>(i) * k_pi / 180.0f);
        EXPECT_NEAR(fresnel_schlick(cos_i, 1.5f), fresnel_dielectric(cos_i, 1.5f), 0.04f) << i;
    }
}

TEST(Refract, ObeysSnellsLaw) {
    const Vec3 n = Vec3(0.2f, -0.3f, 0.9f).normalized();
    const Frame frame = Frame::from_normal(n);
    for (float eta : {1.5f, 1.0f / 1.3f}) {
        for (int i = 1; i < 40; ++i) {
            const float theta = static_cast<float>(i) * 0.02f;
            const Vec3 wo = frame.to_world(
                Vec3(std::sin(theta) * 0.6f, std::sin(theta) * 0.8f, std::cos(theta)));
            const auto wt = refract(wo, n, eta);
            ASSERT_TRUE(wt.has_value());
            EXPECT_NEAR(wt->norm(), 1.0f, 1e-5f);
            EXPECT_LT(wt->dot(n), 0.0f);  // crosses to the other side
            const float sin_i = wo.cross(n).norm(), sin_t = wt->cross(n).norm();
            EXPECT_NEAR(sin_i, eta * sin_t, 1e-5f);
            EXPECT_NEAR(wo.cross(n).normalized().dot(wt->cross(n).normalized()), -1.0f, 1e-3f)
                << "wo, n and the refracted ray are coplanar, on opposite sides of n";
        }
    }
}

TEST(Mirror, AngleInEqualsAngleOut) {
    const mesh::Material chrome = make(mesh::MaterialType::mirror, Rgb(0.9f, 0.8f, 0.7f));
    const Vec3 n = Vec3(0.1f, 0.2f, 1.0f).normalized();
    Rng rng(3);
    for (int i = 0; i < 200; ++i) {
        Vec3 wo = sample_uniform_sphere(Vec2(rng.uniform(), rng.uniform()));
        const auto s = sample_bsdf(chrome, wo, n, Vec2(0.3f, 0.3f), 0.3f);
        ASSERT_TRUE(s.has_value());
        EXPECT_TRUE(s->specular);
        EXPECT_NEAR(s->wi.dot(n), wo.dot(n), 1e-5f);             // same side, same angle
        EXPECT_NEAR((s->wi + wo).cross(n).norm(), 0.0f, 1e-5f);  // in the plane of incidence
        EXPECT_TRUE(s->weight.isApprox(chrome.reflectance));
        EXPECT_EQ(eval_bsdf_cos(chrome, wo, s->wi, n).maxCoeff(), 0.0f);
    }
}

TEST(Lambertian, ReflectsOnTheArrivingSideOnly) {
    const mesh::Material white = make(mesh::MaterialType::diffuse, Rgb(0.8f, 0.5f, 0.2f));
    const Vec3 n(0, 0, 1);
    Rng rng(4);
    for (float side : {1.0f, -1.0f}) {
        const Vec3 wo = Vec3(0.3f, 0.1f, side).normalized();
        for (int i = 0; i < 500; ++i) {
            const auto s = sample_bsdf(white, wo, n, Vec2(rng.uniform(), rng.uniform()), 0.0f);
            ASSERT_TRUE(s.has_value());
            EXPECT_GT(s->wi.z() * side, 0.0f);
            EXPECT_TRUE(s->weight.isApprox(white.reflectance));
            EXPECT_NEAR(s->pdf, std::fabs(s->wi.z()) * k_inv_pi, 1e-6f);
            EXPECT_NEAR(bsdf_pdf(white, wo, s->wi, n), s->pdf, 1e-6f);
        }
        EXPECT_EQ(eval_bsdf_cos(white, wo, Vec3(0, 0, -side), n).maxCoeff(), 0.0f);
        EXPECT_EQ(bsdf_pdf(white, wo, Vec3(0, 0, -side), n), 0.0f);
    }
}

TEST(Lambertian, AlbedoIsTheReflectance) {
    // Integral of f cos over the sphere by uniform sampling: rho, from either side.
    const mesh::Material white = make(mesh::MaterialType::diffuse, Rgb(0.8f, 0.5f, 0.2f));
    Rng rng(5);
    constexpr int n = 200000;
    for (float side : {1.0f, -1.0f}) {
        Eigen::Array3d sum = Eigen::Array3d::Zero();
        for (int i = 0; i < n; ++i) {
            const Vec3 wi = sample_uniform_sphere(Vec2(rng.uniform(), rng.uniform()));
            sum +=
                (eval_bsdf_cos(white, Vec3(0, 0, side), wi, Vec3(0, 0, 1)) / k_uniform_sphere_pdf)
                    .cast<double>();
        }
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / n, white.reflectance[c], 0.01);
    }
}

TEST(Dielectric, ChoosesReflectionWithTheFresnelProbability) {
    const mesh::Material glass = make(mesh::MaterialType::dielectric);
    const Vec3 n(0, 0, 1);
    for (float side : {1.0f, -1.0f}) {
        const Vec3 wo = Vec3(0.5f, 0.0f, 0.7f * side).normalized();
        const float eta = side > 0 ? 1.5f : 1.0f / 1.5f;
        const float r = fresnel_dielectric(std::fabs(wo.z()), eta);
        constexpr int count = 10000;
        int reflected = 0;
        for (int i = 0; i < count; ++i) {
            const float u = (static_cast<float>(i) + 0.5f) / count;
            const auto s = sample_bsdf(glass, wo, n, Vec2(0.5f, 0.5f), u);
            ASSERT_TRUE(s.has_value());
            EXPECT_TRUE(s->specular);
            if (s->wi.z() * side > 0.0f) {
                ++reflected;
                EXPECT_NEAR(s->weight[0], 1.0f, 1e-6f);
            } else {
                // Radiance weight of refraction, (n_i / n_t)^2.
                EXPECT_NEAR(s->weight[0], 1.0f / (eta * eta), 1e-5f);
            }
        }
        EXPECT_NEAR(static_cast<double>(reflected) / count, r, 2.0 / count);
    }
}

}  // namespace
}  // namespace radbake::whitted
