#pragma once
// The arithmetic of the path tracer's commonest bounce, a diffuse surface lit by a triangle light
// of constant radiance, for many bounces at once: the light sample with its MIS weight, the
// cosine-weighted BSDF sample and the rays' offset origins, as one loop over arrays that the
// compiler vectorises. Each lane computes what the path tracer's scalar `scatter` computes, with
// the same operations in the same order, so images are the same bytes either way
// (docs/path-tracer.md, "Parallelism and cost").
#include <array>
#include <cstddef>
#include <vector>

#include "mesh/math.h"

namespace radbake::whitted {

/// Diffuse bounces lit by triangle lights of constant radiance, one lane each, as arrays: the
/// inputs the path tracer gathers from its paths, and what shade_diffuse_lanes computes.
struct DiffuseLanes {
    using Array = std::vector<float>;
    // Inputs. n is the hit's normal on the side wo leaves from (the path tracer's n_wo).
    std::array<Array, 3> p, n, wo;
    /// The light tree's choice: the triangle's corners, normal, area and probability; `lit`
    /// is 0 where the tree chose no emitter.
    std::array<Array, 3> e0, e1, e2, e_normal;
    Array e_area, select, lit;
    std::array<Array, 2> u_light, u_bsdf;  ///< u_light.x already stretched by the choice
    // Outputs.
    std::array<Array, 3> origin;      ///< rays leaving on the arriving side start here
    std::array<Array, 3> shadow_dir;  ///< to the light point's offset target (t_far = 1)
    Array shadow;                     ///< 1 where the light sample queues a shadow ray
    Array f_scale;                    ///< lambert_cos_over_pi toward the light point
    Array light_weight;               ///< MIS weight / light pdf
    std::array<Array, 3> wi, next_origin;
    Array bsdf_pdf, scattered;  ///< scattered: 1 where the BSDF sample is usable

    std::size_t count = 0;  ///< lanes in use; the arrays may be longer

    /// No lanes in use, and room for `capacity`.
    void reset(std::size_t capacity) {
        count = 0;
        if (p[0].size() >= capacity) return;
        for (auto* group :
             {&p, &n, &wo, &e0, &e1, &e2, &e_normal, &origin, &shadow_dir, &wi, &next_origin}) {
            for (Array& a : *group) a.resize(capacity);
        }
        for (Array* a : {&e_area, &select, &lit, &u_light[0], &u_light[1], &u_bsdf[0], &u_bsdf[1],
                         &shadow, &f_scale, &light_weight, &bsdf_pdf, &scattered}) {
            a->resize(capacity);
        }
    }
};

/// Lane j of a group of three arrays, as a vector, and the other way.
inline Vec3 lane_vec(const std::array<DiffuseLanes::Array, 3>& a, std::size_t j) {
    return Vec3(a[0][j], a[1][j], a[2][j]);
}
inline void set_lane(std::array<DiffuseLanes::Array, 3>& a, std::size_t j, const Vec3& v) {
    a[0][j] = v.x();
    a[1][j] = v.y();
    a[2][j] = v.z();
}

/// Fills every output of lanes [0, lanes.count) from its inputs, with the functions the scalar
/// path uses (mesh::triangle_light_point, lambert_cos_over_pi, power_heuristic,
/// sample_cosine_hemisphere, radiosity::offset_ray_origin); each check becomes a 0/1 flag.
void shade_diffuse_lanes(DiffuseLanes& lanes);

}  // namespace radbake::whitted
