#include "whitted/path_tracer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <span>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "whitted/bsdf.h"
#include "whitted/camera.h"
#include "whitted/diffuse_lanes.h"
#include "whitted/film.h"
#include "whitted/sampler.h"
#include "whitted/tiles.h"

namespace radbake::whitted {
namespace {

/// Paths traced together in one wave (trace_wave): enough to fill Embree's packets
/// while most paths live. 256, 2048 and 4096 were slower (docs/path-tracer.md).
constexpr int k_wave_paths = 1024;
/// Bounces always taken before Russian roulette may end a path.
constexpr int k_roulette_start = 3;
/// Russian roulette plays only paths whose throughput (largest channel) has fallen below this
/// value, and a survivor goes on with exactly this throughput: a weight window that ends the
/// paths that carry little and leaves the others alone. Measured on the Cornell box
/// (docs/path-tracer.md): relMSE x time is 17% lower than with a threshold of 1 from bounce 5.
constexpr float k_roulette_threshold = 1.0f / 3.0f;
/// A safety net for paths Russian roulette cannot end (a closed box of perfect mirrors).
constexpr int k_depth_cap = 1024;

struct RayCounters {
    std::uint64_t closest = 0;
    std::uint64_t shadow = 0;
};

/// One camera path in flight: the ray it traces next and what it has gathered so far.
struct Path {
    Path(PixelStream& stream, std::uint32_t sample) : sampler(stream, sample) {}

