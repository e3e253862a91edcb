#include "whitted/diffuse_lanes.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>

#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/ray_scene.h"
#include "tests/whitted/scene_fixtures.h"
#include "whitted/bsdf.h"
#include "whitted/scene_geometry.h"

namespace radbake::whitted {
namespace {

// The lanes must give the same bits as the scalar functions the path tracer's `scatter` calls
// (images are then the same bytes either way); EXPECT_EQ on floats would let -0 pass for +0.
void expect_same_bits(float lane, float scalar, const char* what, std::size_t j) {
    EXPECT_EQ(std::bit_cast<std::uint32_t>(lane), std::bit_cast<std::uint32_t>(scalar))
        << what << " of lane " << j << ": " << lane << " against " << scalar;
}
void expect_same_bits(const Vec3& lane, const Vec3& scalar, const char* what, std::size_t j) {
    for (int a = 0; a < 3; ++a) expect_same_bits(lane[a], scalar[a], what, j);
}

float uniform(Rng& rng, float lo, float hi) { return lo + (hi - lo) * rng.uniform(); }

Vec3 random_unit(Rng& rng) {
    const float a = rng.uniform();
    return sample_uniform_sphere(Vec2(a, rng.uniform()));
}

// Points all over the Cornell box (on and off its walls) with random normals and view
// directions on the normal's side, lit through the scene's light tree as the path tracer
// fills its lanes. 1,003 lanes: the vector body and the scalar remainder of every copy.
TEST(DiffuseLanes, EveryLaneEqualsTheScalarLightAndBsdfSamples) {
    const mesh::Scene scene = test::cornell_box();
    const SceneGeometry geometry(scene);
    const mesh::EmitterSet& lights = geometry.lights();
    mesh::Material diffuse;
    diffuse.reflectance = Rgb(0.7f, 0.5f, 0.3f);

    constexpr std::size_t k_lanes = 1003;
    DiffuseLanes lanes;
    lanes.reset(k_lanes);
    Rng rng(7);
    struct Reference {
        Vec3 n, wo;
        Vec2 u_light, u_bsdf;
    };
    std::vector<Reference> refs;
    for (std::size_t j = 0; j < k_lanes; ++j) {
        const Point3 p(uniform(rng, 0.0f, 556.0f), uniform(rng, 0.0f, 549.0f),
                       uniform(rng, 0.0f, 560.0f));
        const Vec3 n = random_unit(rng);
        Vec3 wo = random_unit(rng);
        if (wo.dot(n) < 0.0f) wo = -wo;
        const float a = rng.uniform(), b = rng.uniform();
        const Vec2 u_light(a, b);
        const float c = rng.uniform(), d = rng.uniform();
        const Vec2 u_bsdf(c, d);
        refs.push_back({n, wo, u_light, u_bsdf});

        lanes.count = j + 1;
        set_lane(lanes.p, j, p);
        set_lane(lanes.n, j, n);
        set_lane(lanes.wo, j, wo);
        lanes.u_bsdf[0][j] = u_bsdf.x();
        lanes.u_bsdf[1][j] = u_bsdf.y();
        // Every seventh lane as if the tree had chosen no emitter (a room without lamps).
        const std::optional<mesh::LightChoice> choice =
            j % 7 == 3 ? std::nullopt : lights.choose(p, n, u_light.x());
        lanes.lit[j] = choice ? 1.0f : 0.0f;
        if (!choice) continue;
        const mesh::Emitter& e = lights.emitters()[choice->emitter];
        ASSERT_EQ(e.shape, mesh::Emitter::Shape::triangle);
        set_lane(lanes.e0, j, e.p0);
        set_lane(lanes.e1, j, e.p1);
        set_lane(lanes.e2, j, e.p2);
        set_lane(lanes.e_normal, j, e.normal);
        lanes.e_area[j] = e.area;
        lanes.select[j] = choice->probability;
        lanes.u_light[0][j] = choice->u;
        lanes.u_light[1][j] = u_light.y();
    }
    shade_diffuse_lanes(lanes);

    std::size_t shadows = 0, rejected = 0, scattered = 0;
    for (std::size_t j = 0; j < k_lanes; ++j) {
        const Reference& r = refs[j];
        const Point3 p = lane_vec(lanes.p, j);
        const Point3 origin = radiosity::offset_ray_origin(p, r.n);
        expect_same_bits(lane_vec(lanes.origin, j), origin, "origin", j);

        const std::optional<LightSample> light =
            j % 7 == 3 ? std::nullopt : geometry.sample_light(p, r.n, r.u_light);
        const bool shadow = light && light->direction.dot(r.n) > 0.0f;
        EXPECT_EQ(lanes.shadow[j], shadow ? 1.0f : 0.0f) << "lane " << j;
        // Points above the lamp, or facing away from it, get no shadow ray.
        if (j % 7 != 3 && !shadow) ++rejected;
        if (shadow) {
            ++shadows;
            const Point3 target = radiosity::offset_ray_origin(light->position, light->normal);
            expect_same_bits(lane_vec(lanes.shadow_dir, j), Vec3(target - origin), "shadow ray", j);
            const Rgb f = eval_bsdf_cos(diffuse, r.wo, light->direction, r.n);
            const Rgb f_lane = diffuse.reflectance * lanes.f_scale[j];
            for (int c = 0; c < 3; ++c) expect_same_bits(f_lane[c], f[c], "f cos", j);
            const float weight =
                power_heuristic(light->pdf, bsdf_pdf(diffuse, r.wo, light->direction, r.n));
            expect_same_bits(lanes.light_weight[j], weight / light->pdf, "weight / pdf", j);
            // And against the closed form in double precision.
            const Eigen::Vector3d d = (light->position - p).cast<double>();
            const double cos_i = d.normalized().dot(r.n.cast<double>());
            EXPECT_NEAR(lanes.f_scale[j], cos_i / M_PI, 1e-5) << "lane " << j;
        }

        const std::optional<BsdfSample> s = sample_bsdf(diffuse, r.wo, r.n, r.u_bsdf, 0.0f);
        EXPECT_EQ(lanes.scattered[j], s ? 1.0f : 0.0f) << "lane " << j;
        if (s) {
            ++scattered;
            expect_same_bits(lane_vec(lanes.wi, j), s->wi, "wi", j);
            expect_same_bits(lanes.bsdf_pdf[j], s->pdf, "BSDF pdf", j);
            const Point3 next =
                s->wi.dot(r.n) > 0.0f ? origin : radiosity::offset_ray_origin(p, Vec3(-r.n));
            expect_same_bits(lane_vec(lanes.next_origin, j), next, "next origin", j);
            EXPECT_NEAR(s->wi.norm(), 1.0f, 1e-5f);
        }
    }
    EXPECT_GT(shadows, k_lanes / 4);
    EXPECT_GT(rejected, k_lanes / 10);
    EXPECT_GT(scattered, k_lanes * 9 / 10);
}

}  // namespace
}  // namespace radbake::whitted
