#pragma once
// Scattering at a surface for the three materials of docs/design.md: Lambertian (two-sided,
// reflects on the side the ray arrives from, never transmits), mirror and smooth dielectric.
// Directions point away from the surface; `wo` is toward the camera, `wi` toward the light.
// Fresnel, reflect and refract are mesh/optics.h's.
#include <cmath>
#include <optional>

#include "mesh/math.h"
#include "mesh/optics.h"
#include "mesh/sampling.h"
#include "mesh/scene.h"

namespace radbake::whitted {

/// One sampled scattering direction.
struct BsdfSample {
    Vec3 wi;
    /// f * |cos theta_i| / pdf for smooth lobes, or the lobe's weight for specular ones.
    Rgb weight;
    /// Solid-angle density of wi (0 for specular lobes, whose density is a delta).
    float pdf = 0.0f;
    bool specular = false;
};

/// Samples wi given wo at a surface with unit geometric normal `n` (front side). `u` drives the
/// direction, `u_lobe` the choice between reflection and transmission. Empty when the sample
/// carries nothing (e.g. wo grazing the surface).
std::optional<BsdfSample> sample_bsdf(const mesh::Material& material, const Vec3& wo, const Vec3& n,
                                      const Vec2& u, float u_lobe);

/// sample_bsdf for mirror and dielectric materials.
std::optional<BsdfSample> sample_specular_bsdf(const mesh::Material& material,
                                               const Rgb& reflectance, const Vec3& wo,
                                               const Vec3& n, float cos_o, float u_lobe);

/// As above with `reflectance` in place of material.reflectance (a texture's value at the hit).
/// The diffuse case is inline: the path tracer samples it at almost every bounce.
inline std::optional<BsdfSample> sample_bsdf(const mesh::Material& material, const Rgb& reflectance,
                                             const Vec3& wo, const Vec3& n, const Vec2& u,
                                             float u_lobe) {
    const float cos_o = wo.dot(n);
    if (cos_o == 0.0f) return std::nullopt;
    if (material.type != mesh::MaterialType::diffuse) {
        return sample_specular_bsdf(material, reflectance, wo, n, cos_o, u_lobe);
    }
    // Lambertian reflection on the side wo leaves from.
    const Vec3 n_wo = cos_o > 0.0f ? n : Vec3(-n);
    const Vec3 local = sample_cosine_hemisphere(u);
    if (local.z() <= 0.0f) return std::nullopt;
    // f cos / pdf = (rho / pi) cos / (cos / pi) = rho.
    return BsdfSample{Frame::from_normal(n_wo).to_world(local), reflectance, local.z() * k_inv_pi,
                      false};
}

/// f(wo, wi) |cos theta_i| for the smooth (diffuse) part; zero for specular materials and for
/// wi on the other side of the surface from wo.
Rgb eval_bsdf_cos(const mesh::Material& material, const Vec3& wo, const Vec3& wi, const Vec3& n);

/// The Lambertian lobe's |cos theta_i| / pi, which is both f |cos theta_i| / rho and the density
/// of cosine sampling, given cos_o = wo . n and cos_i = wi . n: zero when wo and wi are on
/// different sides. Either sign of n gives the same value.
inline float lambert_cos_over_pi(float cos_o, float cos_i) {
    return select_branch_free(cos_o * cos_i <= 0.0f, 0.0f, k_inv_pi * std::fabs(cos_i));
}

/// As above with `reflectance` in place of material.reflectance.
inline Rgb eval_bsdf_cos(const mesh::Material& material, const Rgb& reflectance, const Vec3& wo,
                         const Vec3& wi, const Vec3& n) {
    if (material.type != mesh::MaterialType::diffuse) return Rgb::Zero();
    const float cos_o = wo.dot(n), cos_i = wi.dot(n);
    if (cos_o * cos_i <= 0.0f) return Rgb::Zero();
    return reflectance * lambert_cos_over_pi(cos_o, cos_i);
}

/// Solid-angle density with which sample_bsdf picks wi; zero for specular materials.
inline float bsdf_pdf(const mesh::Material& material, const Vec3& wo, const Vec3& wi,
                      const Vec3& n) {
    if (material.type != mesh::MaterialType::diffuse) return 0.0f;
    return lambert_cos_over_pi(wo.dot(n), wi.dot(n));
}

}  // namespace radbake::whitted
