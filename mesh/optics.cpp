#include "mesh/optics.h"

#include <algorithm>
#include <cmath>

namespace radbake {

float fresnel_dielectric(float cos_theta_i, float eta) {
    cos_theta_i = std::clamp(cos_theta_i, 0.0f, 1.0f);
    const float sin2_t = (1.0f - cos_theta_i * cos_theta_i) / (eta * eta);
    if (sin2_t >= 1.0f) return 1.0f;
    const float cos_t = std::sqrt(1.0f - sin2_t);
    const float r_parallel = (eta * cos_theta_i - cos_t) / (eta * cos_theta_i + cos_t);
    const float r_perpendicular = (cos_theta_i - eta * cos_t) / (cos_theta_i + eta * cos_t);
    return 0.5f * (r_parallel * r_parallel + r_perpendicular * r_perpendicular);
}

float fresnel_schlick(float cos_theta_i, float eta) {
    cos_theta_i = std::clamp(cos_theta_i, 0.0f, 1.0f);
    const float r0 = ((eta - 1.0f) / (eta + 1.0f)) * ((eta - 1.0f) / (eta + 1.0f));
    float c = cos_theta_i;
    if (eta < 1.0f) {
        // Leaving the denser medium: Schlick's formula holds in the cosine of the denser side.
        const float sin2_t = (1.0f - cos_theta_i * cos_theta_i) / (eta * eta);
        if (sin2_t >= 1.0f) return 1.0f;
        c = std::sqrt(1.0f - sin2_t);
    }
    const float m = 1.0f - c;
    return r0 + (1.0f - r0) * m * m * m * m * m;
}

std::optional<Vec3> refract(const Vec3& wo, const Vec3& n, float eta) {
    const float cos_i = wo.dot(n);
    const float sin2_t = std::max(0.0f, 1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) return std::nullopt;
    const float cos_t = std::sqrt(1.0f - sin2_t);
    return Vec3(-wo / eta + (cos_i / eta - cos_t) * n);
}

}  // namespace radbake