    radiosity::Ray ray;               ///< unit direction
    Vec2 film_offset = Vec2::Zero();  ///< where in its pixel the camera ray starts, in [0, 1)^2
    Rgb throughput = Rgb::Ones();
    Rgb radiance = Rgb::Zero();
    /// Emission found by a specular bounce (or the camera ray) has no competing light sample.
    bool specular_bounce = true;
    float previous_pdf = 0.0f;
    Point3 previous_point = Point3::Zero();
    Vec3 previous_normal = Vec3::Zero();  ///< the receiving side's normal at previous_point
    /// Offset rays of the camera ray, followed through mirrors and glass; invalid after a
    /// diffuse bounce, where textures are looked up with no footprint (docs/textures.md).
    RayDifferential differential;
    int depth = 0;  ///< scattering events so far
    /// The pair of the last bounce's BSDF sample when the next bounce's joins it (joins_bsdf).
    std::uint32_t bsdf_partner = 0;
    PixelSampler sampler;
};

/// The Sobol' scramble seeds of a tile's pixels as arrays per dimension pair, filled from the
/// pixels' streams on first use, for scrambled_sobol_2d_grid.
class TileSeeds {
public:
    void reset(std::span<PixelStream> streams) {
        m_streams = streams;
        m_filled = 0;
    }
    /// The seeds of pair `pair` < PixelStream::k_sobol_pairs, one per pixel of the tile.
    const SobolSeedArrays& pair(std::uint32_t pair) {
        while (m_filled <= pair) {
            SobolSeedArrays& table = m_pairs[m_filled];
            table.resize(m_streams.size());
            for (std::size_t p = 0; p < m_streams.size(); ++p) {
                const SobolSeeds& s = m_streams[p].pair_seeds(m_filled);
                table.shuffle[p] = s.shuffle;
                table.x[p] = s.x;
                table.y[p] = s.y;
            }
            ++m_filled;
        }
        return m_pairs[pair];
    }

private:
    std::span<PixelStream> m_streams;
    std::array<SobolSeedArrays, PixelStream::k_sobol_pairs> m_pairs;
    std::uint32_t m_filled = 0;
};

/// A shadow ray's path and what that path gains when nothing blocks the ray.
struct ShadowQuery {
    std::uint32_t path;
    Rgb contribution;
};

/// The numbers one scattering event uses, in the order they are drawn: light (choice and point),
/// BSDF, the sky's sample (scenes with a sky map or constant sky only), and Russian roulette's,
/// which is drawn ahead only when the Sobol' pairs allow (has_roulette).
struct BounceNumbers {
    Vec2 light, bsdf, sky;
    float roulette = 0.0f;
    bool has_roulette = false;
    /// Whether the light tree's choice for `light` is in WaveDraws (chosen there).
    bool has_choice = false;
};

/// The numbers of one bounce for every path of a wave, drawn together by vector loops
/// (scrambled_sobol_2d_grid) while most of the wave's paths live; then one at a time.
struct WaveDraws {
    static constexpr std::uint32_t k_max_pairs = 4;  // light, BSDF, sky, roulette
    bool drawn = false;
    std::uint32_t pair = 0;     ///< the first pair drawn: each path's next one
    std::uint32_t pairs = 0;    ///< pairs a bounce uses up before roulette's: 2, or 3 with a sky
    bool joined = false;        ///< whether the BSDF pair is joined to an earlier one (joins_bsdf)
    std::uint32_t partner = 0;  ///< that earlier pair
    std::array<std::vector<float>, k_max_pairs> x, y;  ///< per pair, indexed by path
    /// With a single lamp the light tree's choice goes by the light pair's x alone, and is made
    /// for the whole wave at once (LightTree::choose_in_single_lamp); indexed by path.
    bool chosen = false;
    std::vector<std::uint32_t> emitter;
    std::vector<float> probability, stretched;
};

/// What scatter needs of a hit beyond the hit itself: its material and texture footprint.
struct ShadingPoint {
    const mesh::Material* material;
    mesh::UvFootprint footprint;
};

/// What the second pass of a wave step does with a live path (trace_wave).
struct BounceStep {
    enum class Kind : std::uint8_t {
        ended,   ///< the path ends at this hit, or left the scene
        scalar,  ///< scatter takes the event on: `index` into WaveBuffers::scalar_steps
        lane,    ///< a diffuse lane: `index` into DiffuseLanes and WaveBuffers::lane_steps
    };
    Kind kind = Kind::ended;
    std::uint32_t index = 0;
};

/// A hit that scatter shades, kept from the first pass to the second.
struct ScalarStep {
    SurfaceHit hit;
    ShadingPoint point;
    BounceNumbers numbers;
};

/// What the second pass needs of a diffuse lane beside the lane's arrays.
struct LaneStep {
    Rgb reflectance;                ///< rho at the hit
    const Rgb* radiance = nullptr;  ///< the chosen emitter's L_e
    float roulette = 0.0f;          ///< BounceNumbers::roulette and has_roulette
    bool has_roulette = false;
};

/// Ray and result buffers of one wave, reused from step to step.
struct WaveBuffers {
    std::vector<std::uint32_t> active, next;
    std::vector<radiosity::Ray> rays, shadow_rays;
    std::vector<radiosity::Hit> hits;
    std::vector<ShadowQuery> shadow_queries;
    /// Shadow rays queued this step: the first entries of shadow_rays and shadow_queries, which
    /// have room for two per path (a light sample's and a sky sample's).
    std::size_t shadow_count = 0;
    std::vector<std::uint8_t> occluded;
    /// The wave's sample indices, bit-reversed. Its paths are its tile's pixels at these
    /// samples, sample-major: path i is pixel i % P of the tile (P pixels) at sample i / P.
    std::vector<std::uint32_t> reversed_samples;
    TileSeeds seeds;                    ///< of the tile whose samples the wave traces
    std::vector<float> film_x, film_y;  ///< the camera samples' film offsets (draw_film_offsets)
    WaveDraws draws;
    /// Per active path, for the step at hand; the steps scatter shades, and the lanes'.
    std::vector<BounceStep> steps;
    std::vector<ScalarStep> scalar_steps;
    std::vector<LaneStep> lane_steps;
    DiffuseLanes lanes;
};

/// Makes `v` at least `n` long; it never shrinks.
template <class T>
void grow_to(std::vector<T>& v, std::size_t n) {
    if (v.size() < n) v.resize(n);
}

/// Whether the BSDF sample of path's next bounce is joined to the last bounce's as one 4D
/// Sobol' point (PixelSampler::next_2d_joined): the second, fourth, ... bounces' are, so that
/// the first two bounces' directions are stratified together, as are the third and fourth's. On
/// the Cornell box most of the error is in paths of three or more bounces, and the joined draws
/// lower relMSE by a tenth for 2% more time (docs/benchmarks.md, "Where the error is").
bool joins_bsdf(const Path& path) { return path.depth % 2 == 1; }

/// Draws the numbers of the next bounce for the whole wave at once when that pays: with the
/// Sobol' sampler, at least an eighth of the wave alive, and the pairs still Sobol' pairs. All
/// live paths of a wave have drawn the same number of pairs (each bounce draws the same ones),
/// so they share draws.pair; bounce_numbers checks it path by path. Dead paths' lanes are
/// computed and never read, which costs less than gathering the live ones.
void draw_wave(std::span<Path> paths, std::span<const std::uint32_t> active, bool sky, bool batch,
               const mesh::LightTree& lights, WaveBuffers& buffers) {
    WaveDraws& draws = buffers.draws;
    draws.pairs = sky ? 3 : 2;
    const PixelSampler& first = paths[active.front()].sampler;
    draws.drawn = batch && 8 * active.size() >= paths.size() && first.sobol_ahead(draws.pairs + 1);
    draws.chosen = false;
    if (!draws.drawn) return;
    draws.pair = first.pair_index();
    draws.joined = joins_bsdf(paths[active.front()]);
    draws.partner = paths[active.front()].bsdf_partner;
    for (std::uint32_t j = 0; j <= draws.pairs; ++j) {
        grow_to(draws.x[j], paths.size());
        grow_to(draws.y[j], paths.size());
        const SobolSeedArrays& seeds = buffers.seeds.pair(draws.pair + j);
        if (j == 1 && draws.joined) {  // the BSDF pair
            scrambled_sobol_upper_grid(buffers.seeds.pair(draws.partner), seeds,
                                       buffers.reversed_samples, draws.x[j], draws.y[j]);
        } else {
            scrambled_sobol_2d_grid(seeds, buffers.reversed_samples, draws.x[j], draws.y[j]);
        }
    }
    draws.chosen = lights.single_lamp();
    if (!draws.chosen) return;
    grow_to(draws.emitter, paths.size());
    grow_to(draws.probability, paths.size());
    grow_to(draws.stretched, paths.size());
    const std::size_t n = paths.size();
    lights.choose_in_single_lamp(
        std::span<const float>(draws.x[0].data(), n), std::span(draws.emitter.data(), n),
        std::span(draws.probability.data(), n), std::span(draws.stretched.data(), n));
}

/// The film offsets of a whole wave's camera samples by one vector loop, when camera_sample
/// would draw them as the first Sobol' pair with no lens point: the wave's paths are its tile's
/// pixels (`tile_pixels` of them) at buffers.reversed_samples, sample-major. Returns false
/// when each path must draw its own camera sample.
bool draw_film_offsets(WaveBuffers& buffers, SamplerKind sampler, bool lens, int tile_pixels) {
    if (sampler != SamplerKind::sobol || lens) return false;
    const std::size_t n = buffers.reversed_samples.size() * static_cast<std::size_t>(tile_pixels);
    grow_to(buffers.film_x, n);
    grow_to(buffers.film_y, n);
    scrambled_sobol_2d_grid(buffers.seeds.pair(0), buffers.reversed_samples,
                            std::span<float>(buffers.film_x.data(), n),
                            std::span<float>(buffers.film_y.data(), n));
    return true;
}

/// The numbers of path `index`'s next scattering event, as scatter would draw them itself:
/// the same pairs of its sampler, so the same values. A path that ends before it scatters has
/// used up numbers it never needed, which changes nothing after it.
BounceNumbers bounce_numbers(Path& path, std::uint32_t index, const WaveDraws& draws, bool sky) {
    BounceNumbers u;
    PixelSampler& sampler = path.sampler;
    const bool joined = joins_bsdf(path);
    if (draws.drawn && sampler.pair_index() == draws.pair && joined == draws.joined &&
        (!joined || path.bsdf_partner == draws.partner)) {
        if (!joined) path.bsdf_partner = draws.pair + 1;
        u.light = Vec2(draws.x[0][index], draws.y[0][index]);
        u.bsdf = Vec2(draws.x[1][index], draws.y[1][index]);
        u.sky = sky ? Vec2(draws.x[2][index], draws.y[2][index]) : Vec2(0.5f, 0.5f);
        u.roulette = draws.x[draws.pairs][index];
        u.has_roulette = true;
        u.has_choice = draws.chosen;
        sampler.skip(draws.pairs);
        return u;
    }
    u.light = sampler.next_2d();
    if (joined) {
        u.bsdf = sampler.next_2d_joined(path.bsdf_partner);
    } else {
        path.bsdf_partner = sampler.pair_index();
        u.bsdf = sampler.next_2d();
    }
    u.sky = sky ? sampler.next_2d() : Vec2(0.5f, 0.5f);
    return u;
}

/// The first part of a scattering event of `path` at `hit`: adds the emission found there
/// (with the MIS weight of the BSDF sample that found it). Returns false when the path ends
/// here, at its depth limit; otherwise scatter or the diffuse lanes take the event on.
bool add_emission(const SceneGeometry& geometry, const SurfaceHit& hit, int max_depth, Path& path,
                  ShadingPoint& point) {
    const mesh::Material& material = geometry.material(hit.material);
    point.material = &material;
    if (material.is_textured()) {
        point.footprint =
            geometry.footprint(hit, offset_points(path.differential, hit.position, hit.normal));
    }
    if (hit.emitter != k_not_emitter && hit.front) {
        const Rgb emitted = geometry.emitted_radiance(hit, point.footprint);
        if (path.specular_bounce) {
            path.radiance += path.throughput * emitted;
        } else {
            const float light = geometry.light_pdf(path.previous_point, path.previous_normal, hit);
            path.radiance += path.throughput * emitted * power_heuristic(path.previous_pdf, light);
        }
    }
    const int depth = path.depth;
    return !((max_depth != k_unlimited_depth && depth >= max_depth) || depth >= k_depth_cap);
}

/// Russian roulette after a bounce has set the path's new throughput and depth, with the value
/// bounce_numbers drew ahead (`drawn`, when `has_drawn`) or the sampler's next. Returns false
/// when the path ends.
bool play_roulette(float drawn, bool has_drawn, Path& path) {
    if (path.depth < k_roulette_start) return true;
    float u_roulette = drawn;
    if (has_drawn) {
        path.sampler.skip(1);
    } else {
        u_roulette = path.sampler.next_1d();
    }
    const float survive =
        std::min(1.0f, path.throughput.maxCoeff() * (1.0f / k_roulette_threshold));
    if (u_roulette >= survive) return false;
    path.throughput *= 1.0f / survive;
    return true;
}

/// Queues a shadow ray from `origin` along `direction` up to `t_far`, which adds `contribution`
/// to path `index` when nothing blocks it.
void queue_shadow_ray(WaveBuffers& buffers, std::uint32_t index, const Point3& origin,
                      const Vec3& direction, float t_far, const Rgb& contribution) {
    const std::size_t q = buffers.shadow_count++;
    radiosity::Ray& shadow = buffers.shadow_rays[q];
    shadow.origin = origin;
    shadow.direction = direction;
    shadow.t_near = 0.0f;
    shadow.t_far = t_far;
    buffers.shadow_queries[q] = {index, contribution};
}

/// The end of every scattering event that goes on: the sampled direction `wi` (BSDF weight
/// `weight`, density `pdf`) from `point`, whose normal on the arriving side is `n_wo`, as the
/// path's next ray from `origin`, then Russian roulette. The caller has updated the ray
/// differential. Returns false when the path ends here.
bool follow_bounce(Path& path, const Rgb& weight, float pdf, bool specular, const Point3& point,
                   const Vec3& n_wo, const Point3& origin, const Vec3& wi, float u_roulette,
                   bool has_roulette) {
    path.throughput *= weight;
    if (!(path.throughput.maxCoeff() > 0.0f)) return false;
    path.specular_bounce = specular;
    path.previous_pdf = pdf;
    path.previous_point = point;
    path.previous_normal = n_wo;
    path.ray.origin = origin;
    path.ray.direction = wi;
    path.ray.t_near = 0.0f;
    path.ray.t_far = radiosity::k_infinity;
    path.depth += 1;
    return play_roulette(u_roulette, has_roulette, path);
}

/// The rest of a scattering event of `path` at `hit`, after add_emission: queues a light
/// sample's shadow ray (its contribution is added once the ray is traced), samples the BSDF and
/// plays Russian roulette. Returns false when the path ends here; otherwise path.ray is the next
/// ray.
bool scatter(const SceneGeometry& geometry, const SurfaceHit& hit, const ShadingPoint& point,
             const BounceNumbers& numbers, Path& path, std::uint32_t index, WaveBuffers& buffers) {
    const radiosity::Ray& ray = path.ray;
    const mesh::Material& material = *point.material;
    const mesh::UvFootprint& footprint = point.footprint;

    // Dimension pairs are always drawn in the same order so that each keeps its meaning
    // across the samples of a pixel: light (choice and point), BSDF, the sky's (only when the
    // scene has a sky to sample, so other scenes keep their streams), and from the third bounce
    // on Russian roulette. bounce_numbers drew all but the last.
    const Vec2& u_light = numbers.light;
    const Vec2& u_bsdf = numbers.bsdf;
    const SkyLight& sky = geometry.sky();
    const Vec2& u_sky = numbers.sky;

    const Rgb reflectance = geometry.reflectance(hit, footprint);
    const Vec3 wo = -ray.direction;
    const Vec3& n = hit.normal;
    const Vec3 n_wo = hit.front ? n : Vec3(-n);
    // Rays leaving on the arriving side (shadow rays, reflections) share one offset origin.
    const Point3 origin_wo = radiosity::offset_ray_origin(hit.position, n_wo);
    if (material.type == mesh::MaterialType::diffuse) {
        const std::optional<LightSample> light = geometry.sample_light(hit.position, n_wo, u_light);
        if (light && light->direction.dot(n_wo) > 0.0f) {
            const Rgb f = eval_bsdf_cos(material, reflectance, wo, light->direction, n);
            const Point3 target = radiosity::offset_ray_origin(light->position, light->normal);
            const float weight =
                power_heuristic(light->pdf, bsdf_pdf(material, wo, light->direction, n));
            queue_shadow_ray(buffers, index, origin_wo, target - origin_wo, 1.0f,
                             path.throughput * f * light->radiance * (weight / light->pdf));
        }
        if (const std::optional<SkySample> from_sky =
                sky.can_sample() ? sky.sample(u_sky) : std::nullopt;
            from_sky && from_sky->direction.dot(n_wo) > 0.0f) {
            const Rgb f = eval_bsdf_cos(material, wo, from_sky->direction, n);
            const float weight =
                power_heuristic(from_sky->pdf, bsdf_pdf(material, wo, from_sky->direction, n));
            queue_shadow_ray(buffers, index, origin_wo, from_sky->direction, radiosity::k_infinity,
                             path.throughput * f * from_sky->radiance * (weight / from_sky->pdf));
        }
    }

    const float u_lobe = material.type == mesh::MaterialType::dielectric ? u_bsdf.x() : 0.0f;
    const std::optional<BsdfSample> scattered =
        sample_bsdf(material, reflectance, wo, n, u_bsdf, u_lobe);
    if (!scattered) return false;
    if (!scattered->specular) {
        path.differential.valid = false;
    } else if (path.differential.valid) {
        const bool reflected = scattered->wi.dot(n_wo) > 0.0f;
        const float eta = hit.front ? material.ior : 1.0f / material.ior;
        path.differential = reflected
                                ? reflect_differential(path.differential, hit.position, n)
                                : refract_differential(path.differential, hit.position, n, eta);
    }
    const Point3 origin = scattered->wi.dot(n_wo) > 0.0f
                              ? origin_wo
                              : radiosity::offset_ray_origin(hit.position, Vec3(-n_wo));
    return follow_bounce(path, scattered->weight, scattered->pdf, scattered->specular, hit.position,
                         n_wo, origin, scattered->wi, numbers.roulette, numbers.has_roulette);
}

/// Makes the bounce at `hit` a diffuse lane, and returns true, when its material is diffuse
/// and the light tree chooses a triangle of constant radiance (or no emitter); otherwise
/// scatter takes it on. `index` is the path's place in the wave, where WaveDraws keeps its
/// light choice when `numbers` has one.
bool add_diffuse_lane(const SceneGeometry& geometry, const Path& path, std::uint32_t index,
                      const SurfaceHit& hit, const ShadingPoint& point,
                      const BounceNumbers& numbers, WaveBuffers& buffers) {
    if (point.material->type != mesh::MaterialType::diffuse) return false;
    const Vec3 n_wo = hit.front ? hit.normal : Vec3(-hit.normal);
    const WaveDraws& draws = buffers.draws;
    const std::optional<mesh::LightChoice> choice =
        numbers.has_choice
            ? std::optional(mesh::LightChoice{draws.emitter[index], draws.probability[index],
                                              draws.stretched[index]})
            : geometry.lights().choose(hit.position, n_wo, numbers.light.x());
    const Emitter* emitter = choice ? &geometry.emitters()[choice->emitter] : nullptr;
    if (emitter && (emitter->shape != Emitter::Shape::triangle || emitter->emission_map)) {
        return false;
    }

    DiffuseLanes& lanes = buffers.lanes;
    const std::size_t j = lanes.count++;
    LaneStep& step = buffers.lane_steps[j];
    step.reflectance = geometry.reflectance(hit, point.footprint);
    step.roulette = numbers.roulette;
    step.has_roulette = numbers.has_roulette;
    set_lane(lanes.p, j, hit.position);
    set_lane(lanes.n, j, n_wo);
    set_lane(lanes.wo, j, -path.ray.direction);
    lanes.u_bsdf[0][j] = numbers.bsdf.x();
    lanes.u_bsdf[1][j] = numbers.bsdf.y();
    lanes.lit[j] = emitter ? 1.0f : 0.0f;
    step.radiance = emitter ? &emitter->radiance : nullptr;
    if (!emitter) return true;  // the lane's light values are computed and never read
    set_lane(lanes.e0, j, emitter->p0);
    set_lane(lanes.e1, j, emitter->p1);
    set_lane(lanes.e2, j, emitter->p2);
    set_lane(lanes.e_normal, j, emitter->normal);
    lanes.e_area[j] = emitter->area;
    lanes.select[j] = choice->probability;
    lanes.u_light[0][j] = choice->u;
    lanes.u_light[1][j] = numbers.light.y();
    return true;
}

/// scatter's bookkeeping for lane j, which shade_diffuse_lanes has computed: the shadow ray,
/// the next ray and Russian roulette. Returns false when the path ends here.
bool finish_diffuse_lane(std::size_t j, Path& path, std::uint32_t index, WaveBuffers& buffers) {
    const DiffuseLanes& lanes = buffers.lanes;
    const LaneStep& step = buffers.lane_steps[j];
    if (lanes.shadow[j] != 0.0f) {
        const Rgb f = step.reflectance * lanes.f_scale[j];
        queue_shadow_ray(buffers, index, lane_vec(lanes.origin, j), lane_vec(lanes.shadow_dir, j),
                         1.0f, path.throughput * f * *step.radiance * lanes.light_weight[j]);
    }
    if (lanes.scattered[j] == 0.0f) return false;
    path.differential.valid = false;
    return follow_bounce(path, step.reflectance, lanes.bsdf_pdf[j], false, lane_vec(lanes.p, j),
                         lane_vec(lanes.n, j), lane_vec(lanes.next_origin, j),
                         lane_vec(lanes.wi, j), step.roulette, step.has_roulette);
}

/// A path whose ray left the scene ends with the sky's radiance, weighted by MIS against the
/// sky sample of the diffuse bounce that chose the ray.
void add_sky(const SkyLight& sky, Path& path) {
    if (!sky.present()) return;
    const Vec3& d = path.ray.direction;
    Rgb radiance = sky.radiance(d);
    if (!path.specular_bounce) radiance *= power_heuristic(path.previous_pdf, sky.pdf(d));
    path.radiance += path.throughput * radiance;
}

/// Traces every path of a wave to its end, one bounce of all live paths at a time: their rays
/// go to Embree in packets of its native width, and the shading of independent paths overlaps in
/// the CPU where one path's chain of dependent operations would stall it. Each step has three
/// passes: the hits and their emission (and the inputs of the diffuse lanes), shade_diffuse_lanes,
/// then in the paths' order the rays each bounce queues; a step without lanes scatters in the
/// first. Each path draws the same numbers and makes the same choices as it would alone, so the
/// order of paths changes nothing; with `batch` false every path draws its own numbers and every
/// bounce goes through scatter.
void trace_wave(const SceneGeometry& geometry, std::span<Path> paths, int max_depth, bool batch,
                WaveBuffers& buffers, RayCounters& counters) {
    std::vector<std::uint32_t>& active = buffers.active;
    active.resize(paths.size());
    for (std::size_t i = 0; i < paths.size(); ++i) active[i] = static_cast<std::uint32_t>(i);
    // Camera rays come first and are coherent: neighbouring pixels, same origin.
    bool coherent = true;
    // Room for the whole wave, grown and never shrunk (a partial tile's smaller wave would
    // make the next full one construct its elements anew), so that no step constructs any.
    grow_to(buffers.rays, paths.size());
    grow_to(buffers.shadow_rays, 2 * paths.size());
    grow_to(buffers.shadow_queries, 2 * paths.size());
    grow_to(buffers.hits, paths.size());
    grow_to(buffers.steps, paths.size());
    grow_to(buffers.scalar_steps, paths.size());
    grow_to(buffers.lane_steps, paths.size());
    buffers.lanes.reset(paths.size());
    while (!active.empty()) {
        const std::size_t live = active.size();
        const std::span<radiosity::Ray> rays(buffers.rays.data(), live);
        const std::span<radiosity::Hit> hits(buffers.hits.data(), live);
        for (std::size_t i = 0; i < live; ++i) rays[i] = paths[active[i]].ray;
        geometry.rays().intersect(rays, hits, coherent);
        coherent = false;
        counters.closest += live;

        const bool sky = geometry.sky().can_sample();
        draw_wave(paths, active, sky, batch, geometry.lights().tree(), buffers);
        // The lanes take no sky sample: with a sky to sample, every bounce goes through
        // scatter, in the first pass (the two-pass records cost 2.4% more instructions there).
        const bool lanes = batch && !sky;
        buffers.next.clear();
        buffers.shadow_count = 0;
        // First pass: the hits, their emission, and the diffuse bounces' inputs as lanes.
        buffers.lanes.count = 0;
        std::uint32_t scalar_count = 0;
        for (std::size_t i = 0; i < live; ++i) {
            BounceStep& step = buffers.steps[i];
            step.kind = BounceStep::Kind::ended;
            Path& path = paths[active[i]];
            const std::optional<SurfaceHit> hit = geometry.surface_hit(rays[i], hits[i]);
            if (!hit) {
                add_sky(geometry.sky(), path);
                continue;
            }
            const BounceNumbers numbers = bounce_numbers(path, active[i], buffers.draws, sky);
            ShadingPoint point{nullptr, {}};
            if (!add_emission(geometry, *hit, max_depth, path, point)) continue;
            if (!lanes) {  // scatter at once: the paths' order all the same, and no records
                if (scatter(geometry, *hit, point, numbers, path, active[i], buffers)) {
                    buffers.next.push_back(active[i]);
                }
                continue;
            }
            if (add_diffuse_lane(geometry, path, active[i], *hit, point, numbers, buffers)) {
                step.kind = BounceStep::Kind::lane;
                step.index = static_cast<std::uint32_t>(buffers.lanes.count - 1);
            } else {
                step.kind = BounceStep::Kind::scalar;
                step.index = scalar_count++;
                buffers.scalar_steps[step.index] = ScalarStep{*hit, point, numbers};
            }
        }
        shade_diffuse_lanes(buffers.lanes);
        // Second pass, in the paths' order: the rays each event queues.
        for (std::size_t i = 0; i < live; ++i) {
            const BounceStep& step = buffers.steps[i];
            if (step.kind == BounceStep::Kind::ended) continue;
            Path& path = paths[active[i]];
            bool goes_on;
            if (step.kind == BounceStep::Kind::lane) {
                goes_on = finish_diffuse_lane(step.index, path, active[i], buffers);
            } else {
                const ScalarStep& s = buffers.scalar_steps[step.index];
                goes_on = scatter(geometry, s.hit, s.point, s.numbers, path, active[i], buffers);
            }
            if (goes_on) buffers.next.push_back(active[i]);
        }

        const std::size_t shadows = buffers.shadow_count;
        grow_to(buffers.occluded, shadows);
        geometry.rays().occluded(std::span(buffers.shadow_rays.data(), shadows),
                                 std::span(buffers.occluded.data(), shadows));
        counters.shadow += shadows;
        for (std::size_t q = 0; q < shadows; ++q) {
            if (!buffers.occluded[q]) {
                const ShadowQuery& query = buffers.shadow_queries[q];
                paths[query.path].radiance += query.contribution;
            }
        }
        std::swap(active, buffers.next);
    }
}

void check_options(const RenderOptions& options) {
    check_image_options(options.samples_per_pixel, options.width, options.height);
    if (options.max_depth < k_unlimited_depth) {
        throw InputError("max depth must be 0 or more, or unlimited (got " +
                         std::to_string(options.max_depth) + ")");
    }
}

/// Per parallel task: the wave's buffers and paths and the pixel streams of the tile at hand.
struct TileScratch {
    WaveBuffers buffers;
    std::vector<PixelStream> streams;
    std::vector<Path> paths;
};

}  // namespace

PathTraceResult path_trace_with_stats(const SceneGeometry& geometry, const RenderOptions& options,
                                      const ProgressFn& progress) {
    check_options(options);
    const Camera camera = image_camera(geometry.scene().camera, options.width, options.height);
    const int width = camera.width(), height = camera.height();
    const auto start = std::chrono::steady_clock::now();

    const TileGrid grid(width, height);
    const int spp = options.samples_per_pixel;
    // A small image's samples are taken in passes so that its progress moves in small steps
    // (TileGrid::progress_passes); a pass has at least a full wave's worth of samples per tile
    // where spp allows.
    constexpr int k_wave_samples = k_wave_paths / (TileGrid::k_size * TileGrid::k_size);
    const int passes = grid.progress_passes(spp / k_wave_samples);
    Film film(width, height, PixelFilter(options.pixel_filter));
    std::vector<RayCounters> tile_counters(static_cast<std::size_t>(grid.count()));
    // Ray differentials only serve texture lookups; without textures every path skips them.
    const bool footprints = geometry.scene().has_textures();
    grid.run<TileScratch>(
        film, spp, passes, "path tracing", progress,
        [&](TileScratch& scratch, int tile, const TileRect& r, int s_begin, int s_end,
            FilmTile& film_tile) {
            RayCounters& counters = tile_counters[static_cast<std::size_t>(tile)];
            const int tile_width = r.width();
            const int tile_pixels = r.pixels();
            std::vector<PixelStream>& streams = scratch.streams;
            std::vector<Path>& paths = scratch.paths;
            streams.clear();
            for (int y = r.y0; y < r.y1; ++y) {
                for (int x = r.x0; x < r.x1; ++x) {
                    streams.emplace_back(options.sampler, options.seed,
                                         static_cast<std::uint32_t>(y * width + x));
                }
            }
            scratch.buffers.seeds.reset(streams);
            // Waves of whole samples of the tile, sample-major so that neighbouring camera rays
            // share a packet; each pixel still sums its samples in order.
            const int wave_samples = std::max(1, k_wave_paths / tile_pixels);
            for (int s0 = s_begin; s0 < s_end; s0 += wave_samples) {
                const int s1 = std::min(s0 + wave_samples, s_end);
                paths.clear();
                // The layout WaveBuffers::reversed_samples describes, made in one place.
                std::vector<std::uint32_t>& reversed_samples = scratch.buffers.reversed_samples;
                reversed_samples.clear();
                for (int s = s0; s < s1; ++s) {
                    reversed_samples.push_back(detail::reverse_bits(static_cast<std::uint32_t>(s)));
                }
                const bool film_drawn = options.batch_waves &&
                                        draw_film_offsets(scratch.buffers, options.sampler,
                                                          camera.needs_lens_sample(), tile_pixels);
                for (int s = s0; s < s1; ++s) {
                    for (int p = 0; p < tile_pixels; ++p) {
                        const std::size_t i = paths.size();
                        Path& path = paths.emplace_back(streams[static_cast<std::size_t>(p)],
                                                        static_cast<std::uint32_t>(s));
                        CameraSample cs;
                        if (film_drawn) {
                            cs = {Vec2(scratch.buffers.film_x[i], scratch.buffers.film_y[i]),
                                  lens_centre()};
                            path.sampler.skip(1);
                        } else {
                            cs = camera_sample(path.sampler, camera.needs_lens_sample());
                        }
                        const Vec2& u = cs.film;
                        const Vec2& u_lens = cs.lens;
                        path.film_offset = u;
                        const float px = static_cast<float>(r.x0 + p % tile_width) + u.x();
                        const float py = static_cast<float>(r.y0 + p / tile_width) + u.y();
                        path.ray = camera.generate_ray(px, py, u_lens);
                        if (footprints) {
                            path.differential = camera_differential(camera, px, py, u_lens);
                        }
                        path.previous_point = path.ray.origin;
                    }
                }
                trace_wave(geometry, paths, options.max_depth, options.batch_waves, scratch.buffers,
                           counters);
                for (int p = 0; p < tile_pixels; ++p) {
                    const int x = r.x0 + p % tile_width, y = r.y0 + p / tile_width;
                    for (int s = s0; s < s1; ++s) {
                        const Path& path =
                            paths[static_cast<std::size_t>((s - s0) * tile_pixels + p)];
                        film_tile.add_sample(x, y, path.film_offset, path.radiance);
                    }
                }
            }
        });

    PathTraceResult result;
    result.image = film.resolve();
    result.stats.samples = static_cast<std::uint64_t>(width) * height * spp;
    for (const RayCounters& c : tile_counters) {
        result.stats.closest_rays += c.closest;
        result.stats.shadow_rays += c.shadow;
    }
    result.stats.seconds = seconds_since(start);
    return result;
}

Image path_trace(const mesh::Scene& scene, const RenderOptions& options,
                 const ProgressFn& progress) {
    check_options(options);
    const SceneGeometry geometry(scene, options.texture_filter);
    return path_trace_with_stats(geometry, options, progress).image;
}

}  // namespace radbake::whitted
