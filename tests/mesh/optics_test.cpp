#include "mesh/optics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace radbake {
namespace {

// Transmittance from Fresnel's amplitude transmission coefficients, with the beam-area and
// index factor (n_t cos_t) / (n_i cos_i): an independent route to T (Hecht, Optics, 4.6).
double fresnel_transmittance(double cos_i, double eta) {
    const double sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) return 0.0;
    const double cos_t = std::sqrt(1.0 - sin2_t);
    const double t_s = 2.0 * cos_i / (cos_i + eta * cos_t);
    const double t_p = 2.0 * cos_i / (eta * cos_i + cos_t);
    const double factor = eta * cos_t / cos_i;
    return 0.5 * factor * (t_s * t_s + t_p * t_p);
}

TEST(Fresnel, NormalIncidenceMatchesTheClosedForm) {
    EXPECT_NEAR(fresnel_dielectric(1.0f, 1.5f), 0.04f, 1e-6f);
    EXPECT_NEAR(fresnel_dielectric(1.0f, 1.0f / 1.5f), 0.04f, 1e-6f);
    EXPECT_NEAR(fresnel_schlick(1.0f, 1.5f), 0.04f, 1e-6f);
    EXPECT_NEAR(fresnel_dielectric(0.0f, 1.5f), 1.0f, 1e-6f);  // grazing
}

TEST(Fresnel, ReflectanceAndTransmittanceSumToOne) {
    for (float eta : {1.5f, 1.33f, 2.4f, 1.0f / 1.5f, 1.0f / 2.4f}) {
        for (int i = 1; i < 90; ++i) {
            const float cos_i = std::cos(static_cast<float>(i) * k_pi / 180.0f);
            const double r = fresnel_dielectric(cos_i, eta);
            const double t = fresnel_transmittance(cos_i, eta);
            EXPECT_NEAR(r + t, 1.0, 2e-5) << "eta " << eta << " angle " << i;
            EXPECT_GE(r, 0.0);
            EXPECT_LE(r, 1.0);
        }
    }
}

TEST(Fresnel, BrewsterAngleHasNoParallelReflection) {
    // At tan(theta_B) = eta the p-polarised reflectance vanishes, so R = R_s / 2.
    const double eta = 1.5, theta = std::atan(eta);
    const double cos_i = std::cos(theta), cos_t = std::sqrt(1 - std::pow(std::sin(theta) / eta, 2));
    const double r_s = std::pow((cos_i - eta * cos_t) / (cos_i + eta * cos_t), 2);
    EXPECT_NEAR(fresnel_dielectric(static_cast<float>(cos_i), 1.5f), 0.5 * r_s, 1e-6);
}

TEST(Refract, FollowsSnellsLawAndStaysInThePlaneOfIncidence) {
    const Vec3 n(0, 0, 1);
    for (float eta : {1.5f, 1.0f / 1.5f, 2.4f}) {
        for (int i = 0; i < 40; ++i) {
            const float theta = static_cast<float>(i) * k_pi / 180.0f;
            const Vec3 wo(std::sin(theta), 0.0f, std::cos(theta));
            const std::optional<Vec3> t = refract(wo, n, eta);
            const float sin_t = std::sin(theta) / eta;
            if (sin_t >= 1.0f) {
                EXPECT_FALSE(t.has_value());
                continue;
            }
            ASSERT_TRUE(t.has_value());
            EXPECT_NEAR(t->norm(), 1.0f, 1e-5f);
            EXPECT_NEAR(-t->x(), sin_t, 1e-5f)
                << "eta " << eta << " angle " << i;  // n1 sin = n2 sin
            EXPECT_NEAR(t->y(), 0.0f, 1e-6f);
            EXPECT_LT(t->z(), 0.0f);  // into the other side
        }
    }
    const Vec3 wo = Vec3(1, 0, 1).normalized();
    EXPECT_NEAR((reflect(wo, n) - Vec3(-wo.x(), 0, wo.z())).norm(), 0.0f, 1e-6f);
}

}  // namespace
}  // namespace radbake
