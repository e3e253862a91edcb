#pragma once
// Scattering at a surface for the three materials of docs/design.md: Lambertian (two-sided,
// reflects on the side the ray arrives from, never transmits), mirror and smooth dielectric.
// Directions point away from the surface; `wo` is toward the camera, `wi` toward the light.
// Fresnel, reflect and refract are mesh/optics.h's.
#include <optional>

#include "mesh/math.h"
#include "mesh/optics.h"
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

/// As above with `reflectance` in place of material.reflectance (a texture's value at the hit).
std::optional<BsdfSample> sample_bsdf(const mesh::Material& material, const Rgb& reflectance,
                                      const Vec3& wo, const Vec3& n, const Vec2& u, float u_lobe);

/// f(wo, wi) |cos theta_i| for the smooth (diffuse) part; zero for specular materials and for
/// wi on the other side of the surface from wo.
Rgb eval_bsdf_cos(const mesh::Material& material, const Vec3& wo, const Vec3& wi, const Vec3& n);

/// As above with `reflectance` in place of material.reflectance.
Rgb eval_bsdf_cos(const mesh::Material& material, const Rgb& reflectance, const Vec3& wo,
                  const Vec3& wi, const Vec3& n);

/// Solid-angle density with which sample_bsdf picks wi; zero for specular materials.
float bsdf_pdf(const mesh::Material& material, const Vec3& wo, const Vec3& wi, const Vec3& n);

}  // namespace radbake::whitted
