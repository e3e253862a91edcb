#include "radiosity/final_gather.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <numbers>
#include <optional>
#include <string>

#include "mesh/emitters.h"
#include "mesh/errors.h"
#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/ray_scene.h"
#include "radiosity/specular_geometry.h"

namespace radbake::radiosity {
namespace {

constexpr std::uint64_t k_stream_gather_light = 21;
constexpr std::uint64_t k_stream_gather_rays = 22;
constexpr float k_shadow_t_far = 1.0f - 1e-4f;
constexpr float k_inv_pi = std::numbers::inv_pi_v<float>;
/// How far into its patches a vertex is gathered, as a fraction of the way to their centroids.
constexpr float k_inset = 0.01f;

/// What a shading vertex gathers with: the area-weighted mean normal, reflectance and
/// emittance of the patches that meet there.
struct VertexSurface {
    Vec3 normal = Vec3::Zero();
    /// Area-weighted mean of (patch centroid - vertex): into the surface from the vertex.
    Vec3 inward = Vec3::Zero();
    Rgb reflectance = Rgb::Zero();
    Rgb emittance = Rgb::Zero();
    float area = 0.0f;
};

std::vector<VertexSurface> vertex_surfaces(const mesh::PatchMesh& patches,
                                           const VertexRadiance& vertices) {
    std::vector<VertexSurface> out(vertices.positions.size());
    for (std::size_t p = 0; p < patches.patches.size(); ++p) {
        const mesh::Patch& patch = patches.patches[p];
        for (const std::uint32_t v : vertices.corners[p]) {
            VertexSurface& s = out[v];
            s.normal += patch.area * patch.normal;
            s.inward += patch.area * (patch.centroid - vertices.positions[v]);
            s.reflectance += patch.area * patch.reflectance;
            s.emittance += patch.area * patch.emittance;
            s.area += patch.area;
        }
    }
    for (VertexSurface& s : out) {
        if (!(s.area > 0.0f)) continue;
        s.inward /= s.area;
        s.reflectance /= s.area;
        s.emittance /= s.area;
        const float len = s.normal.norm();
        s.normal = len > 0.0f ? Vec3(s.normal / len) : Vec3::Zero();
    }
    return out;
}

/// The emitting patches of a bake (front sides), chosen by power: the gather's lights are the
/// surfaces the solve emitted from, so a scene given as patches alone is lit the same way.
class PatchLights {
public:
    explicit PatchLights(const mesh::PatchMesh& m) : m_mesh(&m) {
        double total = 0;
        for (std::size_t p = 0; p < m.patches.size(); ++p) {
            const mesh::Patch& patch = m.patches[p];
            const double power = double(patch.area) * double(patch.emittance.maxCoeff());
            if (!(power > 0)) continue;
            m_patches.push_back(static_cast<std::uint32_t>(p));
            total += power;
            m_cdf.push_back(total);
        }
        for (double& c : m_cdf) c /= total;
        if (!m_cdf.empty()) m_cdf.back() = 1.0;
    }
    bool empty() const { return m_patches.empty(); }

