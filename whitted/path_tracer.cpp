#include "whitted/path_tracer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "whitted/bsdf.h"
#include "whitted/camera.h"
#include "whitted/sampler.h"

namespace radbake::whitted {
namespace {

constexpr int k_tile = 16;
/// Bounces always taken before Russian roulette may end a path.
constexpr int k_roulette_start = 5;
/// A safety net for paths Russian roulette cannot end (a closed box of perfect mirrors).
constexpr int k_depth_cap = 1024;

struct RayCounters {
    std::uint64_t closest = 0;
    std::uint64_t shadow = 0;
};

/// Power heuristic with beta = 2 (Veach 1997, eq. 9.13) for the strategy of density a.
float power_heuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return a2 / (a2 + b2);
}

/// One camera path's radiance estimate. `ray.direction` must be unit length.
Rgb trace_path(const SceneGeometry& geometry, radiosity::Ray ray, PixelSampler& sampler,
               int max_depth, RayCounters& counters) {
    Rgb radiance = Rgb::Zero();
    Rgb throughput = Rgb::Ones();
    // Emission found by a specular bounce (or the camera ray) has no competing light sample.
    bool specular_bounce = true;
    float previous_pdf = 0.0f;
    Point3 previous_point = ray.origin;
    for (int depth = 0;; ++depth) {
        ++counters.closest;
        const std::optional<SurfaceHit> hit = geometry.intersect(ray);
        if (!hit) break;
        if (hit->emitter != k_not_emitter && hit->front) {
            const Rgb& emitted = geometry.emitters()[hit->emitter].radiance;
            if (specular_bounce) {
                radiance += throughput * emitted;
            } else {
                const float light = geometry.light_pdf(previous_point, *hit);
                radiance += throughput * emitted * power_heuristic(previous_pdf, light);
            }
        }
        if ((max_depth != k_unlimited_depth && depth >= max_depth) || depth >= k_depth_cap) break;

        // Dimension pairs are always drawn in the same order so that each keeps its meaning
        // across the samples of a pixel: light (choice and point), BSDF, and from the fifth
        // bounce on (Russian roulette, unused).
        const Vec2 u_light = sampler.next_2d();
        const Vec2 u_bsdf = sampler.next_2d();

        const mesh::Material& material = geometry.material(hit->material);
        const Vec3 wo = -ray.direction;
        const Vec3& n = hit->normal;
        const Vec3 n_wo = hit->front ? n : Vec3(-n);
        // Rays leaving on the arriving side (shadow rays, reflections) share one offset origin.
        const Point3 origin_wo = radiosity::offset_ray_origin(hit->position, n_wo);
        if (material.type == mesh::MaterialType::diffuse) {
            const std::optional<LightSample> light = geometry.sample_light(hit->position, u_light);
            if (light && light->direction.dot(n_wo) > 0.0f) {
                const Rgb f = eval_bsdf_cos(material, wo, light->direction, n);
                radiosity::Ray shadow;
                shadow.origin = origin_wo;
                const Point3 target = radiosity::offset_ray_origin(light->position, light->normal);
                shadow.direction = target - shadow.origin;
                shadow.t_far = 1.0f;
                ++counters.shadow;
                if (!geometry.occluded(shadow)) {
                    const float weight =
                        power_heuristic(light->pdf, bsdf_pdf(material, wo, light->direction, n));
                    radiance += throughput * f * light->radiance * (weight / light->pdf);
                }
            }
        }

        const float u_lobe = material.type == mesh::MaterialType::dielectric ? u_bsdf.x() : 0.0f;
        const std::optional<BsdfSample> scattered = sample_bsdf(material, wo, n, u_bsdf, u_lobe);
        if (!scattered) break;
        throughput *= scattered->weight;
        if (!(throughput.maxCoeff() > 0.0f)) break;
        specular_bounce = scattered->specular;
        previous_pdf = scattered->pdf;
        previous_point = hit->position;
        ray.origin = scattered->wi.dot(n_wo) > 0.0f
                         ? origin_wo
                         : radiosity::offset_ray_origin(hit->position, Vec3(-n_wo));
        ray.direction = scattered->wi;
        ray.t_near = 0.0f;
        ray.t_far = radiosity::k_infinity;

        if (depth + 1 >= k_roulette_start) {
            const float u_roulette = sampler.next_1d();
            const float survive = std::min(1.0f, throughput.maxCoeff());
            if (u_roulette >= survive) break;
            throughput /= survive;
        }
    }
    return radiance;
}

void check_options(const RenderOptions& options) {
    if (options.samples_per_pixel < 1) {
        throw InputError("--spp: must be at least 1 (got " +
                         std::to_string(options.samples_per_pixel) + ")");
    }
    if (options.width < 0 || options.height < 0) {
        throw InputError("--width/--height: must be positive");
    }
    if (options.max_depth < k_unlimited_depth) {
        throw InputError("--max-depth: must be 0 or more (got " +
                         std::to_string(options.max_depth) + ")");
    }
}

}  // namespace

