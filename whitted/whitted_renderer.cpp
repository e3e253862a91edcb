#include "whitted/whitted_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "mesh/emitters.h"
#include "mesh/errors.h"
#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/ray_scene.h"
#include "radiosity/specular_geometry.h"
#include "whitted/bsdf.h"
#include "whitted/camera.h"
#include "whitted/film.h"
#include "whitted/ray_differential.h"
#include "whitted/sampler.h"
#include "whitted/tiles.h"

namespace radbake::whitted {
namespace {

/// Branches of the glass ray tree whose weight falls below this are dropped: after a few
/// internal reflections (R ~ 0.04 each) they carry no visible radiance.
constexpr float k_min_branch_weight = 1e-4f;
/// rho and L_e where a ray meets a patch: the textures' values there, or the patch's own.
struct PatchShading {
    Rgb reflectance;
    Rgb emitted;  ///< L_e of the front side
    /// rho(texel) / rho(patch) per channel (1 where untextured): scales the baked reflected
    /// radiance to show texture detail (docs/textures.md, "the bake").
    Rgb ratio = Rgb::Ones();
    bool textured = false;
};

/// Which per-hit random streams a shading call draws from: the pixel, its sample index, and a
/// counter of diffuse hits along the sample's ray tree (fixed by the tree, so deterministic).
struct SampleKey {
    std::uint64_t seed;
    std::uint32_t pixel;
    std::uint32_t sample;
    std::uint32_t hit_counter = 0;
};

struct TileCounters {
    std::uint64_t rays = 0, shadow_rays = 0;
};

}  // namespace

struct WhittedRenderer::Impl {
    const mesh::Scene* scene;
    const radiosity::Bake* bake;
    /// The bake's patches plus the scene's mirror and glass (prim_id of a patch hit = patch).
    radiosity::PatchRayScene geometry;
    mesh::EmitterSet lights;

    Impl(const mesh::Scene& s, const radiosity::Bake& b);

