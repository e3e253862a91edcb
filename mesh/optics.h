#pragma once
// Smooth-surface optics shared by every layer: Fresnel reflectance of a dielectric boundary and
// the reflected and refracted directions. The bake's specular paths (radiosity/), both renderers
// and their BSDFs (whitted/) use these and no other copy. Directions point away from the surface.
#include <optional>

#include "mesh/math.h"

namespace radbake {

/// Exact unpolarised Fresnel reflectance of a smooth dielectric boundary: the mean of the s and
/// p reflectances (Born and Wolf; pbrt-v4 FrDielectric). `cos_theta_i` is the cosine between the
/// incident direction and the normal on the incident side (clamped to [0, 1]); `eta` = n_t / n_i.
/// Returns 1 under total internal reflection.
float fresnel_dielectric(float cos_theta_i, float eta);

/// Schlick's approximation R0 + (1 - R0)(1 - cos)^5 with R0 = ((eta - 1)/(eta + 1))^2; under
/// total internal reflection it returns 1 and past the critical angle it uses the transmitted
/// cosine (the usual fix for eta < 1). Same arguments as fresnel_dielectric.
float fresnel_schlick(float cos_theta_i, float eta);

/// Mirror direction of `wo` about the unit normal `n`.
inline Vec3 reflect(const Vec3& wo, const Vec3& n) { return 2.0f * wo.dot(n) * n - wo; }

/// Refracted direction of `wo` (unit, on the side `n` points to) into the other side, by
/// Snell's law with eta = n_t / n_i; empty under total internal reflection.
std::optional<Vec3> refract(const Vec3& wo, const Vec3& n, float eta);

}  // namespace radbake