PathTraceResult path_trace_with_stats(const SceneGeometry& geometry, const RenderOptions& options,
                                      const ProgressFn& progress) {
    check_options(options);
    mesh::Camera camera_record = geometry.scene().camera;
    if (options.width > 0) camera_record.width = options.width;
    if (options.height > 0) camera_record.height = options.height;
    const PinholeCamera camera(camera_record);
    const int width = camera.width(), height = camera.height();
    const auto start = std::chrono::steady_clock::now();

    const int tiles_x = (width + k_tile - 1) / k_tile;
    const int tiles_y = (height + k_tile - 1) / k_tile;
    const int tile_count = tiles_x * tiles_y;
    const int spp = options.samples_per_pixel;
    // Samples are taken in passes so that progress can be reported between them from this
    // thread; each pixel still sums its samples in index order.
    const int passes = std::min(spp, 64);
    std::vector<double> sums(static_cast<std::size_t>(width) * height * 3, 0.0);
    std::vector<RayCounters> tile_counters(static_cast<std::size_t>(tile_count));
    const std::uint64_t total = static_cast<std::uint64_t>(width) * height * spp;
    if (progress) progress("path tracing", 0, total);

    for (int pass = 0; pass < passes; ++pass) {
        const int s_begin = static_cast<int>(static_cast<long long>(spp) * pass / passes);
        const int s_end = static_cast<int>(static_cast<long long>(spp) * (pass + 1) / passes);
        tbb::parallel_for(
            tbb::blocked_range<int>(0, tile_count, 1),
            [&](const tbb::blocked_range<int>& range) {
                radiosity::prepare_thread_for_rays();
                for (int tile = range.begin(); tile != range.end(); ++tile) {
                    RayCounters& counters = tile_counters[static_cast<std::size_t>(tile)];
                    const int x0 = (tile % tiles_x) * k_tile, y0 = (tile / tiles_x) * k_tile;
                    const int x1 = std::min(x0 + k_tile, width), y1 = std::min(y0 + k_tile, height);
                    for (int y = y0; y < y1; ++y) {
                        for (int x = x0; x < x1; ++x) {
                            const auto pixel = static_cast<std::uint32_t>(y * width + x);
                            double* sum = &sums[3 * static_cast<std::size_t>(pixel)];
                            const PixelStream stream(options.sampler, options.seed, pixel);
                            for (int s = s_begin; s < s_end; ++s) {
                                PixelSampler sampler(stream, static_cast<std::uint32_t>(s));
                                const Vec2 u = sampler.next_2d();
                                const radiosity::Ray ray = camera.generate_ray(
                                    static_cast<float>(x) + u.x(), static_cast<float>(y) + u.y());
                                const Rgb l =
                                    trace_path(geometry, ray, sampler, options.max_depth, counters);
                                for (int c = 0; c < 3; ++c) sum[c] += l[c];
                            }
                        }
                    }
                }
            },
            tbb::simple_partitioner());
        if (progress) {
            progress("path tracing", static_cast<std::uint64_t>(width) * height * s_end, total);
        }
    }

    PathTraceResult result;
    result.image = Image(width, height);
    const double inv_spp = 1.0 / spp;
    for (std::size_t p = 0; p < result.image.pixels.size(); ++p) {
        for (int c = 0; c < 3; ++c) {
            result.image.pixels[p][c] = static_cast<float>(sums[3 * p + c] * inv_spp);
        }
    }
    result.stats.samples = total;
    for (const RayCounters& c : tile_counters) {
        result.stats.closest_rays += c.closest;
        result.stats.shadow_rays += c.shadow;
    }
    result.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

Image path_trace(const mesh::Scene& scene, const RenderOptions& options,
                 const ProgressFn& progress) {
    check_options(options);
    const SceneGeometry geometry(scene);
    return path_trace_with_stats(geometry, options, progress).image;
}

}  // namespace radbake::whitted
