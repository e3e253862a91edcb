#include "whitted/diffuse_lanes.h"

#include "mesh/emitters.h"
#include "mesh/sampling.h"
#include "radiosity/ray_scene.h"
#include "whitted/bsdf.h"

namespace radbake::whitted {

// Without branches: each value is computed for every lane, so the loop vectorises (`ivdep`, and
// clang's `assume_safety`: the arrays never overlap, which GCC cannot prove for some 40 of them).
// Compiled for three instruction sets and chosen at start-up, as scrambled_sobol_2d_grid is; with
// no fused multiply-adds (CMakeLists.txt) every copy computes the same bits as the scalar path.
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void shade_diffuse_lanes(DiffuseLanes& lanes) {
    const float *px = lanes.p[0].data(), *py = lanes.p[1].data(), *pz = lanes.p[2].data();
    const float *nx = lanes.n[0].data(), *ny = lanes.n[1].data(), *nz = lanes.n[2].data();
    const float *wox = lanes.wo[0].data(), *woy = lanes.wo[1].data(), *woz = lanes.wo[2].data();
    const float *e0x = lanes.e0[0].data(), *e0y = lanes.e0[1].data(), *e0z = lanes.e0[2].data();
    const float *e1x = lanes.e1[0].data(), *e1y = lanes.e1[1].data(), *e1z = lanes.e1[2].data();
    const float *e2x = lanes.e2[0].data(), *e2y = lanes.e2[1].data(), *e2z = lanes.e2[2].data();
    const float *enx = lanes.e_normal[0].data(), *eny = lanes.e_normal[1].data(),
                *enz = lanes.e_normal[2].data();
    const float *e_area = lanes.e_area.data(), *select = lanes.select.data(),
                *lit = lanes.lit.data();
    const float *ulx = lanes.u_light[0].data(), *uly = lanes.u_light[1].data(),
                *ubx = lanes.u_bsdf[0].data(), *uby = lanes.u_bsdf[1].data();
    float *ox = lanes.origin[0].data(), *oy = lanes.origin[1].data(), *oz = lanes.origin[2].data();
    float *sx = lanes.shadow_dir[0].data(), *sy = lanes.shadow_dir[1].data(),
          *sz = lanes.shadow_dir[2].data();
    float *wix = lanes.wi[0].data(), *wiy = lanes.wi[1].data(), *wiz = lanes.wi[2].data();
    float *nox = lanes.next_origin[0].data(), *noy = lanes.next_origin[1].data(),
          *noz = lanes.next_origin[2].data();
    float *shadow_out = lanes.shadow.data(), *f_scale = lanes.f_scale.data(),
          *light_weight = lanes.light_weight.data(), *bsdf_pdf = lanes.bsdf_pdf.data(),
          *scattered = lanes.scattered.data();
    const std::size_t count = lanes.count;
#if defined(__clang__)
#pragma clang loop vectorize(assume_safety)
#elif defined(__GNUC__)
#pragma GCC ivdep
#endif
    for (std::size_t j = 0; j < count; ++j) {
        const Point3 p(px[j], py[j], pz[j]);
        const Vec3 n(nx[j], ny[j], nz[j]);
        const Vec3 wo(wox[j], woy[j], woz[j]);
        const Point3 origin = radiosity::offset_ray_origin(p, n);
        ox[j] = origin.x();
        oy[j] = origin.y();
        oz[j] = origin.z();

        // The light sample (mesh::EmitterSet::sample with the tree's choice made).
        const Vec3 light_normal(enx[j], eny[j], enz[j]);
        const mesh::TrianglePoint light = mesh::triangle_light_point(
            Point3(e0x[j], e0y[j], e0z[j]), Point3(e1x[j], e1y[j], e1z[j]),
            Point3(e2x[j], e2y[j], e2z[j]), light_normal, e_area[j], select[j], p,
            sample_triangle(Vec2(ulx[j], uly[j])));
        const float cos_o = wo.dot(n), cos_i = light.direction.dot(n);
        const bool shadow = (lit[j] != 0.0f) & light.valid & (cos_i > 0.0f);
        const float lambert = lambert_cos_over_pi(cos_o, cos_i);
        shadow_out[j] = select_branch_free(shadow, 1.0f, 0.0f);
        f_scale[j] = lambert;
        light_weight[j] = power_heuristic(light.pdf, lambert) / light.pdf;
        const Point3 target = radiosity::offset_ray_origin(light.position, light_normal);
        sx[j] = target.x() - origin.x();
        sy[j] = target.y() - origin.y();
        sz[j] = target.z() - origin.z();

        // The BSDF sample (sample_bsdf's Lambertian case).
        const Vec3 local = sample_cosine_hemisphere(Vec2(ubx[j], uby[j]));
        const Vec3 wi = Frame::from_normal(n).to_world(local);
        wix[j] = wi.x();
        wiy[j] = wi.y();
        wiz[j] = wi.z();
        bsdf_pdf[j] = local.z() * k_inv_pi;
        scattered[j] = select_branch_free((cos_o != 0.0f) & (local.z() > 0.0f), 1.0f, 0.0f);
        const Point3 below = radiosity::offset_ray_origin(p, Vec3(-n));
        const bool above = wi.dot(n) > 0.0f;
        nox[j] = select_branch_free(above, origin.x(), below.x());
        noy[j] = select_branch_free(above, origin.y(), below.y());
        noz[j] = select_branch_free(above, origin.z(), below.z());
    }
}

}  // namespace radbake::whitted