    Rgb trace(const radiosity::Ray& ray, const RayDifferential& differential, int depth,
              float weight, bool first_diffuse, bool after_specular, const WhittedOptions& o,
              SampleKey& key, TileCounters& counters) const;
    Rgb shade_patch(const radiosity::Hit& hit, const radiosity::Ray& ray,
                    const RayDifferential& differential, bool first_diffuse, bool after_specular,
                    const WhittedOptions& o, SampleKey& key, TileCounters& counters,
                    int depth) const;
    PatchShading patch_shading(const mesh::Patch& patch, const Point3& x, const Vec3& normal,
                               const RayDifferential& differential, const WhittedOptions& o) const;
    Rgb baked_radiance(std::uint32_t patch, bool front, float u, float v, bool indirect_only,
                       const WhittedOptions& o) const;
    Rgb direct_light(const Point3& x, const Vec3& n, const Rgb& reflectance,
                     const WhittedOptions& o, const SampleKey& key, TileCounters& counters) const;
};

WhittedRenderer::Impl::Impl(const mesh::Scene& s, const radiosity::Bake& b)
    : scene(&s), bake(&b), geometry(s, b.patches), lights(s) {}

Rgb WhittedRenderer::Impl::baked_radiance(std::uint32_t patch, bool front, float u, float v,
                                          bool indirect_only, const WhittedOptions& o) const {
    if (o.shading == BakeShading::flat) {
        const std::size_t unknown = 2 * static_cast<std::size_t>(patch) + (front ? 0 : 1);
        const Rgb& b = indirect_only ? bake->indirect[unknown] : bake->radiosity[unknown];
        return b * k_inv_pi;
    }
    return radiosity::interpolate_radiance(bake->vertices, patch, front ? 0 : 1, u, v,
                                           indirect_only);
}

Rgb WhittedRenderer::Impl::direct_light(const Point3& x, const Vec3& n, const Rgb& reflectance,
                                        const WhittedOptions& o, const SampleKey& key,
                                        TileCounters& counters) const {
    if (lights.empty()) return Rgb::Zero();
    const Point3 origin = radiosity::offset_ray_origin(x, n);
    const int count = o.light_samples;
    // One Owen-scrambled Sobol' stream per (pixel, diffuse hit): its points over all pixel
    // samples and light samples stratify the light's area (and the choice between emitters).
    const std::uint64_t stream = hash_key(key.seed ^ 0x6c696768ull, key.pixel, key.hit_counter);
    Rgb sum = Rgb::Zero();
    for (int k = 0; k < count; ++k) {
        const Vec2 u =
            scrambled_sobol_2d(key.sample * static_cast<std::uint32_t>(count) + k, stream);
        const std::optional<mesh::LightSample> light = lights.sample(x, n, u, o.texture_filter);
        if (!light) continue;
        const float cos_x = light->direction.dot(n);
        if (cos_x <= 0) continue;
        radiosity::Ray shadow;
        shadow.origin = origin;
        shadow.direction = light->position - origin;
        shadow.t_far = radiosity::k_shadow_t_far;
        ++counters.shadow_rays;
        if (geometry.rays.occluded(shadow)) continue;
        sum += light->radiance * (cos_x / light->pdf);
    }
    return reflectance * k_inv_pi * sum / static_cast<float>(count);
}

PatchShading WhittedRenderer::Impl::patch_shading(const mesh::Patch& patch, const Point3& x,
                                                  const Vec3& normal,
                                                  const RayDifferential& differential,
                                                  const WhittedOptions& o) const {
    PatchShading shading{patch.reflectance, patch.emittance * k_inv_pi};
    const mesh::Material& material = scene->materials[patch.material];
    if (!material.is_textured()) return shading;
    shading.textured = true;
    // The patch's point on its input surface: the source triangle (patches lie in its plane)
    // or the sphere it tessellates. Remeshed patches have no known source and stay flat.
    mesh::UvFootprint footprint;
    const std::optional<OffsetPoints> offsets = offset_points(differential, x, normal);
    if (patch.object < scene->meshes.size()) {
        if (patch.source_face == mesh::k_unknown_source_face) return shading;
        footprint = triangle_footprint(scene->meshes[patch.object], patch.source_face, x, offsets);
    } else {
        const mesh::Sphere& sphere = scene->spheres[patch.object - scene->meshes.size()];
        footprint = sphere_footprint(sphere, x, offsets);
    }
    if (material.reflectance_map) {
        shading.reflectance = material.reflectance_map.value(footprint, o.texture_filter);
        shading.ratio = (patch.reflectance > 0.0f)
                            .select(shading.reflectance / patch.reflectance.max(1e-30f), 0.0f);
    }
    if (material.emission_map) {
        shading.emitted = material.emission_map.value(footprint, o.texture_filter);
    }
    return shading;
}

Rgb WhittedRenderer::Impl::shade_patch(const radiosity::Hit& hit, const radiosity::Ray& ray,
                                       const RayDifferential& differential, bool first_diffuse,
                                       bool after_specular, const WhittedOptions& o, SampleKey& key,
                                       TileCounters& counters, int depth) const {
    const std::uint32_t patch_id = hit.prim_id;
    const mesh::Patch& patch = bake->patches.patches[patch_id];
    const bool front = ray.direction.dot(hit.normal) < 0.0f;
    const Point3 x = geometry.hit_position(bake->patches, hit);
    const PatchShading shading = patch_shading(patch, x, hit.normal, differential, o);
    // Baked radiance with texture detail: its reflected part scaled by rho(texel) / rho(patch),
    // the patch's mean emission replaced by the texture's at the point.
    auto detailed = [&](const Rgb& baked) {
        if (!shading.textured) return baked;
        if (!front) return Rgb(baked * shading.ratio);
        const Rgb patch_emitted = patch.emittance * k_inv_pi;
        return Rgb((baked - patch_emitted).max(0.0f) * shading.ratio + shading.emitted);
    };
    if (o.gi == GiMode::baked || (o.gi == GiMode::lightmap && !front)) {
        return detailed(baked_radiance(patch_id, front, hit.u, hit.v, false, o));
    }
    if (o.gi == GiMode::lightmap) {
        return detailed(
            radiosity::lightmap_radiance(*o.lightmap, bake->patches, patch_id, hit.u, hit.v));
    }
    if (!first_diffuse) {
        // A gather ray's hit: the light this surface reflects, from the bake. Emission seen
        // directly is the direct term's; seen through mirrors or glass nothing else counts it.
        Rgb l = detailed(baked_radiance(patch_id, front, hit.u, hit.v, false, o));
        if (front && !after_specular) l = (l - shading.emitted).max(0.0f);
        return l;
    }
    const Vec3 n = front ? Vec3(hit.normal) : Vec3(-hit.normal);
    Rgb l = front ? shading.emitted : Rgb(Rgb::Zero());
    l += direct_light(x, n, shading.reflectance, o, key, counters);
    if (o.gi == GiMode::direct_baked) {
        l += baked_radiance(patch_id, front, hit.u, hit.v, true, o) * shading.ratio;
    } else {
        // Final gather: cosine-weighted directions, so each carries rho * L_reflected.
        const Frame frame = Frame::from_normal(n);
        const std::uint64_t stream = hash_key(key.seed ^ 0x67617468ull, key.pixel, key.hit_counter);
        const Point3 origin = radiosity::offset_ray_origin(x, n);
        Rgb sum = Rgb::Zero();
        const int count = o.gather_samples;
        SampleKey inner = key;
        for (int k = 0; k < count; ++k) {
            const Vec2 u =
                scrambled_sobol_2d(key.sample * static_cast<std::uint32_t>(count) + k, stream);
            radiosity::Ray gather;
            gather.origin = origin;
            gather.direction = frame.to_world(sample_cosine_hemisphere(u));
            sum += trace(gather, RayDifferential{}, depth, 1.0f, false, false, o, inner, counters);
        }
        l += shading.reflectance * sum / static_cast<float>(count);
    }
    ++key.hit_counter;
    return l;
}

Rgb WhittedRenderer::Impl::trace(const radiosity::Ray& ray, const RayDifferential& differential,
                                 int depth, float weight, bool first_diffuse, bool after_specular,
                                 const WhittedOptions& o, SampleKey& key,
                                 TileCounters& counters) const {
    ++counters.rays;
    const radiosity::Hit hit = geometry.rays.intersect(ray);
    // A ray that leaves the scene sees the sky; in a gather that is light the bake's direct
    // term does not hold (the sky is part of its indirect light, docs/sky.md).
    if (!hit.valid()) return scene->sky.radiance_from(ray.direction.normalized());
    if (hit.geom_id == radiosity::k_patch_geom) {
        return shade_patch(hit, ray, differential, first_diffuse, after_specular, o, key, counters,
                           depth);
    }
    if (depth >= o.max_depth) return Rgb::Zero();
    const mesh::Material& material = *geometry.specular_material(hit);
    const Point3 x = geometry.hit_position(bake->patches, hit);
    const Vec3 wo = -ray.direction.normalized();
    const bool front = wo.dot(hit.normal) > 0.0f;
    const Vec3 n = front ? Vec3(hit.normal) : Vec3(-hit.normal);
    radiosity::Ray reflected;
    reflected.origin = radiosity::offset_ray_origin(x, n);
    reflected.direction = reflect(wo, n);
    if (material.type == mesh::MaterialType::mirror) {
        const float w = weight * material.reflectance.maxCoeff();
        if (w < k_min_branch_weight) return Rgb::Zero();
        return material.reflectance * trace(reflected, reflect_differential(differential, x, n),
                                            depth + 1, w, first_diffuse, true, o, key, counters);
    }
    // Smooth dielectric: exterior index 1, interior material.ior; the front side is outside.
    const float eta = front ? material.ior : 1.0f / material.ior;
    const float cos_i = std::clamp(wo.dot(n), 0.0f, 1.0f);
    const float r = o.fresnel == FresnelMode::exact ? fresnel_dielectric(cos_i, eta)
                                                    : fresnel_schlick(cos_i, eta);
    Rgb l = Rgb::Zero();
    if (weight * r >= k_min_branch_weight) {
        l += r * trace(reflected, reflect_differential(differential, x, n), depth + 1, weight * r,
                       first_diffuse, true, o, key, counters);
    }
    const float t = 1.0f - r;
    if (weight * t >= k_min_branch_weight) {
        if (const std::optional<Vec3> refracted = refract(wo, n, eta)) {
            radiosity::Ray transmitted;
            transmitted.origin = radiosity::offset_ray_origin(x, -n);
            transmitted.direction = *refracted;
            l += t * trace(transmitted, refract_differential(differential, x, n, eta), depth + 1,
                           weight * t, first_diffuse, true, o, key, counters);
        }
    }
    return l;
}

void check_bake_matches(const mesh::Scene& scene, const radiosity::Bake& bake,
                        std::string_view bake_name) {
    const std::string message = "bake " + std::string(bake_name) + " was made for another scene";
    if (bake.scene_hash != scene.content_hash()) {
        throw InputError(message + " (scene hash differs; re-run radbake bake)");
    }
    const std::size_t patches = bake.patches.patches.size();
    const radiosity::VertexRadiance& vr = bake.vertices;
    const std::size_t shading_vertices = vr.positions.size();
    if (bake.radiosity.size() != 2 * patches || bake.indirect.size() != 2 * patches ||
        vr.corners.size() != patches || vr.radiance_front.size() != shading_vertices ||
        vr.radiance_back.size() != shading_vertices ||
        vr.indirect_front.size() != shading_vertices ||
        vr.indirect_back.size() != shading_vertices) {
        throw InputError(message + " (patch count differs from its radiosity arrays)");
    }
    const std::size_t objects = scene.meshes.size() + scene.spheres.size();
    for (std::size_t i = 0; i < patches; ++i) {
        const mesh::Patch& p = bake.patches.patches[i];
        bool bad = p.material >= scene.materials.size() || p.object >= objects;
        for (std::uint32_t v : p.vertices) bad = bad || v >= bake.patches.positions.size();
        for (std::uint32_t c : vr.corners[i]) bad = bad || c >= shading_vertices;
        if (!bad && scene.materials[p.material].type != mesh::MaterialType::diffuse) bad = true;
        if (bad) throw InputError(message + " (patch " + std::to_string(i) + " does not fit)");
    }
}

WhittedRenderer::WhittedRenderer(const mesh::Scene& scene, const radiosity::Bake& bake) {
    check_bake_matches(scene, bake, "bake");
    m_impl = std::make_unique<Impl>(scene, bake);
}
WhittedRenderer::~WhittedRenderer() = default;
WhittedRenderer::WhittedRenderer(WhittedRenderer&&) noexcept = default;
WhittedRenderer& WhittedRenderer::operator=(WhittedRenderer&&) noexcept = default;

Image WhittedRenderer::render(const WhittedOptions& options, const ProgressFn& progress) const {
    return render_with_stats(options, progress).image;
}

WhittedResult WhittedRenderer::render_with_stats(const WhittedOptions& o,
                                                 const ProgressFn& progress) const {
    check_image_options(o.samples_per_pixel, o.width, o.height);
    if (o.max_depth < 0) throw InputError("max depth must be 0 or more");
    if (o.light_samples < 1) throw InputError("light samples must be at least 1");
    if (o.gather_samples < 1) throw InputError("gather samples must be at least 1");
    if (o.gi == GiMode::lightmap && (!o.lightmap || o.lightmap->atlas.patch_chart.size() !=
                                                        m_impl->bake->patches.patches.size()))
        throw InputError("gi mode lightmap needs the bake's lightmap (bake with a lightmap)");
    const Camera camera = image_camera(m_impl->scene->camera, o.width, o.height);
    const int w = camera.width(), h = camera.height();
    const TileGrid grid(w, h);
    const int spp = o.samples_per_pixel;

    WhittedResult result;
    Film film(w, h, PixelFilter(o.pixel_filter));
    std::vector<TileCounters> counters(static_cast<std::size_t>(grid.count()));
    // Ray differentials only serve texture lookups; without textures every ray skips them.
    const bool footprints = m_impl->scene->has_textures();
    const auto start = std::chrono::steady_clock::now();
    struct NoScratch {};
    grid.run<NoScratch>(
        film, spp, grid.progress_passes(spp), "whitted", progress,
        [&](NoScratch&, int tile, const TileRect& r, int s_begin, int s_end, FilmTile& film_tile) {
            TileCounters& c = counters[static_cast<std::size_t>(tile)];
            for (int y = r.y0; y < r.y1; ++y) {
                for (int x = r.x0; x < r.x1; ++x) {
                    const auto pixel = static_cast<std::uint32_t>(y * w + x);
                    // The path tracer's pixel sampler: the film offset, then the lens point.
                    PixelStream stream(SamplerKind::sobol, o.seed, pixel);
                    for (int s = s_begin; s < s_end; ++s) {
                        PixelSampler sampler(stream, static_cast<std::uint32_t>(s));
                        const CameraSample cs = camera_sample(sampler, camera.needs_lens_sample());
                        const Vec2& u = cs.film;
                        const Vec2& u_lens = cs.lens;
                        const float px = static_cast<float>(x) + u.x();
                        const float py = static_cast<float>(y) + u.y();
                        const radiosity::Ray ray = camera.generate_ray(px, py, u_lens);
                        const RayDifferential differential =
                            footprints ? camera_differential(camera, px, py, u_lens)
                                       : RayDifferential{};
                        SampleKey key{o.seed, pixel, static_cast<std::uint32_t>(s)};
                        film_tile.add_sample(
                            x, y, u,
                            m_impl->trace(ray, differential, 0, 1.0f, true, false, o, key, c));
                    }
                }
            }
        });
    result.image = film.resolve();
    result.stats.seconds = seconds_since(start);
    result.stats.camera_rays = static_cast<std::uint64_t>(w) * h * spp;
    for (const TileCounters& c : counters) {
        result.stats.rays += c.rays;
        result.stats.shadow_rays += c.shadow_rays;
    }
    return result;
}

Image render_whitted(const mesh::Scene& scene, const radiosity::Bake& bake,
                     const WhittedOptions& options, const ProgressFn& progress) {
    return WhittedRenderer(scene, bake).render(options, progress);
}

}  // namespace radbake::whitted