    struct Sample {
        Point3 position;
        Rgb weight;  ///< L_e cos_x / pdf (solid angle) for receiver normal n
    };
    /// A point on the emitters seen from x: u.x() picks the patch (and is stretched back to
    /// [0, 1) within its share, so stratified pairs stay stratified), then a uniform point.
    std::optional<Sample> sample(const Point3& x, const Vec3& n, Vec2 u) const {
        const auto it = std::upper_bound(m_cdf.begin(), m_cdf.end(), double(u.x()));
        const std::size_t i = std::min<std::size_t>(it - m_cdf.begin(), m_cdf.size() - 1);
        const double lo = i == 0 ? 0.0 : m_cdf[i - 1];
        const double share = m_cdf[i] - lo;
        u.x() = std::clamp(static_cast<float>((u.x() - lo) / share), 0.0f, 0x1.fffffep-1f);
        const mesh::Patch& p = m_mesh->patches[m_patches[i]];
        const auto b = sample_triangle(u);
        const Point3 y = b[0] * m_mesh->positions[p.vertices[0]] +
                         b[1] * m_mesh->positions[p.vertices[1]] +
                         b[2] * m_mesh->positions[p.vertices[2]];
        const Vec3 d = y - x;
        const float dist2 = d.squaredNorm();
        if (!(dist2 > 0.0f)) return std::nullopt;
        const Vec3 w = d / std::sqrt(dist2);
        const float cos_x = w.dot(n), cos_y = -w.dot(p.normal);
        if (!(cos_x > 0.0f) || !(cos_y > 0.0f)) return std::nullopt;
        // pdf (solid angle) = share / area * dist^2 / cos_y; L_e = emittance / pi.
        const float g = cos_x * cos_y * p.area / (static_cast<float>(share) * dist2);
        return Sample{y, p.emittance * (k_inv_pi * g)};
    }

private:
    const mesh::PatchMesh* m_mesh;
    std::vector<std::uint32_t> m_patches;
    std::vector<double> m_cdf;
};

/// A sample of the scene's emitters in the form PatchLights gives.
std::optional<PatchLights::Sample> scene_sample(const mesh::EmitterSet& lights, const Point3& x,
                                                const Vec3& n, const Vec2& u) {
    const std::optional<mesh::LightSample> light = lights.sample(x, u);
    if (!light || !(light->pdf > 0.0f)) return std::nullopt;
    const float cos_x = light->direction.dot(n);
    if (!(cos_x > 0.0f)) return std::nullopt;
    return PatchLights::Sample{light->position, light->radiance * (cos_x / light->pdf)};
}

}  // namespace

FinalGatherStats final_gather(const mesh::Scene& scene, const mesh::PatchMesh& emitters,
                              const mesh::PatchMesh& source_patches, const VertexRadiance& source,
                              const mesh::PatchMesh& patches, VertexRadiance& vertices,
                              const FinalGatherOptions& options, const ProgressFn& progress) {
    if (options.rays < 1 || options.rays > 65536) {
        throw InputError("final gather: rays must be in [1, 65536], got " +
                         std::to_string(options.rays));
    }
    if (options.light_samples < 0 || options.light_samples > 65536) {
        throw InputError("final gather: light samples must be in [0, 65536], got " +
                         std::to_string(options.light_samples));
    }
    const auto start = std::chrono::steady_clock::now();
    FinalGatherStats stats;
    const std::size_t m = vertices.positions.size();
    if (m == 0) return stats;

    // Sides are gathered where the values given are not zero (each is read before it is set).
    const VertexRadiance& given = vertices;
    const std::vector<VertexSurface> surfaces = vertex_surfaces(patches, vertices);
    std::vector<std::uint8_t> anchored(m, 0);
    for (const TAnchor& a : vertices.anchors) anchored[a.vertex] = 1;

    const PatchRayScene geometry(scene, source_patches);
    // The scene's emitters (one triangle per input triangle, spheres by solid angle: the
    // fewer the pieces, the better stratified the light samples); a bare patch mesh given
    // without its scene is lit by its own emitting patches.
    const mesh::EmitterSet scene_lights(scene);
    const PatchLights patch_lights(emitters);
    const bool use_scene = !scene_lights.empty();
    const bool has_lights = use_scene || !patch_lights.empty();
    const int gather_side = strata_side(options.rays);
    const int light_side = strata_side(options.light_samples);

    std::vector<std::uint8_t> gathered_sides(m, 0);
    std::atomic<std::uint64_t> shadow_rays{0};
    // Chunks in order, each in parallel, so progress is reported from this thread.
    constexpr std::size_t k_chunk = 4096;
    for (std::size_t first = 0; first < m; first += k_chunk) {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(first, std::min(m, first + k_chunk), 32),
            [&](const tbb::blocked_range<std::size_t>& r) {
                prepare_thread_for_rays();
                std::vector<Ray> rays(static_cast<std::size_t>(options.rays));
                std::vector<Hit> hits(rays.size());
                std::vector<Ray> shadow;
                std::vector<Rgb> carried;
                std::vector<std::uint8_t> blocked;
                for (std::size_t v = r.begin(); v < r.end(); ++v) {
                    const VertexSurface& s = surfaces[v];
                    if (anchored[v] || !(s.area > 0.0f) || s.normal.isZero()) continue;
                    // Gathered a little inside the surface: a vertex on the edge where two surfaces
                    // meet (a corner of a room, a contact line) lies in the other surface's plane,
                    // and rays from it would graze that surface or pass behind it.
                    const Point3 x = vertices.positions[v] + k_inset * s.inward;
                    for (int side = 0; side < 2; ++side) {
                        const Rgb& before =
                            side == 0 ? given.radiance_front[v] : given.radiance_back[v];
                        if (!(before.maxCoeff() > 0.0f)) continue;
                        const Vec3 n = side == 0 ? s.normal : Vec3(-s.normal);
                        const Point3 origin = offset_ray_origin(x, n);
                        const std::uint64_t key = 2 * v + std::uint64_t(side);

                        // Direct: light samples with a shadow ray each.
                        Rng light_rng(options.seed, k_stream_gather_light, key);
                        shadow.clear();
                        carried.clear();
                        for (int k = 0; k < options.light_samples && has_lights; ++k) {
                            const Vec2 u = stratified_sample(k, k, light_side, light_rng);
                            const std::optional<PatchLights::Sample> light =
                                use_scene ? scene_sample(scene_lights, x, n, u)
                                          : patch_lights.sample(x, n, u);
                            if (!light) continue;
                            shadow.push_back(
                                Ray{origin, light->position - origin, 0.0f, k_shadow_t_far});
                            carried.push_back(light->weight);
                        }
                        Rgb direct = Rgb::Zero();  // irradiance / pi
                        if (!shadow.empty()) {
                            shadow_rays += shadow.size();
                            blocked.resize(shadow.size());
                            geometry.rays.occluded(shadow, blocked);
                            for (std::size_t i = 0; i < shadow.size(); ++i) {
                                if (!blocked[i]) direct += carried[i];
                            }
                            direct *= k_inv_pi / static_cast<float>(options.light_samples);
                        }

                        // Indirect: cosine rays reading the source's radiance, less its emission.
                        Rng ray_rng(options.seed, k_stream_gather_rays, key);
                        const Frame frame = Frame::from_normal(n);
                        for (int k = 0; k < options.rays; ++k) {
                            const Vec2 u = stratified_sample(k, k, gather_side, ray_rng);
                            rays[static_cast<std::size_t>(k)] =
                                Ray{origin, frame.to_world(sample_cosine_hemisphere(u)), 0.0f,
                                    k_infinity};
                        }
                        geometry.rays.intersect(rays, hits);
                        Rgb indirect = Rgb::Zero();
                        for (std::size_t k = 0; k < rays.size(); ++k) {
                            const Hit& h = hits[k];
                            if (!h.valid() || h.geom_id != k_patch_geom) continue;
                            const bool front = rays[k].direction.dot(h.normal) < 0.0f;
                            Rgb l =
                                interpolate_radiance(source, h.prim_id, front ? 0 : 1, h.u, h.v);
                            if (front) {
                                l = (l - source_patches.patches[h.prim_id].emittance * k_inv_pi)
                                        .max(0.0f);
                            }
                            indirect += l;
                        }
                        indirect /= static_cast<float>(options.rays);

                        const Rgb reflected = s.reflectance * indirect;
                        const Rgb emitted =
                            side == 0 ? Rgb(s.emittance * k_inv_pi) : Rgb(Rgb::Zero());
                        Rgb& radiance =
                            side == 0 ? vertices.radiance_front[v] : vertices.radiance_back[v];
                        Rgb& indirect_part =
                            side == 0 ? vertices.indirect_front[v] : vertices.indirect_back[v];
                        radiance = emitted + s.reflectance * direct + reflected;
                        indirect_part = reflected;
                        gathered_sides[v] |= std::uint8_t(1u << side);
                    }
                }
            });
        if (progress) progress("final gather", std::min(m, first + k_chunk), m);
    }
    apply_anchors(vertices);
    for (const std::uint8_t g : gathered_sides) {
        const std::size_t sides = (g & 1u) + ((g >> 1) & 1u);
        stats.vertex_sides += sides;
    }
    stats.gather_rays = std::uint64_t(stats.vertex_sides) * std::uint64_t(options.rays);
    stats.shadow_rays = shadow_rays.load();
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return stats;
}

}  // namespace radbake::radiosity
