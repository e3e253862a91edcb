#include "whitted/bsdf.h"

#include <algorithm>
#include <cmath>

#include "mesh/sampling.h"

namespace radbake::whitted {

std::optional<BsdfSample> sample_bsdf(const mesh::Material& material, const Vec3& wo, const Vec3& n,
                                      const Vec2& u, float u_lobe) {
    return sample_bsdf(material, material.reflectance, wo, n, u, u_lobe);
}

std::optional<BsdfSample> sample_specular_bsdf(const mesh::Material& material,
                                               const Rgb& reflectance, const Vec3& wo,
                                               const Vec3& n, float cos_o, float u_lobe) {
    // The normal on the side wo leaves from: a mirror reflects on that side.
    const Vec3 n_wo = cos_o > 0.0f ? n : Vec3(-n);
    switch (material.type) {
        case mesh::MaterialType::diffuse:
            break;  // sample_bsdf handles it inline
        case mesh::MaterialType::mirror:
            return BsdfSample{reflect(wo, n_wo), reflectance, 0.0f, true};
        case mesh::MaterialType::dielectric: {
            // Entering when wo is on the front (outward) side; eta = n_t / n_i.
            const float eta = cos_o > 0.0f ? material.ior : 1.0f / material.ior;
            const float r = fresnel_dielectric(std::fabs(cos_o), eta);
            if (u_lobe < r) return BsdfSample{reflect(wo, n_wo), Rgb::Ones(), 0.0f, true};
            const std::optional<Vec3> wt = refract(wo, n_wo, eta);
            if (!wt) return BsdfSample{reflect(wo, n_wo), Rgb::Ones(), 0.0f, true};
            // Radiance is compressed into the smaller solid angle on the denser side: it gains
            // (n_t / n_i)^2 along the light's way, so the camera-side weight is 1 / eta^2
            // (Veach 1997, section 5.2).
            return BsdfSample{*wt, Rgb::Constant(1.0f / (eta * eta)), 0.0f, true};
        }
    }
    return std::nullopt;
}

Rgb eval_bsdf_cos(const mesh::Material& material, const Vec3& wo, const Vec3& wi, const Vec3& n) {
    return eval_bsdf_cos(material, material.reflectance, wo, wi, n);
}

}  // namespace radbake::whitted
